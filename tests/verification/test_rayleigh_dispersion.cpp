// The dispersion analysis (bench/dispersion) against time-domain runs: a narrow-band Rayleigh
// packet ([initial_wave] type = "rayleigh", cycles = 3) on a flat box surface is run with the
// scene's defaults (whatever surface treatment, weight and artificial force they are) at the
// default time step, and its phase velocity at f0 between two surface receivers 10 Rayleigh
// wavelengths apart (from the phase of the traces' Fourier transforms at f0) must equal the
// analysis' phase velocity of the same operator at that frequency with Verlet's time dispersion
// at the run's Courant number. Two resolutions, 18.5 and 37 points per S wavelength (h = 2 m),
// where the analysis predicts different errors: the runs must follow. The packet's amplitude
// spectrum exp(-((k - k0) L / 2)^2), L = 3 wavelengths, falls to 1/e at k0 (1 -+ 1/(3 pi)) =
// k0 (1 -+ 0.106), i.e. 16.7-20.7 and 33.4-41.4 points per S wavelength; the phase is read at
// f0 itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/dispersion/dispersion.hpp"
#include "cli/method_setup.hpp"
#include "cli/pipeline.hpp"
#include "cli/scene.hpp"
#include "core/format.hpp"
#include "postproc/lamb2d.hpp"
#include "tests/support/measured.hpp"
#include "tests/support/scene_run.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;

namespace {

constexpr double kVp = 4000.0, kVs = 2310.0, kH = 2.0, kPi = 3.14159265358979323846;
constexpr double kCycles = 3.0, kSeparation = 10.0;  // envelope L and receiver distance, in lambda_R

struct Measurement {
  double measured = 0.0;        ///< c / c_R - 1 from the run (vy)
  double measured_vx = 0.0;     ///< the same from vx
  double predicted = 0.0;       ///< analysis with the run's time scheme at its Courant number
  double semi_discrete = 0.0;   ///< analysis without time dispersion
  double courant = 0.0;
};

/// Phase of sum_n v(t_n) exp(-i w t_n).
std::complex<double> fourier(const std::vector<double>& t, const std::vector<double>& v, double w) {
  std::complex<double> s = 0.0;
  for (std::size_t n = 0; n < t.size(); ++n) s += v[n] * std::exp(std::complex<double>(0.0, -w * t[n]));
  return s;
}

/// Phase velocity from the phase delay of b behind a at angular frequency w over distance dx,
/// the 2 pi ambiguity resolved with the speed `guess`.
double phase_velocity(const std::vector<double>& t, const std::vector<double>& a,
                      const std::vector<double>& b, double w, double dx, double guess) {
  const double arg = std::arg(fourier(t, b, w) / fourier(t, a, w));  // -w tau mod 2 pi
  const double n = std::round((w * dx / guess + arg) / (2.0 * kPi));
  return w * dx / (2.0 * kPi * n - arg);
}

Measurement measure(double ppw, const std::vector<std::string>& sets = {}) {
  const double cr = postproc::rayleigh_speed(kVp, kVs), f0 = kVs / (ppw * kH);
  const double lambda = cr / f0, envelope = kCycles * lambda, sponge = kVp / f0;
  // Packet at x0 (spanning x0 -+ 3 L), receivers at x0 + 3.5 L and 10 wavelengths further,
  // the right sponge 3.5 L beyond the second: both receivers see the whole packet before any
  // reflection; depth 3 wavelengths above the bottom sponge (the mode is e^-7 there).
  auto on_lattice = [](double x) { return kH * std::round(x / kH); };
  const double x0 = on_lattice(sponge + 3.5 * envelope), x1 = on_lattice(x0 + 3.5 * envelope);
  const double x2 = on_lattice(x1 + kSeparation * lambda);
  const double xmax = on_lattice(x2 + 3.5 * envelope + sponge), depth = on_lattice(3 * lambda + sponge);
  const double duration = (x2 - x0 + 3.5 * envelope) / cr;
  const std::string text = strprintf(R"(
[domain]
type = "box"
xmin = 0.0
xmax = %.1f
ymin = %.1f
ymax = 0.0
[[material]]
name = "rock"
vp = %g
vs = %g
rho = 2700.0
[particles]
spacing = %g
[boundary]
absorbing = ["left", "right", "bottom"]
[time]
duration = %.6f
[initial_wave]
type = "rayleigh"
f0 = %.8g
x0 = %.1f
cycles = %g
[[receiver]]
name = "near"
position = [%.1f, 0.0]
[[receiver]]
name = "far"
position = [%.1f, 0.0]
)",
                                     xmax, -depth, kVp, kVs, kH, duration, f0, x0, kCycles, x1, x2);
  const std::string path = hpmseis::testing::write_temp_file(
      strprintf("rayleigh_dispersion_%g", ppw), "scene.toml", text);
  const app::Scene scene = app::load_scene(path, sets);
  app::Discretisation disc = app::place_points(scene);
  app::MethodSetup setup = app::setup_hpm(scene, disc);
  hpmseis::testing::CollectTraces traces;
  setup.sim->run(traces);
  const double w = 2.0 * kPi * f0, dx = x2 - x1;
  Measurement m;
  m.courant = setup.sim->time_step().courant;
  const auto& a = traces.traces[0];
  const auto& b = traces.traces[1];
  m.measured = phase_velocity(a.t, a.vy, b.vy, w, dx, cr) / cr - 1.0;
  m.measured_vx = phase_velocity(a.t, a.vx, b.vx, w, dx, cr) / cr - 1.0;

  // The analysis of the scene's own operator (h = rho = vs = 1 units: only vp / vs matters).
  dispersion::Medium medium;
  const double r2 = (kVp / kVs) * (kVp / kVs);
  medium.poisson = (r2 - 2.0) / (2.0 * (r2 - 1.0));
  dispersion::StripSpec spec;
  spec.surface = scene.surface;
  spec.depth = 3.5 * ppw * medium.rayleigh() + 2.0 * scene.hpm.influence_radius + 3.0;
  const dispersion::RayleighAnalysis ra(scene.hpm, medium, spec);
  const dispersion::RayleighResult r = ra.at(ppw, m.courant);
  const bool fourth = setup.sim->time_step().scheme == solver::TimeScheme::fourth_order;
  m.predicted = (fourth ? r.v.c_f_fourth : r.v.c_f_verlet) / medium.rayleigh() - 1.0;
  m.semi_discrete = r.v.c_f / medium.rayleigh() - 1.0;
  std::printf("%g points per S wavelength (f0 = %.3f Hz, %s surface, %zu particles, %zu steps, "
              "Courant %.4f): c/c_R - 1 measured %+.5f %% (vx %+.5f %%), analysis with %s "
              "%+.5f %%, semi-discrete %+.5f %%\n",
              ppw, f0, particles::surface_mode_name(scene.surface), setup.n_points,
              setup.sim->time_step().n_steps, m.courant, 100 * m.measured, 100 * m.measured_vx,
              fourth ? "the fourth-order scheme" : "Verlet",
              100 * m.predicted, 100 * m.semi_discrete);
  return m;
}

}  // namespace

TEST(RayleighDispersion, TimeDomainSpeedFollowsTheAnalysisWithVerlet) {
  // The paper's operator (natural surface): its runs follow the analysis to round-off.
  const std::vector<std::string> paper = {"hpm.stabiliser=kondo", "particles.surface=staircase",
                                          "time.scheme=verlet"};
  const Measurement coarse = measure(18.5, paper), fine = measure(37.0, paper);
  for (const Measurement* m : {&coarse, &fine}) {
    // Measured (docs/method.md, "Dispersion of the operator"): the run and the analysis agree
    // to 3e-7 (18.5 ppw) and 5e-7 (37 ppw) of c_R, from vy and from vx.
    EXPECT_NEAR(m->measured, m->predicted, 2e-6);
    EXPECT_NEAR(m->measured_vx, m->predicted, 2e-6);
  }
  // The runs follow the change the analysis predicts between the resolutions (-0.1916 % of
  // c_R; measured -0.1915 %) ...
  EXPECT_NEAR(fine.measured - coarse.measured, fine.predicted - coarse.predicted, 2e-6);
  // ... and Verlet's time dispersion is seen: at 18.5 ppw it moves the speed by +0.122 %.
  EXPECT_GT(std::fabs(coarse.measured - coarse.semi_discrete), 1e-3);
}

// The defaults (dispersion-free stabiliser, consistent surface, the fourth-order time scheme):
// the runs follow the analysis with that scheme's time dispersion to 1.7e-7 of c_R at 18.5 ppw
// and 1.2e-8 at 37 ppw (measured +0.06464 / -0.00078 % against +0.06462 / -0.00078 %). (With
// Verlet the runs were 7.2e-5 and 1.8e-5 off its analysis, which the packet's start from the
// continuum's eigenfunction was taken to explain; with the fourth-order scheme and its start
// that difference is not seen.)
TEST(RayleighDispersion, TimeDomainSpeedOfTheDefaultsFollowsTheAnalysis) {
  using hpmseis::testing::expect_at_most;
  const Measurement coarse = measure(18.5), fine = measure(37.0);
  expect_at_most("|run - analysis| at 18.5 ppw, defaults", std::fabs(coarse.measured - coarse.predicted), 1.7e-7, 1.5, 2e-7);
  expect_at_most("|run - analysis| at 37 ppw, defaults", std::fabs(fine.measured - fine.predicted), 1.2e-8, 1.5, 2e-7);
  EXPECT_NEAR(coarse.measured_vx, coarse.measured, 1e-6);
  EXPECT_NEAR(fine.measured_vx, fine.measured, 1e-6);
  // The convergence the analysis predicts, measured the same: +0.0646 % at 18.5 ppw, -0.0008 %
  // at 37 (the natural surface: -0.06 % and -0.16 %).
  expect_at_most("|run| at 18.5 ppw, defaults (c/c_R - 1)", std::fabs(coarse.measured), 6.46e-4, 1.1);
  expect_at_most("|run| at 37 ppw, defaults (c/c_R - 1)", std::fabs(fine.measured), 7.8e-6, 1.25, 2e-6);
}

namespace {

/// c / c_R - 1 of the Rayleigh wave at the frequency, without time dispersion, for the
/// dispersion-free stabiliser with or without the consistent free surface (nu = 0.25, mps
/// weight, r_e = 1.9 h), on a surface y = x p / q (staircase when flat, fitted otherwise, cut
/// 0.3 h above a lattice cell edge at x = 0), or on a flat fitted surface `flat_offset` h above
/// a lattice cell edge.
std::vector<double> rayleigh_errors(bool consistent, int p, int q, const std::vector<double>& ppws,
                                    double flat_offset = -1.0) {
  solver::HpmParameters params;
  params.stabiliser = solver::Stabiliser::dispersion_free;
  params.consistent_surface = consistent;
  const dispersion::Medium medium;
  dispersion::StripSpec spec;
  const bool fitted = p != 0 || flat_offset >= 0.0;
  spec.surface = fitted ? particles::SurfaceMode::fitted : particles::SurfaceMode::staircase;
  spec.slope_p = p;
  spec.slope_q = q;
  spec.offset = p != 0 ? 0.3 : std::max(flat_offset, 0.0);
  double max_ppw = 0.0;
  for (double w : ppws) max_ppw = std::max(max_ppw, w);
  spec.depth = 3.5 * max_ppw * medium.rayleigh() / medium.vs() + 2.0 * params.influence_radius + 3.0;
  const dispersion::RayleighAnalysis ra(params, medium, spec);
  std::vector<double> out;
  for (double w : ppws) out.push_back(ra.at(w, 0.0).v.c_f / medium.rayleigh() - 1.0);
  return out;
}

}  // namespace

// The consistent free surface (docs/method.md, "The consistent free surface") against the
// natural one, both with the dispersion-free stabiliser: the analysis of the operator the
// kernel builds (time error excluded). Recorded values (docs/method.md tables): flat
// +0.0649 / -0.00077 / -0.00070 / -0.00012 % at 18.5 / 37 / 74 / 148 points per S wavelength,
// a flat fitted surface 0.3 h off the lattice +0.0193 / +0.0033 / +0.0050 %, slope 1/4 (fitted)
// -0.0361 / -0.0128 / -0.0028 %, slope 1/2 +0.0638 / -0.0030 / -0.0039 %; the natural surface
// (flat) -0.0560 / -0.1618 / -0.0648 %. (With the boundary terms extrapolated linearly: flat
// +0.1438 / +0.0098 / +0.0004 %; with the fitted shift faded over the top four rows: the
// offset flat surface +0.25 / +0.064 / +0.013 %, slope 1/2 -0.0325 % at 37 ppw.)
TEST(RayleighDispersion, ConsistentSurfaceConvergesWhereTheNaturalOneDoesNot) {
  using hpmseis::testing::expect_as_measured;
  using hpmseis::testing::expect_at_most;
  const std::vector<double> ppw = {18.5, 37.0, 74.0};
  const auto flat = rayleigh_errors(true, 0, 1, {18.5, 37.0, 74.0, 148.0});
  const auto offset = rayleigh_errors(true, 0, 1, ppw, 0.3);
  const auto quarter = rayleigh_errors(true, 1, 4, ppw);
  const auto half = rayleigh_errors(true, 1, 2, ppw);
  const auto natural = rayleigh_errors(false, 0, 1, ppw);
  // 18.5 ppw: the surface's leading error, as measured (both ways: a change moves the docs).
  expect_as_measured("flat, consistent, 18.5 ppw (%)", 100 * flat[0], 0.06486, 0.05);
  expect_as_measured("flat fitted 0.3 h off the lattice, 18.5 ppw (%)", 100 * offset[0], 0.0193, 0.05);
  expect_as_measured("slope 1/4, consistent, 18.5 ppw (%)", 100 * quarter[0], -0.0361, 0.05);
  expect_as_measured("slope 1/2, consistent, 18.5 ppw (%)", 100 * half[0], 0.0638, 0.05);
  // 37 ppw and beyond: within 0.001 % on the flat surface from 37 ppw on, converging from
  // 18.5 to 74 (order 3.27 measured, 3.0 asserted) and from 74 to 148 (2.61, 2.3 asserted);
  // within 0.013 % on the offset surface and the slopes.
  expect_at_most("|flat, consistent, 37 ppw| (%)", 100 * std::fabs(flat[1]), 0.000769);
  expect_at_most("|flat, consistent, 74 ppw| (%)", 100 * std::fabs(flat[2]), 0.000702);
  EXPECT_GE(0.5 * std::log2(std::fabs(flat[0] / flat[2])), 3.0);
  EXPECT_GE(std::log2(std::fabs(flat[2] / flat[3])), 2.3);
  expect_at_most("|flat fitted 0.3 h off, 37 ppw| (%)", 100 * std::fabs(offset[1]), 0.0033);
  expect_at_most("|flat fitted 0.3 h off, 74 ppw| (%)", 100 * std::fabs(offset[2]), 0.0050);
  expect_at_most("|slope 1/4, consistent, 37 ppw| (%)", 100 * std::fabs(quarter[1]), 0.0128);
  expect_at_most("|slope 1/2, consistent, 37 ppw| (%)", 100 * std::fabs(half[1]), 0.0030);
  // What is left on slopes converges slowly (-0.0028 % at 74 ppw and -0.0025 % at 148 on 1/4;
  // -0.0039 % at 74 on 1/2), asserted as measured so that a fix updates the docs.
  expect_as_measured("slope 1/4, consistent, 74 ppw (%)", 100 * quarter[2], -0.00282, 0.2);
  expect_as_measured("slope 1/2, consistent, 74 ppw (%)", 100 * half[2], -0.00390, 0.2);
  // The natural surface with the same interior: 200 times the error at 37 ppw, no convergence
  // between 18.5 and 37 (a wrong surface fails the thresholds above).
  expect_as_measured("flat, natural, 37 ppw (%)", 100 * natural[1], -0.1618, 0.05);
  EXPECT_GT(std::fabs(natural[1]), 10.0 * std::fabs(flat[1]));
}
