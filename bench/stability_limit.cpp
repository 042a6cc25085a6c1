// Stable time step: the start-up estimate (power iteration, hpm.md 5.2) against the limit
// measured by running. A free lattice block (flat free surfaces, 90-degree corners) starts
// from a broadband velocity field (smooth modes + white noise, so the fastest mode is present)
// and is run for N steps at a given Courant number; the run is unstable when the energy error
// exceeds 100 %. Bisection brackets the measured limit to 0.1 %. One JSON line per
// configuration: influence radius (h), E_hat / E, Poisson's ratio (vp = 4000 m/s fixed, vs
// from nu) and jitter (particles displaced uniformly by up to that fraction of h in x and y).
//
//   stability_limit [--size 40] [--steps 4000] [--radii 1.9] [--ehats 0,0.25,0.5,1,2]
//                   [--poisson 0.25] [--jitter 0]
// The defaults are the paper's setting (rock, nu = 0.25) over E_hat; the stability map is
//   stability_limit --radii 1.5,1.9,2.5,3 --poisson 0.05,0.25,0.45   (docs/stability.md)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/format.hpp"

#include "geometry/domain.hpp"
#include "particlizer/lattice_fill.hpp"
#include "solver/hpm/hpm_simulation.hpp"

using namespace hpmseis;

namespace {

constexpr double kVp = 4000.0, kRho = 2700.0;

/// vs for Poisson's ratio nu at vp = kVp: vs/vp = sqrt((1 - 2 nu) / (2 (1 - nu))).
solver::Material material_of(double nu) {
  return {"solid", kVp, kVp * std::sqrt((1.0 - 2.0 * nu) / (2.0 * (1.0 - nu))), kRho};
}

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) out.push_back(std::stod(item));
  return out;
}

/// Largest |H - H0| / H0 over the run (stops early once above 1).
double energy_error(const solver::HpmModel& m, double courant, int steps) {
  solver::TimeSettings ts;
  ts.dt = courant * m.spacing() / kVp;
  ts.duration = *ts.dt * steps;
  ts.allow_unstable = true;
  solver::HpmSimulation sim(m, {}, {}, ts);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> vx(m.size()), vy(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    vx[i] = std::sin(0.2 * m.ref_x[i]) * std::cos(0.13 * m.ref_y[i]) + 0.1 * u(rng);
    vy[i] = std::cos(0.17 * m.ref_x[i] + 0.3) * std::sin(0.11 * m.ref_y[i]) + 0.1 * u(rng);
  }
  sim.set_initial_velocity(vx, vy);
  const double h0 = sim.energy().total();
  double worst = 0.0;
  for (int k = 1; k <= steps; ++k) {
    sim.step();
    if (k % 20 == 0) {
      const double e = std::fabs(sim.energy().total() - h0) / h0;
      if (!std::isfinite(e) || e > 1.0) return INFINITY;
      worst = std::max(worst, e);
    }
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  int size = 40, steps = 4000;
  std::vector<double> radii = {1.9}, ehats = {0.0, 0.25, 0.5, 1.0, 2.0}, poisson = {0.25},
                      jitter = {0.0};
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--size") size = std::stoi(argv[a + 1]);
    else if (k == "--steps") steps = std::stoi(argv[a + 1]);
    else if (k == "--radii") radii = parse_list(argv[a + 1]);
    else if (k == "--ehats") ehats = parse_list(argv[a + 1]);
    else if (k == "--poisson") poisson = parse_list(argv[a + 1]);
    else if (k == "--jitter") jitter = parse_list(argv[a + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const geometry::Domain box = geometry::make_box({0.0, double(size), 0.0, double(size), {}});
  const particles::ParticleSet lattice = particles::fill_lattice(box, {1.0, 0});
  for (double jit : jitter) {
    particles::ParticleSet ps = lattice;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> d(-jit, jit);
    for (std::size_t i = 0; i < ps.size() && jit > 0.0; ++i) {
      ps.x[i] += d(rng) * ps.spacing;
      ps.y[i] += d(rng) * ps.spacing;
    }
    for (double nu : poisson)
      for (double radius : radii)
        for (double e_hat : ehats) {
          const std::string config = strprintf(
              "\"block\": \"%dx%d free lattice block\", \"influence_radius\": %g, \"e_hat\": %g, "
              "\"poisson\": %g, \"jitter\": %g", size, size, radius, e_hat, nu, jit);
          solver::HpmParameters p;
          p.artificial_force_ratio = e_hat;
          p.influence_radius = radius;
          try {
            const solver::HpmModel m(ps, {material_of(nu)}, p);
            const auto t0 = std::chrono::steady_clock::now();
            const solver::StabilityEstimate est = solver::estimate_stability(m);
            const double t_est =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            const double c_est = kVp * est.dt_limit / m.spacing();
            double lo = 0.5 * c_est, hi = 1.5 * c_est;  // stable / unstable brackets
            if (!std::isfinite(energy_error(m, lo, steps)) ||
                std::isfinite(energy_error(m, hi, steps))) {
              std::printf("{\"benchmark\": \"stability_limit\", %s, \"error\": \"no bracket in "
                          "[0.5, 1.5] x the estimate\"}\n", config.c_str());
              continue;
            }
            while (hi - lo > 1e-3 * c_est) {
              const double mid = 0.5 * (lo + hi);
              (std::isfinite(energy_error(m, mid, steps)) ? lo : hi) = mid;
            }
            const double default_courant = 0.8 * c_est;
            const double err_default = energy_error(m, default_courant, steps);
            std::printf("{\"benchmark\": \"stability_limit\", %s, \"courant_estimated\": %.4f, "
                        "\"courant_measured\": %.4f, \"estimate_over_measured\": %.4f, "
                        "\"power_iterations\": %d, \"estimate_seconds\": %.3f, "
                        "\"default_courant\": %.4f, \"default_stable\": %s, "
                        "\"energy_error_at_default\": %.3e, \"steps\": %d}\n",
                        config.c_str(), c_est, 0.5 * (lo + hi), c_est / (0.5 * (lo + hi)),
                        est.iterations, t_est, default_courant,
                        std::isfinite(err_default) ? "true" : "false", err_default, steps);
          } catch (const InputError& e) {
            std::printf("{\"benchmark\": \"stability_limit\", %s, \"error\": \"model: %s\"}\n",
                        config.c_str(), e.what());
          }
          std::fflush(stdout);
        }
  }
  return 0;
}
