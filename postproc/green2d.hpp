#pragma once
// Exact 2D (plane-strain) full-space response to a point line force
//   F(t) = amplitude * s(t) * direction   (N per metre of thickness), applied at x_s,
// in a homogeneous isotropic elastic medium (vp, vs, rho), starting from rest.
// Two independent evaluations:
//  * frequency domain: the Hankel-function Green's tensor (e^{-i w t} convention),
//      G_ij = i/(4 rho) { delta_ij H0(ks r)/vs^2 - g_i g_j [H0(ks r)/vs^2 - H0(kp r)/vp^2]
//             + (2 g_i g_j - delta_ij) / (w r) [H1(ks r)/vs - H1(kp r)/vp] },
//    times the analytic Ricker spectrum, integrated over w by quadrature;
//  * time domain: the closed-form kernel
//      G_ij(t) = (1/rho) [ delta_ij g_s(t)/vs^2 - d_i d_j (psi_s - psi_p)(r, t) ],
//      g_c = c H(ct - r) / (2 pi sqrt(c^2 t^2 - r^2)),
//      psi_c = (1/2pi) [t acosh(ct/r) - sqrt(t^2 - r^2/c^2)] H(ct - r),
//    convolved with the wavelet by quadrature with the front singularities removed.
// Used to verify HPM, FDM and FEM (tests, benchmarks, `hpmseis exact`).
#include <vector>

#include "core/vec2.hpp"

namespace hpmseis::postproc {

struct FullSpaceMedium {
  double vp = 0.0, vs = 0.0, rho = 0.0;  ///< m/s, m/s, kg/m^3
};

struct LineForceRicker {
  Vec2 position;               ///< x_s (m)
  Vec2 direction{1.0, 0.0};    ///< unit vector
  double amplitude = 1.0;      ///< N/m
  double f0 = 0.0;             ///< Ricker peak frequency (Hz)
  double t0 = 0.0;             ///< time of the Ricker peak (s)
};

/// Displacement and velocity at one receiver, sampled at the given times.
struct ExactSeismogram {
  std::vector<double> t, ux, uy, vx, vy;  ///< s, m, m, m/s, m/s
};

enum class GreenMethod { frequency_domain, time_domain };

/// Exact response at `receiver` for every time in `times` (s, >= 0).
/// Relative accuracy about 1e-6 of the peak for either method.
ExactSeismogram full_space_line_force(const FullSpaceMedium& medium, const LineForceRicker& src,
                                      Vec2 receiver, const std::vector<double>& times,
                                      GreenMethod method = GreenMethod::frequency_domain);

/// A point moment tensor M s(t) with a Ricker s(t) (N m per metre of thickness).
struct MomentRicker {
  Vec2 position;                      ///< x_s (m)
  double mxx = 0.0, myy = 0.0, mxy = 0.0;  ///< N m/m
  double f0 = 0.0;                    ///< Ricker peak frequency (Hz)
  double t0 = 0.0;                    ///< time of the Ricker peak (s)
};

/// Exact response to a moment tensor: u_i = M_jk dG_ij/dx_s,k, the derivative taken with
/// respect to the source position by 4th-order central differences of full_space_line_force
/// (step vs / (200 f0); truncation about 1e-6, relative accuracy about 1e-5 of the peak).
ExactSeismogram full_space_moment(const FullSpaceMedium& medium, const MomentRicker& src,
                                  Vec2 receiver, const std::vector<double>& times,
                                  GreenMethod method = GreenMethod::frequency_domain);

}  // namespace hpmseis::postproc
