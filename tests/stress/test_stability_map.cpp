// Representative points of the stability map (docs/stability.md, bench/stability_limit): each
// configuration runs 4000 steps at the default dt, 0.8 of the start-up estimate
// (solver::estimate_stability), from a broadband initial velocity that excites the fastest
// mode, and the energy error max |H - H0| / H0 must stay at the bounded Stormer-Verlet level;
// the same points with the fourth-order time scheme (FourthOrder/..., at 0.8 of its own limit
// sqrt(12) / omega_max).
// A blow-up exceeds it by orders of magnitude; HPMSEIS_STRESS_SAFETY=1.1 runs the same cases
// above the estimate (they must then fail: the check of the check, docs/stability.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <string>

#include "bench/stability_cases.hpp"
#include "solver/hpm/stability.hpp"

using namespace hpmseis;

namespace {

struct MapPoint {
  const char* name;  // the gtest name
  const char* geometry;
  double radius, e_hat, poisson, jitter;
  bool defaults = false;  ///< hpmseis's default operator: dispersion-free, consistent surface
};
// ctest shows this instead of the bytes of the struct.
void PrintTo(const MapPoint& p, std::ostream* os) { *os << p.geometry; }

// Bounded Stormer-Verlet error at 0.8 of the limit: 4e-3 .. 2.5e-2 over the map (largest at
// r_e = 3 h); a blow-up is reported as infinity once above 1.
constexpr double kMaxEnergyError = 5e-2;
// The fourth-order scheme at 0.8 of sqrt(12) / omega_max (omega dt up to 2.77 on the fastest
// modes, whose physical energy differs more from the scheme's conserved one): measured up to
// 4.1e-2 (column1x2_r2_5; Verlet's largest 1.4e-2). At 1.1 of the estimate all 35 points fail.
constexpr double kMaxEnergyErrorFourthOrder = 5e-2;
constexpr int kSteps = 4000;

double safety() {
  const char* s = std::getenv("HPMSEIS_STRESS_SAFETY");
  return s ? std::atof(s) : 0.8;
}

/// Runs point p at the default dt of `scheme` and returns the energy error (and the failure
/// message's context).
void check_point(const MapPoint& p, solver::TimeScheme scheme, double max_error) {
  const stability_cases::Case c =
      stability_cases::build_case(p.geometry, p.poisson, 40, p.jitter, p.radius);
  solver::HpmParameters hp;
  hp.influence_radius = p.radius;
  hp.artificial_force_ratio = p.e_hat;
  if (p.defaults) {
    hp.stabiliser = solver::Stabiliser::dispersion_free;
    hp.consistent_surface = true;
  }
  const solver::HpmModel m(c.particles, c.materials, hp);
  const solver::StabilityEstimate est = solver::estimate_stability(m);
  const double courant = safety() * stability_cases::kVp * est.dt_limit / m.spacing() * 0.5 *
                         solver::stable_omega_dt(scheme);
  const double err = stability_cases::energy_error(m, courant, kSteps, scheme);
  std::printf("%s, %s: max |H - H0| / H0 = %.3e at Courant %.4f\n", p.name,
              scheme == solver::TimeScheme::verlet ? "verlet" : "fourth order", err, courant);
  EXPECT_LT(err, max_error) << c.description << ": " << c.particles.size()
                            << " particles, Courant " << courant << " (" << safety()
                            << " of the estimate, " << est.method << ")";
}

class StabilityMap : public ::testing::TestWithParam<MapPoint> {};

TEST_P(StabilityMap, DefaultDtKeepsEnergyBounded) {
  check_point(GetParam(), solver::TimeScheme::verlet, kMaxEnergyError);
}

TEST_P(StabilityMap, FourthOrderDefaultDtKeepsEnergyBounded) {
  check_point(GetParam(), solver::TimeScheme::fourth_order, kMaxEnergyErrorFourthOrder);
}

INSTANTIATE_TEST_SUITE_P(
    Points, StabilityMap,
    ::testing::Values(MapPoint{"slope80", "slope80", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"peak1", "peak1", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"peak1_no_art", "peak1", 1.9, 0.0, 0.25, 0.0},
                      MapPoint{"column1x2_r2_5", "column1x2", 2.5, 0.5, 0.25, 0.0},
                      MapPoint{"column2", "column2", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"ridge1", "ridge1", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"cavity", "cavity", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"conforming30", "conforming30", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"contrast10", "contrast10", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"jitter30", "block", 1.9, 0.5, 0.25, 0.3},
                      MapPoint{"ehat2", "block", 1.9, 2.0, 0.25, 0.0},
                      MapPoint{"poisson045", "slope80", 1.9, 0.5, 0.45, 0.0},
                      // Steep terrain the user brings, in the three surface modes.
                      MapPoint{"wavy65", "wavy65", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"wavy65_fitted", "wavy65_fitted", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"wavy65_conforming", "wavy65_conforming", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"wavy80", "wavy80", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"wavy80_fitted", "wavy80_fitted", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"wavy80_conforming", "wavy80_conforming", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"peaks", "peaks", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"peaks_fitted", "peaks_fitted", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"peaks_conforming", "peaks_conforming", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"cliffends", "cliffends", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"cliffends_fitted", "cliffends_fitted", 1.9, 0.5, 0.25, 0.0},
                      MapPoint{"cliffends_conforming", "cliffends_conforming", 1.9, 0.5, 0.25, 0.0},
                      // The default operator (the consistent surface where the top is smooth;
                      // a 60-degree staircase once lost positivity with a wider rule).
                      MapPoint{"defaults_block", "block", 1.9, 0.0, 0.25, 0.0, true},
                      MapPoint{"defaults_slope30", "slope30", 1.9, 0.0, 0.25, 0.0, true},
                      MapPoint{"defaults_slope60", "slope60", 1.9, 0.0, 0.25, 0.0, true},
                      MapPoint{"defaults_slope80", "slope80", 1.9, 0.0, 0.25, 0.0, true},
                      MapPoint{"defaults_wavy30_fitted", "wavy30_fitted", 1.9, 0.0, 0.25, 0.0, true},
                      MapPoint{"defaults_wavy65_fitted", "wavy65_fitted", 1.9, 0.0, 0.25, 0.0, true},
                      MapPoint{"defaults_peaks_fitted", "peaks_fitted", 1.9, 0.0, 0.25, 0.0, true},
                      MapPoint{"defaults_cliffends_fitted", "cliffends_fitted", 1.9, 0.0, 0.25, 0.0, true},
                      MapPoint{"defaults_peak1", "peak1", 1.9, 0.0, 0.25, 0.0, true},
                      MapPoint{"defaults_ridge1", "ridge1", 1.9, 0.0, 0.25, 0.0, true},
                      MapPoint{"defaults_poisson045", "wavy65_fitted", 1.9, 0.0, 0.45, 0.0, true}),
    [](const ::testing::TestParamInfo<MapPoint>& point) { return std::string(point.param.name); });

}  // namespace
