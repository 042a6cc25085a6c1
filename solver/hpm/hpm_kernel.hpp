#pragma once
// The HPM force evaluation, two gather passes without atomics:
//   pass 1, per i:  H_i = sum_j w_ij (u_j - u_i) (A_i^-1 r0_ij)^T      (F_i = I + H_i)
//                   M_i = V_i P_i A_i^-1 - C_i H_i        P = F S (finite strain) or sigma
//   pass 2, per i:  f_i = sum_j w_ij [ (M_i + M_j) r0_ij + (C_i + C_j)(u_j - u_i) ]
// which is f^el + f^art with f^el = sum_j w_ij (V_i P_i A_i^-1 + V_j P_j A_j^-1) r0_ij and
// f^art = sum_j w_ij [C_i (r_ij - F_i r0_ij) + C_j (r_ij - F_j r0_ij)], using r_ij = r0_ij + u_ij.
// Results are bitwise identical for any number of OpenMP threads.
#include <cstddef>
#include <vector>

#include "solver/hpm/active_region.hpp"
#include "solver/hpm/hpm_model.hpp"

namespace hpmseis::solver {

#ifdef HPMSEIS_MIXED_PRECISION
/// The mixed-precision build (CMake -DHPMSEIS_MIXED_PRECISION=ON) stores M_i between the two
/// passes in single precision: 32 fewer bytes per particle-step; everything else, and all
/// arithmetic, stays double (docs/performance.md gives the measured speed and misfit change).
using StressScalar = float;
#else
using StressScalar = double;
#endif

/// Per-particle matrices M_i of pass 1 (in double builds reused as energy-density scratch).
struct HpmScratch {
  std::vector<StressScalar> mxx, mxy, myx, myy;
  /// H_i of pass 1, kept for pass 2 by the dispersion-free stabiliser (else empty).
  std::vector<double> hxx, hxy, hyx, hyy;
  std::vector<double> e_el, e_art, e_st;  ///< energy densities (mixed-precision builds only)
  void resize(std::size_t n);
  /// Sizes the arrays the model's kernel needs (no-op when they have the size already).
  void prepare(const HpmModel& m);
  std::size_t memory_bytes() const {
    return 4 * sizeof(StressScalar) * mxx.size() + 4 * sizeof(double) * hxx.size() +
           3 * sizeof(double) * e_el.size();
  }
};

/// Which constitutive law the force uses.
enum class Strain {
  model,      ///< the model's choice (parameters().nonlinear)
  linearised  ///< small strain regardless (used for the stability estimate)
};

/// a_i = f_i(u) / m_i (internal forces only). When half_dt != 0 also kicks v += half_dt a.
/// u, a, v are arrays of length model.size(); v may be null when half_dt == 0.
/// `active` (optional) restricts both passes to its particles (solver/hpm/active_region.hpp);
/// null updates every particle.
void internal_acceleration(const HpmModel& model, const double* ux, const double* uy,
                           double* ax, double* ay, double* vx, double* vy, double half_dt,
                           HpmScratch& scratch, Strain strain = Strain::model,
                           const ActiveWork* active = nullptr);

/// Internal forces f_i (N per m thickness) = m_i a_i, for tests and diagnostics.
void internal_forces(const HpmModel& model, const std::vector<double>& ux,
                     const std::vector<double>& uy, std::vector<double>& fx,
                     std::vector<double>& fy, Strain strain = Strain::model);

/// d fx/dx, d fx/dy, d fy/dx, d fy/dy of a vector field at one particle.
struct Gradient2 {
  double xx = 0, xy = 0, yx = 0, yy = 0;
};

/// The MLS gradient of the field (fx, fy) at particle i:
/// sum_j w_ij (f_j - f_i) (A_i^-1 r0_ij)^T.
inline Gradient2 mls_gradient(const HpmModel& m, const double* fx, const double* fy,
                              std::size_t i) {
  Gradient2 g;
  m.for_each_neighbour(i, [&](std::size_t j, double wax, double way, double, double, double) {
    const double dx = fx[j] - fx[i], dy = fy[j] - fy[i];
    g.xx += dx * wax;
    g.xy += dx * way;
    g.yx += dy * wax;
    g.yy += dy * way;
  });
  return g;
}

/// Displacement gradient H_i = F_i - I of every particle.
void displacement_gradient(const HpmModel& model, const std::vector<double>& ux,
                           const std::vector<double>& uy, std::vector<double>& hxx,
                           std::vector<double>& hxy, std::vector<double>& hyx,
                           std::vector<double>& hyy);

struct StrainEnergy {
  double elastic = 0.0;     ///< sum_i V_i W(F_i) (J per m thickness)
  /// The stabiliser's energy: kondo sum_i (C_i/2) q_i, q_i = sum_j w_ij |u_ij - H_i r0_ij|^2;
  /// dispersion_free sum_i 1/2 sum_j w_ij R_ij^T P_ij R_ij.
  double artificial = 0.0;
  double nonaffine = 0.0;   ///< sum_i g_i q_i for the weights g given to strain_energy (else 0)
};
/// Potential energies of displacement u (deterministic sums). With `nonaffine_weight` (one
/// per particle) also sum_i g_i q_i of the non-affine residuals q_i (the part of the
/// neighbours' motion the MLS fit H_i cannot express); `residual` (optional) receives q_i.
StrainEnergy strain_energy(const HpmModel& model, const double* ux, const double* uy,
                           HpmScratch& scratch, Strain strain = Strain::model,
                           const double* nonaffine_weight = nullptr,
                           std::vector<double>* residual = nullptr);
/// sum_i m_i |v_i|^2 / 2.
double kinetic_energy(const HpmModel& model, const double* vx, const double* vy);

}  // namespace hpmseis::solver
