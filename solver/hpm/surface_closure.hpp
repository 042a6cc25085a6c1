#pragma once
// A consistent free surface for lattice columns (staircase tops and the fitted surface) with
// the dispersion-free stabiliser (docs/method.md, "The consistent free surface").
//
// The natural HPM surface gives its top particles a one-sided gradient and a truncated
// stabiliser: their equations carry O(1) errors (a dipole between the top two rows) and the
// Rayleigh wave converges at first order. The closure replaces, for the particles near the top
// of each column,
//  1. the neighbourhood: ghost particles continue each column above the surface (three, h
//     apart), their displacement extrapolated along the column from its top four particles,
//     exactly for 1, y, y^2 and the column's odd-even mode (-1)^k, so the gradient and the
//     stabiliser of the particles near the surface see a full stencil; the energy is summed
//     over the real particles only (u_g is a linear function of the real u, so the method stays
//     Hamiltonian and exact for affine motion);
//  2. the O(h^2) boundary terms that the interior operator and the lattice quadrature leave at
//     a surface: for smooth fields the interior energy density exceeds the continuum one by
//     h^2 Q with Q = div J (Q is a divergence because the bulk dispersion has no O(h^2) term;
//     J is chosen to see the first derivatives through the strain only, so that a rigid
//     rotation carries no flux), and the midpoint rule of the cells misses (h^2/24) div grad e
//     of every energy density e. The closure adds  E_s = sum over columns (h^2/24 Phi - h^2 J)
//     . n dGamma  with Phi_c = sigma : d_c grad u (elastic part), J and Phi extrapolated
//     quadratically from the column's top three particles with the particles' gradient H and,
//     for the second derivatives, differences of H along the column (quadratic through the
//     particle and its neighbours in the column, the top three for the top particle) and
//     across to the same row of the neighbouring columns (a one-sided
//     least-squares gradient of H is first order only and leaves an O(h^3) error); the kinetic part
//     (h^2/24) n . grad(rho |v|^2 / 2) dGamma is a change of the masses of the top three
//     particles of each column (and of the neighbouring columns on a slope).
// The closure's energy is a quadratic form 1/2 u^T K u held as a sparse symmetric matrix over
// the particles it touches; the kernel leaves out the energies of the particles whose energy
// the closure computes (their M_i and stabiliser coefficients are zero in the model).
// Small strain only.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace hpmseis::particles {
struct ParticleSet;
}

namespace hpmseis::solver {

class HpmModel;

/// J and Phi as bilinear forms first-derivatives x second-derivatives: first = (dux/dx,
/// dux/dy, duy/dx, duy/dy), second = (ux,xx ux,xy ux,yy uy,xx uy,xy uy,yy); M[4][6].
struct SurfaceFlux {
  double x[4][6] = {}, y[4][6] = {};
};

/// The flux J of the interior operator's O(h^2) energy density (div J = Q, dimensionless h) for
/// a material, J = mu J0 + lambda J1: `per_mu` receives J0, `per_lambda` J1. Only for the
/// dispersion-free stabiliser (otherwise Q is no divergence: throws std::logic_error).
void interior_energy_flux(const HpmModel& model, SurfaceFlux& per_mu, SurfaceFlux& per_lambda);

class SurfaceClosure {
 public:
  /// Built by HpmModel for a particle set whose columns are lattice columns; `model` must have
  /// its pairs and stabiliser coefficients. Columns whose top three particles are not a
  /// contiguous column (thin peaks) keep the natural surface.
  SurfaceClosure(const HpmModel& model, const particles::ParticleSet& ps);

  /// Particles whose own energy (elastic and stabiliser) the closure holds (sorted).
  const std::vector<std::int32_t>& owned() const { return owned_; }
  std::size_t n_columns() const { return n_columns_; }
  std::size_t n_ghosts() const { return n_ghosts_; }

  /// a_i -= (K u)_i / m_i (and v += half_dt times that) for the rows of K.
  void add_accelerations(const double* ux, const double* uy, const double* inv_mass, double* ax,
                         double* ay, double* vx, double* vy, double half_dt) const;
  /// Whether the closure's stiffness acts on particle i (a row of K).
  bool acts_on(std::size_t i) const;
  /// 1/2 u^T K u (J per m thickness), deterministic.
  double energy(const double* ux, const double* uy) const;
  /// Calls f(i, j) for every coupling K_ij != 0 (the active region's adjacency).
  template <typename F>
  void for_each_coupling(F&& f) const {
    for (std::size_t r = 0; r < row_.size(); ++r)
      for (std::int64_t q = begin_[r]; q < begin_[r + 1]; ++q)
        f(static_cast<std::size_t>(row_[r]), static_cast<std::size_t>(col_[static_cast<std::size_t>(q)]));
  }
  /// Mass changes (kg per m thickness) of particles near the surface: the kinetic part of the
  /// boundary term (HpmModel adds them to the particles' masses).
  const std::vector<std::pair<std::int32_t, double>>& mass_changes() const { return mass_change_; }
  std::size_t memory_bytes() const;

 private:
  std::vector<std::int32_t> owned_;
  std::vector<std::pair<std::int32_t, double>> mass_change_;
  std::size_t n_columns_ = 0, n_ghosts_ = 0;
  // K in block CSR: rows row_[r], blocks (col_, kxx, kxy, kyx, kyy) in [begin_[r], begin_[r+1]).
  std::vector<std::int32_t> row_;
  std::vector<std::int64_t> begin_;
  std::vector<std::int32_t> col_;
  std::vector<double> kxx_, kxy_, kyx_, kyy_;
};

}  // namespace hpmseis::solver
