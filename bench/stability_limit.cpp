// Stable time step: the start-up estimate (power iteration, docs/method.md) against the limit
// measured by running. A free lattice block (flat free surfaces, 90-degree corners) starts
// from a broadband velocity field (smooth modes + white noise, so the fastest mode is present)
// and is run for N steps at a given Courant number; the run is unstable when the energy error
// exceeds 100 %. Bisection brackets the measured limit to 0.1 %. One JSON line per
// configuration: influence radius (h), E_hat / E, Poisson's ratio (vp = 4000 m/s fixed, vs
// from nu) and jitter (particles displaced uniformly by up to that fraction of h in x and y).
// --geometries adds free-surface features (slopes, a one-particle peak, thin ridges and columns,
// a cavity, conforming surface particles, a 1:10 impedance contrast; bench/stability_cases.hpp);
// their lines carry a "geometry" field (the block's lines are unchanged and have none).
//
//   stability_limit [--size 40] [--steps 4000] [--radii 1.9] [--ehats 0,0.25,0.5,1,2]
//                   [--poisson 0.25] [--jitter 0] [--geometries block]
//                   [--stabiliser kondo|dispersion_free] [--closure on|off]
//                   [--scheme verlet|fourth_order]
// --scheme fourth_order maps the fourth-order time scheme: its estimate is sqrt(12) / omega_max
// instead of 2 / omega_max (the Courant numbers are sqrt(3) times Verlet's).
// --stabiliser dispersion_free (hpmseis's default; no E_hat, so --ehats is ignored) with
// --closure on (the consistent free surface, the default with it) maps the default operator.
// The defaults are the paper's setting (rock, nu = 0.25) over E_hat; the stability map is
//   stability_limit --radii 1.5,1.9,2.5,3 --poisson 0.05,0.25,0.45   (docs/stability.md)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "bench/stability_cases.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "solver/hpm/hpm_simulation.hpp"
#include "solver/hpm/stability.hpp"

using namespace hpmseis;
using stability_cases::energy_error;

namespace {

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) out.push_back(std::stod(item));
  return out;
}

std::vector<std::string> parse_names(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int size = 40, steps = 4000;
  std::vector<double> radii = {1.9}, ehats = {0.0, 0.25, 0.5, 1.0, 2.0}, poisson = {0.25},
                      jitter = {0.0};
  std::vector<std::string> geometries = {"block"};
  solver::Stabiliser stabiliser = solver::Stabiliser::kondo;
  bool closure = false;
  solver::TimeScheme scheme = solver::TimeScheme::verlet;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--size") size = std::stoi(argv[a + 1]);
    else if (k == "--steps") steps = std::stoi(argv[a + 1]);
    else if (k == "--radii") radii = parse_list(argv[a + 1]);
    else if (k == "--ehats") ehats = parse_list(argv[a + 1]);
    else if (k == "--poisson") poisson = parse_list(argv[a + 1]);
    else if (k == "--jitter") jitter = parse_list(argv[a + 1]);
    else if (k == "--geometries") geometries = parse_names(argv[a + 1]);
    else if (k == "--stabiliser" && std::string(argv[a + 1]) == "kondo")
      stabiliser = solver::Stabiliser::kondo;
    else if (k == "--stabiliser" && std::string(argv[a + 1]) == "dispersion_free")
      stabiliser = solver::Stabiliser::dispersion_free;
    else if (k == "--scheme" && std::string(argv[a + 1]) == "verlet")
      scheme = solver::TimeScheme::verlet;
    else if (k == "--scheme" && std::string(argv[a + 1]) == "fourth_order")
      scheme = solver::TimeScheme::fourth_order;
    else if (k == "--closure" && (std::string(argv[a + 1]) == "on" || std::string(argv[a + 1]) == "off"))
      closure = std::string(argv[a + 1]) == "on";
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (stabiliser == solver::Stabiliser::dispersion_free) ehats = {0.0};
  if (closure && stabiliser != solver::Stabiliser::dispersion_free) {
    std::fprintf(stderr, "--closure on needs --stabiliser dispersion_free\n");
    return 2;
  }
  for (const std::string& geometry : geometries)
    for (double jit : jitter)
      for (double nu : poisson)
        for (double radius : radii)
          for (double e_hat : ehats) {
            const bool block = geometry == "block";
            std::string config = strprintf(
                "\"influence_radius\": %g, \"e_hat\": %g, \"poisson\": %g, \"jitter\": %g",
                radius, e_hat, nu, jit);
            solver::HpmParameters p;
            p.artificial_force_ratio = e_hat;
            p.influence_radius = radius;
            p.stabiliser = stabiliser;
            p.consistent_surface = closure;
            if (stabiliser == solver::Stabiliser::dispersion_free)
              config += strprintf(", \"stabiliser\": \"dispersion_free\", \"closure\": %s",
                                  closure ? "true" : "false");
            if (scheme == solver::TimeScheme::fourth_order)
              config += ", \"scheme\": \"fourth_order\"";
            try {
              const stability_cases::Case c =
                  stability_cases::build_case(geometry, nu, size, jit, radius);
              config = (block ? strprintf("\"block\": \"%s\", ", c.description.c_str())
                              : strprintf("\"geometry\": \"%s\", \"description\": \"%s\", "
                                          "\"particles\": %zu, ", geometry.c_str(),
                                          c.description.c_str(), c.particles.size())) +
                       config;
              const solver::HpmModel m(c.particles, c.materials, p);
              const auto t0 = std::chrono::steady_clock::now();
              const solver::StabilityEstimate est = solver::estimate_stability(m);
              const double t_est =
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              const double c_est = stability_cases::kVp * est.dt_limit / m.spacing() * 0.5 *
                                   solver::stable_omega_dt(scheme);
              double lo = 0.5 * c_est, hi = 1.5 * c_est;  // stable / unstable brackets
              // An estimate far above the limit: move the stable bracket down (never for the
              // block, whose limit is within 0.2 % of the estimate).
              bool lo_stable = std::isfinite(energy_error(m, lo, steps, scheme));
              while (!lo_stable && lo > 0.02 * c_est) {
                hi = lo;
                lo *= 0.5;
                lo_stable = std::isfinite(energy_error(m, lo, steps, scheme));
              }
              if (!lo_stable || std::isfinite(energy_error(m, hi, steps, scheme))) {
                std::printf("{\"benchmark\": \"stability_limit\", %s, \"error\": \"no bracket "
                            "in [0.02, 1.5] x the estimate\"}\n", config.c_str());
                continue;
              }
              while (hi - lo > 1e-3 * c_est) {
                const double mid = 0.5 * (lo + hi);
                (std::isfinite(energy_error(m, mid, steps, scheme)) ? lo : hi) = mid;
              }
              const double measured = 0.5 * (lo + hi);
              const double default_courant = 0.8 * c_est;
              const double err_default = energy_error(m, default_courant, steps, scheme);
              std::printf("{\"benchmark\": \"stability_limit\", %s, \"courant_estimated\": %.4f, "
                          "\"courant_measured\": %.4f, \"estimate_over_measured\": %.4f, ",
                          config.c_str(), c_est, measured, c_est / measured);
              if (!block) std::printf("\"measured_over_estimate\": %.4f, \"converged\": %s, ",
                                      measured / c_est, est.converged ? "true" : "false");
              std::printf("\"power_iterations\": %d, \"estimate_seconds\": %.3f, "
                          "\"default_courant\": %.4f, \"default_stable\": %s, "
                          "\"energy_error_at_default\": %.3e, \"steps\": %d}\n",
                          est.iterations, t_est, default_courant,
                          std::isfinite(err_default) ? "true" : "false", err_default, steps);
            } catch (const InputError& e) {
              std::string msg = e.what();
              for (char& ch : msg)
                if (ch == '"' || ch == '\n' || ch == '\\') ch = '\'';
              if (!block && config.find("geometry") == std::string::npos)
                config = strprintf("\"geometry\": \"%s\", ", geometry.c_str()) + config;
              std::printf("{\"benchmark\": \"stability_limit\", %s, \"error\": \"model: %s\"}\n",
                          config.c_str(), msg.c_str());
            }
            std::fflush(stdout);
          }
  return 0;
}
