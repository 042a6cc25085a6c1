#pragma once
// Analytic wavefields used as initial conditions (issue: site-effect studies and surface-wave
// tests). Homogeneous isotropic medium (vp, vs, rho); y up.
//  * A Rayleigh-wave packet on a flat free surface y = y_s, travelling in +x or -x: a
//    superposition over wavenumbers k of exact Rayleigh eigenmodes (z = y_s - y >= 0,
//    q = k sqrt(1 - c^2/vp^2), s = k sqrt(1 - c^2/vs^2), c = c_R, a = 2 k q / (s^2 + k^2)):
//      u_x = -X(z) sin(k (x - x0) - w t),  u_y = -Z(z) cos(k (x - x0) - w t),
//      X = k e^{-qz} - s a e^{-sz},        Z = -q e^{-qz} + k a e^{-sz},
//    weighted by exp(-((k - k0) L / 2)^2) (an envelope exp(-((x - x0)/L)^2) around
//    k0 = 2 pi f0 / c_R, L = cycles * c_R / f0). Every component is traction-free and travels
//    at c_R, so the packet keeps its shape and its surface ratio |u_x| / |u_y| (the Rayleigh
//    ellipticity) exactly.
//  * A plane P or S pulse travelling straight up (+y) below the surface: u = A r(y - y0 - c t)
//    along y (P) or x (S), r the Ricker shape in space (1 - 2 a) e^{-a}, a = (pi f0 (y - y0)/c)^2,
//    at t = 0 centred at depth y0.
// The fields are for t = 0: displacement and velocity.
#include <vector>

namespace hpmseis::postproc {

enum class InitialWaveType { rayleigh, plane_p, plane_s };

struct InitialWave {
  InitialWaveType type = InitialWaveType::rayleigh;
  double f0 = 0.0;          ///< centre frequency (Hz)
  double position = 0.0;    ///< Rayleigh: centre x0 of the packet (m); plane: centre y0 (m)
  double surface_y = 0.0;   ///< Rayleigh: height of the flat free surface (m)
  double direction = 1.0;   ///< Rayleigh: +1 travels to +x, -1 to -x
  double amplitude = 1e-3;  ///< Rayleigh: peak |u_y| at the surface; plane: peak |u| (m)
  double cycles = 2.0;      ///< Rayleigh: envelope half-width L in wavelengths
};

struct WaveFields {
  std::vector<double> ux, uy, vx, vy;  ///< m, m/s
};

/// The wave's fields at t = 0 at the points (x[i], y[i]).
WaveFields initial_wave_fields(const InitialWave& wave, double vp, double vs,
                               const std::vector<double>& x, const std::vector<double>& y);

/// Half-length of the region the wave occupies at t = 0 (m): 3 L along x for the Rayleigh
/// packet (envelope exp(-9) = 1.2e-4 of its peak), 5 c / (pi f0) along y for a plane pulse.
double initial_wave_extent(const InitialWave& wave, double vp, double vs);

}  // namespace hpmseis::postproc
