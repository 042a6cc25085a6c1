#pragma once
// The HPM operator precomputed once on the reference configuration:
// neighbour lists, weights w_ij, A_i = sum_j w_ij r0_ij r0_ij^T, the pair coefficients
// w_ij A_i^-1 r0_ij and w_ij r0_ij, the artificial-force coefficients
// C_i = d V_i E_hat_i / tr(A_i), and the per-particle moduli times volume.
//
// Interior particles of a lattice (all 8 lattice neighbours present, r_e = 1.9 h) share one
// stencil: they are grouped into row runs with constant index offsets, so the kernel reads
// their neighbours contiguously and stores no pair data for them. Every other particle
// (surfaces, corners, irregular sets) carries explicit pair lists.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/vec2.hpp"
#include "core/weights.hpp"
#include "particlizer/particle_set.hpp"
#include "solver/common/material.hpp"
#include "solver/hpm/stabiliser.hpp"

namespace hpmseis::solver {

using hpmseis::WeightFunction;
using hpmseis::weight;
using hpmseis::weight_name;

struct HpmParameters {
  double influence_radius = 1.9;          ///< r_e in units of the spacing h
  WeightFunction weight = WeightFunction::mps;
  /// The stabiliser (stabiliser.hpp): Kondo's artificial force (E_hat below) or the
  /// dispersion-free pair matrices.
  Stabiliser stabiliser = Stabiliser::kondo;
  double artificial_force_ratio = 0.5;    ///< kondo: E_hat / E (0 switches the artificial force off)
  /// Per material (index as in the materials list): E_hat / E of that material; empty: the
  /// ratio above for all.
  std::vector<double> artificial_force_per_material;
  double artificial_force_factor = 2.0;   ///< the d in C_i = d V_i E_hat / tr(A_i)
  bool nonlinear = false;                 ///< true: Green-Lagrange + St Venant-Kirchhoff; false: small strain
  /// The consistent free surface of lattice columns (surface_closure.hpp): ghost particles and
  /// the O(h^2) boundary terms. Needs the dispersion-free stabiliser and small strain.
  bool consistent_surface = false;
  double max_condition_number = 1.0e3;    ///< reject particles with cond(A_i) above this
  /// Skip particles whose two neighbour rings are still exactly at rest (active_region.hpp);
  /// bitwise identical results, so on by default. Used by the stepper, not by the model.
  bool active_region = true;
  /// > 0: the distance rule instead (active_region.hpp): particles farther than
  /// vp_max t + margin from every source are not updated. In spacings h. Changes results slightly.
  double active_region_margin = 0.0;
};

/// Interior lattice stencil: neighbour k at offset (dx_k, dy_k) h, in increasing index order
/// (-1,-1) (0,-1) (1,-1) (-1,0) (1,0) (-1,1) (0,1) (1,1).
struct LatticeStencil {
  static constexpr int kSize = 8;
  static constexpr int dx[kSize] = {-1, 0, 1, -1, 1, -1, 0, 1};
  static constexpr int dy[kSize] = {-1, -1, -1, 0, 0, 1, 1, 1};
  double wax[kSize], way[kSize];  ///< w_k A^-1 r0_k (1/m)
  double wrx[kSize], wry[kSize];  ///< w_k r0_k (m)
  double w[kSize];                ///< w_k
  double ainv_xx = 0, ainv_xy = 0, ainv_yy = 0;  ///< A^-1 (1/m^2)
};

/// Particles [begin, end) of one lattice row, all with the full stencil; the particle below i
/// is i + down, the one above is i + up.
struct RegularRun {
  std::int32_t begin, end, down, up;
};

class SurfaceClosure;

class HpmModel {
 public:
  /// Precomputes everything; throws InputError naming the particles whose A_i is singular or
  /// ill-conditioned (fewer than 3 neighbours, collinear neighbours, cond(A_i) too large).
  HpmModel(const particles::ParticleSet& particles, const std::vector<Material>& materials,
           const HpmParameters& params);

  std::size_t size() const { return inv_mass.size(); }
  const HpmParameters& parameters() const { return params_; }
  /// False when every particle's E_hat is 0: the kernel then skips the artificial-force pass.
  bool artificial_force_enabled() const { return artificial_force_enabled_; }
  double spacing() const { return spacing_; }

  // Per particle (structure of arrays).
  std::vector<double> ref_x, ref_y;            ///< X_i (m)
  std::vector<double> inv_mass;                ///< 1 / (rho_i V_i) (1/kg per m thickness)
  std::vector<double> vol_lambda, vol_mu;      ///< V_i lambda_i, V_i mu_i (Pa m^2)
  std::vector<double> art_coeff;               ///< kondo: C_i (N/m per m thickness, i.e. Pa)
  /// dispersion_free: s_i (kL, kT) of the axis and the diagonal neighbours (Pa), with
  /// s_i = mu_i V_i / h^2 tr(A_lattice) / tr(A_i) and k from the particle's lambda/mu.
  std::vector<double> st_axis_l, st_axis_t, st_diag_l, st_diag_t;
  bool dispersion_free() const { return params_.stabiliser == Stabiliser::dispersion_free; }
  /// The consistent free surface (null without it) and, per particle, 1 where its own energy
  /// is the closure's (the kernel then leaves it out).
  std::shared_ptr<const SurfaceClosure> closure;
  std::vector<std::uint8_t> closure_owned;

  // Row runs of interior particles sharing `stencil`, sorted by begin.
  LatticeStencil stencil;
  std::vector<RegularRun> runs;

  // Every other particle, sorted by index, with explicit pairs (CSR over `irregular`).
  std::vector<std::int32_t> irregular;
  std::vector<double> irr_ainv_xx, irr_ainv_xy, irr_ainv_yy;  ///< A_i^-1 per irregular particle
  std::vector<std::int64_t> pair_begin;                       ///< size irregular.size() + 1
  std::vector<std::int32_t> pair_j;
  std::vector<double> pair_wax, pair_way, pair_wrx, pair_wry, pair_w;
  /// dispersion_free: per pair the stabiliser matrices P_ij of the owner (xx, xy, yy) and
  /// P_ji of the neighbour (the pair seen from j), both symmetric 2x2 (Pa).
  std::vector<double> pair_pxx, pair_pxy, pair_pyy, pair_qxx, pair_qxy, pair_qyy;

  /// Calls f(j, wax, way, wrx, wry, w) for each neighbour j of particle i (any particle).
  template <typename F>
  void for_each_neighbour(std::size_t i, F&& f) const;

  // Diagnostics for the banner.
  std::size_t min_neighbours = 0, max_neighbours = 0;
  double mean_neighbours = 0.0;
  double max_condition_number = 0.0;  ///< of A_i over all particles
  std::size_t n_regular() const { return size() - irregular.size(); }
  /// Bytes held by the model's arrays.
  std::size_t memory_bytes() const;

 private:
  HpmParameters params_;
  bool artificial_force_enabled_ = false;
  double spacing_ = 0.0;
};

/// The dispersion-free stabiliser matrix P of particle i for its neighbour at r (m): s_i (kL n n^T
/// + kT t t^T) with (kL, kT) of the axis shell at |r| <= h, of the diagonal shell at |r| >=
/// sqrt 2 h, linear in |r|^2 between (exact lattice offsets get exactly their shell's values).
void stabiliser_matrix(const HpmModel& m, std::size_t i, double rx, double ry, double& pxx,
                       double& pxy, double& pyy);

template <typename F>
void HpmModel::for_each_neighbour(std::size_t i, F&& f) const {
  // Regular particle? (runs are sorted by begin)
  std::size_t lo = 0, hi = runs.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (static_cast<std::size_t>(runs[mid].end) <= i) lo = mid + 1; else hi = mid;
  }
  if (lo < runs.size() && static_cast<std::size_t>(runs[lo].begin) <= i) {
    const RegularRun& r = runs[lo];
    const std::ptrdiff_t off[LatticeStencil::kSize] = {r.down - 1, r.down, r.down + 1, -1,
                                                       1,          r.up - 1, r.up,  r.up + 1};
    for (int k = 0; k < LatticeStencil::kSize; ++k)
      f(static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + off[k]), stencil.wax[k],
        stencil.way[k], stencil.wrx[k], stencil.wry[k], stencil.w[k]);
    return;
  }
  std::size_t a = 0, b = irregular.size();
  while (a < b) {
    const std::size_t mid = (a + b) / 2;
    if (static_cast<std::size_t>(irregular[mid]) < i) a = mid + 1; else b = mid;
  }
  for (std::int64_t q = pair_begin[a]; q < pair_begin[a + 1]; ++q) {
    const auto qq = static_cast<std::size_t>(q);
    f(static_cast<std::size_t>(pair_j[qq]), pair_wax[qq], pair_way[qq], pair_wrx[qq],
      pair_wry[qq], pair_w[qq]);
  }
}

}  // namespace hpmseis::solver
