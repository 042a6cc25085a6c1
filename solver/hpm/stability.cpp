#include "solver/hpm/stability.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <vector>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/reduce.hpp"
#include "solver/hpm/hpm_kernel.hpp"
#include "particlizer/particle_set.hpp"

namespace hpmseis::solver {
namespace {

/// Factor on omega_max when the power iteration did not settle within max_iterations.
constexpr double kUnconvergedMargin = 1.05;

/// Deterministic pseudo-random number in [-1, 1) from an integer (splitmix64).
double hashed_uniform(std::uint64_t k) {
  std::uint64_t z = k + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

}  // namespace

double max_p_velocity(const HpmModel& m) {
  double vmax = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i)
    vmax = std::max(vmax, std::sqrt((m.vol_lambda[i] + 2.0 * m.vol_mu[i]) * m.inv_mass[i]));
  return vmax;
}

StabilityEstimate estimate_stability(const HpmModel& m, int max_iterations, double tolerance,
                                     std::vector<double>* mode) {
  const std::size_t n = m.size();
  std::vector<double> xx(n), xy(n), yx(n), yy(n);
  for (std::size_t i = 0; i < n; ++i) {
    xx[i] = hashed_uniform(2 * i);
    xy[i] = hashed_uniform(2 * i + 1);
  }
  HpmScratch scratch;
  // M-norm of a vector field: sqrt(sum m_i |x_i|^2).
  auto m_norm = [&](const std::vector<double>& a, const std::vector<double>& b) {
    return std::sqrt(deterministic_sum(
        n, [&](std::size_t i) { return (a[i] * a[i] + b[i] * b[i]) / m.inv_mass[i]; }));
  };
  const double x0 = m_norm(xx, xy);
  for (std::size_t i = 0; i < n; ++i) {
    xx[i] /= x0;
    xy[i] /= x0;
  }

  StabilityEstimate est;
  est.converged = false;
  double lambda_prev = 0.0;
  int settled = 0;
  for (int it = 1; it <= max_iterations; ++it) {
    // y = -M^-1 K x (the linearised acceleration of displacement x).
    internal_acceleration(m, xx.data(), xy.data(), yx.data(), yy.data(), nullptr, nullptr, 0.0,
                          scratch, Strain::linearised);
    // Rayleigh quotient x^T K x / x^T M x with ||x||_M = 1.
    const double lambda = -deterministic_sum(n, [&](std::size_t i) {
      return (xx[i] * yx[i] + xy[i] * yy[i]) / m.inv_mass[i];
    });
    const double ny = m_norm(yx, yy);
    est.iterations = it;
    if (!std::isfinite(lambda) || !std::isfinite(ny)) {
      est.omega_max = NAN;
      break;
    }
    if (!(ny > 0.0)) break;  // no stiffness at all
    for (std::size_t i = 0; i < n; ++i) {
      xx[i] = yx[i] / ny;
      xy[i] = yy[i] / ny;
    }
    est.omega_max = std::sqrt(std::max(lambda, 0.0));
    if (std::fabs(lambda - lambda_prev) <= tolerance * std::fabs(lambda)) {
      if (++settled >= 5) {
        est.converged = true;
        break;
      }
    } else {
      settled = 0;
    }
    lambda_prev = lambda;
  }
  if (!std::isfinite(est.omega_max) || !(est.omega_max > 0.0))
    throw InputError(strprintf(
        "the stability estimate found omega_max = %s rad/s: the HPM operator of this particle "
        "set is not finite or has no stiffness; check the material constants (vp, vs, rho) and "
        "hpm.artificial_force / hpm.artificial_force_factor",
        num(est.omega_max).c_str()));
  if (mode) {
    mode->resize(n);
    for (std::size_t i = 0; i < n; ++i) (*mode)[i] = (xx[i] * xx[i] + xy[i] * xy[i]) / m.inv_mass[i];
  }
  // An unsettled Rayleigh quotient is below omega_max^2 by an unknown amount: keep a margin.
  est.dt_limit = 2.0 / (est.converged ? est.omega_max : kUnconvergedMargin * est.omega_max);
  est.method = strprintf("omega_max = %s rad/s from %d power iterations on M^-1 K%s",
                         num(est.omega_max).c_str(), est.iterations,
                         est.converged ? "" : ", not settled: 5 % margin kept");
  return est;
}

}  // namespace hpmseis::solver

namespace hpmseis::solver {

namespace {

/// The material of particle i as a one-material list (rho = 1: only lambda/rho and mu/rho
/// matter) and the parameters with its E_hat/E (from C_i = d V_i E_hat / tr A_i); false for
/// a fluid (E = 0).
bool material_of(const HpmModel& m, std::size_t i, std::vector<Material>& materials,
                 HpmParameters& p) {
  const double lam_rho = m.vol_lambda[i] * m.inv_mass[i], mu_rho = m.vol_mu[i] * m.inv_mass[i];
  if (!(mu_rho > 0.0)) return false;
  double tr_a = 0.0;
  m.for_each_neighbour(i, [&](std::size_t, double, double, double wrx, double wry, double w) {
    if (w > 0.0) tr_a += (wrx * wrx + wry * wry) / w;
  });
  const double vl = m.vol_lambda[i], vm = m.vol_mu[i];
  const double ve = vm * (3.0 * vl + 2.0 * vm) / (vl + vm);  // V E
  const double factor = m.parameters().artificial_force_factor;
  const double ratio = ve > 0.0 && factor > 0.0 ? m.art_coeff[i] * tr_a / (factor * ve) : 0.0;
  materials = {Material("lattice", std::sqrt(lam_rho + 2.0 * mu_rho), std::sqrt(mu_rho), 1.0)};
  p = m.parameters();
  p.artificial_force_ratio = ratio;
  p.artificial_force_per_material.clear();
  p.active_region = false;
  p.active_region_margin = 0.0;
  return true;
}

/// A side x side block of lattice particles (V = h^2) centred on the origin.
particles::ParticleSet lattice_block(double h, int side) {
  particles::ParticleSet ps;
  ps.spacing = h;
  const double c = 0.5 * (side - 1);
  for (int b = 0; b < side; ++b)
    for (int a = 0; a < side; ++a) ps.add({(a - c) * h, (b - c) * h}, h * h, 0, 0);
  return ps;
}

}  // namespace

double block_omega_max(const HpmModel& m, std::size_t i) {
  std::vector<Material> materials;
  HpmParameters p;
  if (!material_of(m, i, materials, p)) return NAN;
  const HpmModel block(lattice_block(m.spacing(), kBlockSide), materials, p);
  return estimate_stability(block).omega_max;
}

double lattice_omega_max(const HpmModel& m, std::size_t i) {
  std::vector<Material> materials;
  HpmParameters p;
  if (!material_of(m, i, materials, p)) return NAN;
  // A patch of (2P + 1)^2 particles: the centre's force depends on two rings of neighbours,
  // each complete (ring ceil(r_e) reaches ring 2 ceil(r_e)).
  const double h = m.spacing();
  const int reach = static_cast<int>(std::ceil(p.influence_radius - 1e-9));
  const int half = 2 * reach + 1, side = 2 * half + 1;
  const particles::ParticleSet ps = lattice_block(h, side);
  const HpmModel patch(ps, materials, p);
  const std::size_t n = ps.size(), centre = static_cast<std::size_t>(half * side + half);
  // G_j: force on the centre per unit displacement of particle j (columns x, y).
  std::vector<double> gxx(n), gxy(n), gyx(n), gyy(n);
  std::vector<double> ux(n, 0.0), uy(n, 0.0), fx, fy;
  for (std::size_t j = 0; j < n; ++j) {
    if (std::abs(static_cast<int>(j % side) - half) > 2 * reach ||
        std::abs(static_cast<int>(j / side) - half) > 2 * reach)
      continue;
    ux[j] = 1.0;
    internal_forces(patch, ux, uy, fx, fy, Strain::linearised);
    gxx[j] = fx[centre];
    gyx[j] = fy[centre];
    ux[j] = 0.0;
    uy[j] = 1.0;
    internal_forces(patch, ux, uy, fx, fy, Strain::linearised);
    gxy[j] = fx[centre];
    gyy[j] = fy[centre];
    uy[j] = 0.0;
  }
  const double mass = 1.0 / patch.inv_mass[centre];
  // D(k) = -sum_j G_j cos(k . x_j) / m (the patch is centro-symmetric, D is real).
  constexpr int kGrid = 48;
  double best = 0.0;
  for (int a = 0; a <= kGrid; ++a)
    for (int b = 0; b <= kGrid; ++b) {
      const double kx = M_PI / h * a / kGrid, ky = M_PI / h * b / kGrid;
      double dxx = 0, dxy = 0, dyx = 0, dyy = 0;
      for (std::size_t j = 0; j < n; ++j) {
        if (gxx[j] == 0.0 && gxy[j] == 0.0 && gyx[j] == 0.0 && gyy[j] == 0.0) continue;
        const double c = std::cos(kx * ps.x[j] + ky * ps.y[j]);
        dxx -= gxx[j] * c;
        dxy -= gxy[j] * c;
        dyx -= gyx[j] * c;
        dyy -= gyy[j] * c;
      }
      const double sxy = 0.5 * (dxy + dyx);
      const double mean = 0.5 * (dxx + dyy), dev = std::hypot(0.5 * (dxx - dyy), sxy);
      best = std::max(best, (mean + dev) / mass);
    }
  return std::sqrt(best);
}

}  // namespace hpmseis::solver
