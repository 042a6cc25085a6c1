// Removing Stormer-Verlet's time dispersion (output.remove_time_dispersion,
// postproc/time_dispersion) from real runs, through the scene parser and the set-up of
// `hpmseis run`:
//  (b) full space, h = 2 m, 20 Hz Ricker (23 points per S wavelength): HPM and FEM at the
//      default dt, corrected, against the same run at dt/8 (Verlet's error 64 times smaller);
//      HPM and FDM (4th order, whose spatial error is far below Verlet's) against the exact
//      solution;
//  (c) Lamb's problem at h = 1 m (source 3 m deep, surface receivers 130 and 200 m away, 50 Hz,
//      the paper's staircase surface and mps weight): raw and corrected against the exact Lamb
//      solution and against the run at dt/4, and the Rayleigh pulse's delay.
// The figures are those of docs/verification.md ("Removing the time dispersion").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cli/method_setup.hpp"
#include "cli/scene.hpp"
#include "cli/time_dispersion_output.hpp"
#include "core/format.hpp"
#include "postproc/green2d.hpp"
#include "postproc/lamb2d.hpp"
#include "postproc/time_dispersion.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;

namespace {

struct Record {
  std::vector<double> t, vx, vy, ux, uy;
};

class Collect : public solver::Observer {
 public:
  void samples(double t, const std::vector<solver::ReceiverSample>& v) override {
    if (records.empty()) records.resize(v.size());
    for (std::size_t r = 0; r < v.size(); ++r) {
      records[r].t.push_back(t);
      records[r].vx.push_back(v[r].vx);
      records[r].vy.push_back(v[r].vy);
      records[r].ux.push_back(v[r].ux);
      records[r].uy.push_back(v[r].uy);
    }
  }
  std::vector<Record> records;
};

struct MethodRun {
  std::vector<Record> raw, corrected;  ///< per receiver
  double dt = 0.0;
};

/// Runs the scene with `method`; a fine run (dt_divisor > 1) takes dt = (the default dt) /
/// dt_divisor and records every dt_divisor-th step, at the coarse run's sample times.
MethodRun run(const std::string& name, const std::string& scene_text, const std::string& method,
        int dt_divisor, std::vector<std::string> sets = {}) {
  const std::string path = hpmseis::testing::write_temp_file("tdc_" + name, "scene.toml", scene_text);
  auto set_up = [&](const app::Scene& scene, app::Discretisation& disc) {
    return method == "hpm"   ? app::setup_hpm(scene, disc)
           : method == "fem" ? app::setup_fem(scene, disc)
                             : app::setup_fdm(scene, disc);
  };
  MethodRun out;
  {
    const app::Scene scene = app::load_scene(path, sets);
    app::Discretisation disc = app::place_points(scene);
    out.dt = set_up(scene, disc).sim->time_step().dt;
  }
  if (dt_divisor > 1) sets.push_back("time.dt=" + strprintf("%.17g", out.dt / dt_divisor));
  const app::Scene scene = app::load_scene(path, sets);
  app::Discretisation disc = app::place_points(scene);
  app::MethodSetup setup = set_up(scene, disc);
  setup.sim->set_output_intervals(dt_divisor, 0);
  Collect c;
  setup.sim->run(c);
  out.raw = c.records;
  const postproc::TimeDispersionFilter filter = postproc::TimeDispersionFilter::for_source(
      setup.sim->time_step().dt, dt_divisor, c.records.front().t.size(),
      app::source_time_function(disc.sources));
  for (const Record& r : c.records) {
    const auto k = filter.apply({&r.vx, &r.vy, &r.ux, &r.uy},
                                {postproc::TraceKind::velocity, postproc::TraceKind::velocity,
                                 postproc::TraceKind::displacement,
                                 postproc::TraceKind::displacement});
    out.corrected.push_back({r.t, k[0], k[1], k[2], k[3]});
  }
  std::printf("%s %s: dt = %.6g s / %d, %zu samples, correction band %.4g Hz\n", method.c_str(),
              name.c_str(), out.dt, dt_divisor, c.records.front().t.size(),
              filter.band().end / (2.0 * M_PI));
  return out;
}

/// ||a - b|| / ||b|| over vx and vy together, samples with t1 <= t <= t2 (same sample times).
double misfit(const Record& a, const Record& b, double t1, double t2) {
  double d = 0.0, n = 0.0;
  for (std::size_t k = 0; k < b.t.size(); ++k) {
    if (b.t[k] < t1 - 1e-12 || b.t[k] > t2 + 1e-12) continue;
    EXPECT_NEAR(a.t[k], b.t[k], 1e-9);
    d += (a.vx[k] - b.vx[k]) * (a.vx[k] - b.vx[k]) + (a.vy[k] - b.vy[k]) * (a.vy[k] - b.vy[k]);
    n += b.vx[k] * b.vx[k] + b.vy[k] * b.vy[k];
  }
  return std::sqrt(d / n);
}

/// a(t) by 6-point Lagrange interpolation (>= 30 samples per period of the band edge here:
/// interpolation error ~1e-6).
double lagrange(const std::vector<double>& v, double dt, double t) {
  const double x = t / dt;
  const auto k0 = static_cast<std::ptrdiff_t>(std::floor(x)) - 2;
  double s = 0.0;
  for (std::ptrdiff_t i = k0; i < k0 + 6; ++i) {
    if (i < 0 || i >= static_cast<std::ptrdiff_t>(v.size())) continue;
    double w = 1.0;
    for (std::ptrdiff_t j = k0; j < k0 + 6; ++j)
      if (j != i) w *= (x - static_cast<double>(j)) / static_cast<double>(i - j);
    s += w * v[static_cast<std::size_t>(i)];
  }
  return s;
}

/// The delay of a's vy pulse against b's on [t1, t2] (s): the shift s maximising the
/// normalised correlation of a(t + s) with b(t), to 1e-7 s.
double delay(const Record& a, const Record& b, double t1, double t2) {
  const double dt = a.t[1] - a.t[0];
  auto corr = [&](double s) {
    double ab = 0.0, aa = 0.0;
    for (std::size_t k = 0; k < b.t.size(); ++k) {
      if (b.t[k] < t1 || b.t[k] > t2) continue;
      const double va = lagrange(a.vy, dt, b.t[k] + s);
      ab += va * b.vy[k];
      aa += va * va;
    }
    return ab / std::sqrt(aa);
  };
  double best = 0.0, c_best = corr(0.0);
  for (double s = -1e-3; s <= 1e-3; s += 1e-5)
    if (const double c = corr(s); c > c_best) {
      c_best = c;
      best = s;
    }
  for (double step = 5e-6; step > 1e-7; step *= 0.5)  // refine
    for (double s : {best - step, best + step})
      if (const double c = corr(s); c > c_best) {
        c_best = c;
        best = s;
      }
  return best;
}

constexpr double kVp = 4000.0, kVs = 2310.0, kRho = 2700.0;

// (b) The full space: a 600 m box, x-force at its centre, receiver 150 m away at 45 degrees.
// The first box reflection reaches it at 0.1363 s (`hpmseis exact` says so), so the exact
// comparison ends there; the comparison with dt/8 covers the whole 0.2 s.
const char* kFullSpace = R"(
[domain]
type = "box"
xmin = 0.0
xmax = 600.0
ymin = -600.0
ymax = 0.0
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[particles]
spacing = 2.0
[hpm]
stabiliser = "kondo"
weight = "mps"
artificial_force = 0.5
[fdm]
order = 4
[time]
scheme = "verlet"
duration = 0.2
[[source]]
position = [300.0, -300.0]
direction = [1.0, 0.0]
amplitude = 1.0e6
f0 = 20.0
t0 = 0.06
[[receiver]]
name = "R1"
position = [406.066017178, -193.933982822]
)";
constexpr double kFullSpaceExactEnd = 0.136;

Record full_space_exact(const std::vector<double>& times) {
  const postproc::ExactSeismogram e = postproc::full_space_line_force(
      {kVp, kVs, kRho}, {{300.0, -300.0}, {1.0, 0.0}, 1e6, 20.0, 0.06},
      {406.066017178, -193.933982822}, times);
  return {e.t, e.vx, e.vy, e.ux, e.uy};
}

}  // namespace

TEST(TimeDispersionVerification, FullSpaceHpmAndFemAgainstDtOver8FdmAgainstTheExactSolution) {
  const MethodRun coarse = run("fullspace", kFullSpace, "hpm", 1);
  const MethodRun fine = run("fullspace", kFullSpace, "hpm", 8);
  const Record& raw = coarse.raw[0];
  const Record& tdc = coarse.corrected[0];
  const Record& ref = fine.raw[0];
  ASSERT_EQ(raw.t.size(), ref.t.size());
  const double end = raw.t.back();
  const double raw_fine = misfit(raw, ref, 0.0, kFullSpaceExactEnd);
  const double tdc_fine = misfit(tdc, ref, 0.0, kFullSpaceExactEnd);
  const double raw_fine_all = misfit(raw, ref, 0.0, end), tdc_fine_all = misfit(tdc, ref, 0.0, end);
  // The dt/8 run recorded every 8th step, corrected too: both corrected runs are the same
  // time-exact answer.
  const double tdc_tdc = misfit(tdc, fine.corrected[0], 0.0, kFullSpaceExactEnd);
  const Record exact = full_space_exact(raw.t);
  const double raw_exact = misfit(raw, exact, 0.0, kFullSpaceExactEnd);
  const double tdc_exact = misfit(tdc, exact, 0.0, kFullSpaceExactEnd);
  const double fine_exact = misfit(ref, exact, 0.0, kFullSpaceExactEnd);
  std::printf("HPM full space, t <= %.3f s: against dt/8 raw %.3e corrected %.3e (factor %.1f); "
              "whole 0.2 s: raw %.3e corrected %.3e\n",
              kFullSpaceExactEnd, raw_fine, tdc_fine, raw_fine / tdc_fine, raw_fine_all, tdc_fine_all);
  std::printf("HPM full space against the exact solution: raw %.4f, corrected %.4f, dt/8 %.4f\n",
              raw_exact, tdc_exact, fine_exact);
  std::printf("HPM full space, corrected against dt/8 corrected (sampled every 8th step): %.3e\n",
              tdc_tdc);
  // Measured: 2.69e-3 -> 4.6e-5 (58x) before the reflections, 2.96e-3 -> 2.9e-4 over the whole
  // trace (it ends while the reflections pass: the end of a trace, docs/method.md).
  EXPECT_GT(raw_fine, 2.4e-3);
  EXPECT_LT(tdc_fine, 8e-5);
  EXPECT_GT(raw_fine / tdc_fine, 30.0);
  // Measured 1.76e-5: what is left of each run's Verlet error (1/64 of the raw run's in the
  // dt/8 run, 4.2e-5) is gone from both.
  EXPECT_LT(tdc_tdc, 3e-5);
  EXPECT_GT(raw_fine_all, 2.6e-3);
  EXPECT_LT(tdc_fine_all, 4.5e-4);
  // Against the exact solution the corrected run is the dt/8 run (within 1 % of its misfit):
  // measured raw 0.229 %, corrected 0.428 %. HPM's spatial error here (waves
  // slow) is larger than Verlet's (waves fast), which cancels part of it in the raw run.
  EXPECT_NEAR(tdc_exact, fine_exact, 0.01 * fine_exact);
  EXPECT_NEAR(raw_exact, 0.00229, 0.0005);
  EXPECT_NEAR(tdc_exact, 0.00428, 0.0005);

  // FDM, 4th order in space: its spatial error is far below Verlet's, so the corrected trace is
  // much closer to the exact solution than the raw one (measured 8.43e-4 -> 1.41e-4, 6.0x).
  const MethodRun fdm = run("fullspace", kFullSpace, "fdm", 1);
  const Record fdm_exact = full_space_exact(fdm.raw[0].t);
  const double fdm_raw = misfit(fdm.raw[0], fdm_exact, 0.0, kFullSpaceExactEnd);
  const double fdm_tdc = misfit(fdm.corrected[0], fdm_exact, 0.0, kFullSpaceExactEnd);
  std::printf("FDM-4 full space against the exact solution: raw %.3e corrected %.3e (factor %.1f)\n",
              fdm_raw, fdm_tdc, fdm_raw / fdm_tdc);
  EXPECT_GT(fdm_raw, 7e-4);
  EXPECT_LT(fdm_tdc, 2.0e-4);
  EXPECT_GT(fdm_raw / fdm_tdc, 4.0);

  // FEM (Q4, lumped mass, the same kick-drift-kick Verlet) against itself at dt/8: measured
  // 1.67e-3 -> 2.96e-5 (57x).
  const MethodRun fem = run("fullspace", kFullSpace, "fem", 1);
  const MethodRun fem_fine = run("fullspace", kFullSpace, "fem", 8);
  const double fem_raw = misfit(fem.raw[0], fem_fine.raw[0], 0.0, kFullSpaceExactEnd);
  const double fem_tdc = misfit(fem.corrected[0], fem_fine.raw[0], 0.0, kFullSpaceExactEnd);
  std::printf("FEM full space, t <= %.3f s: against dt/8 raw %.3e corrected %.3e (factor %.1f)\n",
              kFullSpaceExactEnd, fem_raw, fem_tdc, fem_raw / fem_tdc);
  EXPECT_GT(fem_raw, 1.4e-3);
  EXPECT_LT(fem_tdc, 6e-5);
  EXPECT_GT(fem_raw / fem_tdc, 30.0);
}

namespace {

// (c) Lamb's problem: a 600 m x 250 m box of rock, free on every side; a downward 50 Hz line
// force 3 m below the surface at x = 200 m; receivers on the surface 130 and 200 m away. The
// first box reflections reach them at 0.1324 and 0.1379 s (`hpmseis exact --half-space`), which
// end the Rayleigh windows t_R +- 1.5 / f0 there.
const char* kLamb = R"(
[domain]
type = "box"
xmin = 0.0
xmax = 600.0
ymin = -250.0
ymax = 0.0
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[particles]
spacing = 1.0
surface = "staircase"
[hpm]
stabiliser = "kondo"
weight = "mps"
artificial_force = 0.5
[time]
scheme = "verlet"
duration = 0.15
[[source]]
position = [200.0, -3.0]
direction = [0.0, -1.0]
amplitude = 1.0e6
f0 = 50.0
t0 = 0.024
[[receiver]]
name = "R130"
position = [330.0, 0.0]
on_surface = true
[[receiver]]
name = "R200"
position = [400.0, 0.0]
on_surface = true
)";

}  // namespace

TEST(TimeDispersionVerification, LambAtOneMetreRawAndCorrected) {
  const MethodRun coarse = run("lamb", kLamb, "hpm", 1);
  const MethodRun fine = run("lamb", kLamb, "hpm", 4);
  const double c_r = postproc::rayleigh_speed(kVp, kVs);
  const double offsets[2] = {130.0, 200.0}, reflection[2] = {0.1324, 0.1379};
  // Measured (R130, R200): misfit against the exact solution raw 2.20 / 2.74 %, corrected
  // 2.85 / 4.00 %, dt/4 2.80 / 3.90 %; Rayleigh delay raw 0.040 / 0.059 ms, corrected 0.067 /
  // 0.100 ms, dt/4 0.065 / 0.098 ms.
  const double want_raw[2] = {0.0220, 0.0274}, want_tdc[2] = {0.0285, 0.0400};
  const double want_fine[2] = {0.0280, 0.0390};
  const double want_raw_fine[2] = {0.01189, 0.01795}, want_tdc_fine[2] = {0.00079, 0.00120};
  const double want_delay_raw[2] = {0.0397e-3, 0.0586e-3}, want_delay_tdc[2] = {0.0670e-3, 0.1000e-3};
  const double want_delay_fine[2] = {0.0653e-3, 0.0975e-3};
  for (std::size_t r = 0; r < 2; ++r) {
    const Record& raw = coarse.raw[r];
    const Record& tdc = coarse.corrected[r];
    const Record& ref = fine.raw[r];
    const postproc::ExactSeismogram e = postproc::lamb_line_force(
        {kVp, kVs, kRho, 0.0}, {200.0, 3.0, {0.0, -1.0}, 1e6, 50.0, 0.024}, 200.0 + offsets[r],
        raw.t);
    const Record exact{e.t, e.vx, e.vy, e.ux, e.uy};
    const double t_r = offsets[r] / c_r + 0.024;
    const double t1 = t_r - 1.5 / 50.0, t2 = std::min(t_r + 1.5 / 50.0, reflection[r]);
    const double m_raw = misfit(raw, exact, t1, t2), m_tdc = misfit(tdc, exact, t1, t2);
    const double m_fine = misfit(ref, exact, t1, t2);
    const double raw_fine = misfit(raw, ref, t1, t2), tdc_fine = misfit(tdc, ref, t1, t2);
    const double d_raw = delay(raw, exact, t1, t2), d_tdc = delay(tdc, exact, t1, t2);
    const double d_fine = delay(ref, exact, t1, t2);
    std::printf("Lamb h = 1 m, %3.0f m (Rayleigh window %.4f-%.4f s): against the exact solution "
                "raw %.4f corrected %.4f dt/4 %.4f; against dt/4 raw %.5f corrected %.5f; "
                "Rayleigh delay raw %.4f corrected %.4f dt/4 %.4f ms\n",
                offsets[r], t1, t2, m_raw, m_tdc, m_fine, raw_fine, tdc_fine, 1e3 * d_raw,
                1e3 * d_tdc, 1e3 * d_fine);
    // The corrected run is the dt -> 0 run: against dt/4 (which keeps 1/16 of Verlet's error)
    // it differs by about 1/15 of what the raw run does (measured 15x at both receivers), and
    // its Rayleigh delay is dt/4's plus 1/15 of the step from raw to dt/4.
    EXPECT_LT(tdc_fine, raw_fine / 10.0);
    EXPECT_NEAR(d_tdc, d_fine + (d_fine - d_raw) / 15.0, 4e-6);
    EXPECT_GT(d_tdc, d_raw + 2e-5);  // removing Verlet's speed-up delays the Rayleigh wave
    // The figures of docs/verification.md (this configuration: staircase, mps weight).
    EXPECT_NEAR(m_raw, want_raw[r], 0.1 * want_raw[r]);
    EXPECT_NEAR(m_tdc, want_tdc[r], 0.1 * want_tdc[r]);
    EXPECT_NEAR(m_fine, want_fine[r], 0.1 * want_fine[r]);
    EXPECT_NEAR(raw_fine, want_raw_fine[r], 0.1 * want_raw_fine[r]);
    EXPECT_NEAR(tdc_fine, want_tdc_fine[r], 0.2 * want_tdc_fine[r]);
    EXPECT_NEAR(d_raw, want_delay_raw[r], 5e-6);
    EXPECT_NEAR(d_tdc, want_delay_tdc[r], 5e-6);
    EXPECT_NEAR(d_fine, want_delay_fine[r], 5e-6);
  }
}
