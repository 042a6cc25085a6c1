#include "postproc/initial_wave.hpp"

#include <cmath>

#include "postproc/lamb2d.hpp"

namespace hpmseis::postproc {
namespace {

constexpr int kWavenumbers = 257;     // trapezoid over k0 -+ 4 sigma_k
constexpr double kEnvelopeWidths = 3.0;  // the packet is zero beyond 3 L from its centre

/// Plane pulse: displacement r and velocity -c r' along the wave's direction at height y.
void plane_pulse(const InitialWave& w, double c, double y, double& u, double& v) {
  const double xi = M_PI * w.f0 * (y - w.position) / c;
  const double a = xi * xi;
  if (a > 700.0) {
    u = v = 0.0;
    return;
  }
  const double e = std::exp(-a);
  u = w.amplitude * (1.0 - 2.0 * a) * e;
  // d/dy of (1 - 2a) e^{-a} = (-2 a' - (1 - 2a) a') e^{-a} = a' (2a - 3) e^{-a}, a' = 2 xi pi f0 / c.
  const double du_dy = w.amplitude * (2.0 * xi * M_PI * w.f0 / c) * (2.0 * a - 3.0) * e;
  v = -c * du_dy;  // u = r(y - c t): du/dt = -c dr/dy
}

}  // namespace

double initial_wave_extent(const InitialWave& w, double vp, double vs) {
  if (w.type == InitialWaveType::rayleigh) {
    const double cr = rayleigh_speed(vp, vs);
    return kEnvelopeWidths * w.cycles * cr / w.f0;
  }
  const double c = w.type == InitialWaveType::plane_p ? vp : vs;
  return 5.0 * c / (M_PI * w.f0);  // (1 - 2a) e^{-a} with a = 25: 3e-10 of the peak
}

WaveFields initial_wave_fields(const InitialWave& w, double vp, double vs,
                               const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  WaveFields f;
  f.ux.assign(n, 0.0);
  f.uy.assign(n, 0.0);
  f.vx.assign(n, 0.0);
  f.vy.assign(n, 0.0);
  if (w.type != InitialWaveType::rayleigh) {
    const double c = w.type == InitialWaveType::plane_p ? vp : vs;
    for (std::size_t i = 0; i < n; ++i) {
      double u, v;
      plane_pulse(w, c, y[i], u, v);
      if (w.type == InitialWaveType::plane_p) {
        f.uy[i] = u;
        f.vy[i] = v;
      } else {
        f.ux[i] = u;
        f.vx[i] = v;
      }
    }
    return f;
  }
  const double cr = rayleigh_speed(vp, vs);
  const double lambda0 = cr / w.f0, L = w.cycles * lambda0, k0 = 2.0 * M_PI / lambda0;
  const double sigma_k = 2.0 / L;  // exp(-((k - k0) L / 2)^2) = exp(-((k - k0)/sigma_k)^2)
  const double gq = std::sqrt(1.0 - cr * cr / (vp * vp)), gs = std::sqrt(1.0 - cr * cr / (vs * vs));
  std::vector<double> k(kWavenumbers), wk(kWavenumbers);
  for (int j = 0; j < kWavenumbers; ++j) {
    k[static_cast<std::size_t>(j)] = k0 + sigma_k * (-4.0 + 8.0 * j / (kWavenumbers - 1));
    const double d = (k[static_cast<std::size_t>(j)] - k0) / sigma_k;
    wk[static_cast<std::size_t>(j)] = std::exp(-d * d) * ((j == 0 || j == kWavenumbers - 1) ? 0.5 : 1.0);
  }
  // Each mode's Z(0) = q (k^2 - s^2) / (s^2 + k^2) = k gq (1 - gs^2) / (1 + gs^2): the surface
  // u_y of the packet at x0 is -sum wk Z_k(0) cos(0); scale it to -amplitude there (a trough:
  // the sign is a convention, the motion retrograde at the surface for +x travel).
  double uy0 = 0.0;
  for (int j = 0; j < kWavenumbers; ++j)
    uy0 += wk[static_cast<std::size_t>(j)] * k[static_cast<std::size_t>(j)] * gq * (1.0 - gs * gs) / (1.0 + gs * gs);
  const double scale = w.amplitude / uy0;
  const double dir = w.direction >= 0.0 ? 1.0 : -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - w.position, z = w.surface_y - y[i];
    if (std::fabs(dx) > kEnvelopeWidths * L || z < -1e-9 * lambda0) continue;
    double ux = 0, uy = 0, vx = 0, vy = 0;
    for (int j = 0; j < kWavenumbers; ++j) {
      const double kk = k[static_cast<std::size_t>(j)], q = kk * gq, s = kk * gs;
      const double a = 2.0 * kk * q / (s * s + kk * kk);
      const double eq = std::exp(-q * std::max(z, 0.0)), es = std::exp(-s * std::max(z, 0.0));
      const double X = kk * eq - s * a * es, Z = -q * eq + kk * a * es;
      const double th = dir * kk * dx, omega = kk * cr;
      const double sn = std::sin(th), cs = std::cos(th), c = wk[static_cast<std::size_t>(j)] * scale;
      // Travelling to dir: theta = dir k (x - x0) - w t; u_x = -dir X sin(theta) (the x motion
      // flips with the direction), u_y = -Z cos(theta); d/dt brings a factor w.
      ux += c * (-dir * X * sn);
      uy += c * (-Z * cs);
      vx += c * (dir * X * omega * cs);
      vy += c * (-Z * omega * sn);
    }
    f.ux[i] = ux;
    f.uy[i] = uy;
    f.vx[i] = vx;
    f.vy[i] = vy;
  }
  return f;
}

}  // namespace hpmseis::postproc
