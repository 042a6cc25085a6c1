// Lamb's problem on a flat free surface: HPM with the staircase surface (the paper's) and with
// the conforming surface against the exact solution, for a vertical line force on the surface
// and receivers on the surface 150-300 m away: Rayleigh-wave speed, retrograde polarisation,
// H/V ratio and waveform misfit, at h = 1 m and 0.5 m.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli/pipeline.hpp"
#include "cli/scene.hpp"
#include "core/format.hpp"
#include "postproc/lamb2d.hpp"
#include "postproc/misfit.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "tests/support/measured.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;

namespace {

constexpr double kVp = 4000.0, kVs = 2310.0, kRho = 2700.0, kF0 = 50.0, kT0 = 0.024;
constexpr double kX0 = 230.0;  // source on the surface
const double kOffsets[] = {150.0, 300.0};

// The box keeps every reflection out of the Rayleigh windows (they end at 0.19 s at 300 m):
// its sides and bottom are at least 230 m, 230 m and 400 m away.
const char* kScene = R"(
[domain]
type = "box"
xmin = 0.0
xmax = 760.0
ymin = -400.0
ymax = 0.0
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[particles]
spacing = 1.0
[time]
duration = 0.2
[[source]]
position = [230.0, 0.0]
on_surface = true
direction = [0.0, -1.0]
amplitude = 1.0e6
f0 = 50.0
t0 = 0.024
[[receiver]]
name = "R150"
position = [380.0, 0.0]
on_surface = true
[[receiver]]
name = "R300"
position = [530.0, 0.0]
on_surface = true
)";

struct Trace {
  std::vector<double> t, ux, uy, vx, vy;
};

/// The scene at spacing h with the --set options `sets` (the scene's defaults otherwise).
std::vector<Trace> run_hpm(double h, std::vector<std::string> sets) {
  const std::string path = hpmseis::testing::write_temp_file("lamb", "scene.toml", kScene);
  sets.push_back("particles.spacing=" + std::to_string(h));
  const app::Scene scene = app::load_scene(path, sets);
  const app::Discretisation disc = app::discretise(scene);
  const solver::HpmModel model(disc.particles, scene.materials, scene.hpm);
  solver::HpmSimulation sim(model, disc.sources, disc.receivers, scene.time);
  std::vector<Trace> out(disc.receivers.size());
  for (auto& t : out) {
    t.t.push_back(0.0);
    t.ux.push_back(0.0);
    t.uy.push_back(0.0);
    t.vx.push_back(0.0);
    t.vy.push_back(0.0);
  }
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    const auto s = sim.sample_receivers();
    for (std::size_t r = 0; r < s.size(); ++r) {
      out[r].t.push_back(sim.time());
      out[r].ux.push_back(s[r].ux);
      out[r].uy.push_back(s[r].uy);
      out[r].vx.push_back(s[r].vx);
      out[r].vy.push_back(s[r].vy);
    }
  }
  return out;
}

Trace exact(double offset, const std::vector<double>& times) {
  const postproc::ExactSeismogram e = postproc::lamb_line_force(
      {kVp, kVs, kRho, 0.0}, {kX0, 0.0, {0.0, -1.0}, 1e6, kF0, kT0}, kX0 + offset, times);
  return {times, e.ux, e.uy, e.vx, e.vy};
}

/// Window of the Rayleigh pulse at distance x: x / c_R + t0 +- 1.5 / f0.
std::pair<double, double> rayleigh_window(double x) {
  const double tr = x / postproc::rayleigh_speed(kVp, kVs) + kT0;
  return {tr - 1.5 / kF0, tr + 1.5 / kF0};
}

struct Polarisation {
  double hv;        ///< ||ux|| / ||uy|| over the Rayleigh window
  double rotation;  ///< normalised areal velocity: > 0 counter-clockwise (retrograde for +x)
};

Polarisation polarisation(const Trace& a, double x) {
  const auto [t1, t2] = rayleigh_window(x);
  double sx = 0, sy = 0, area = 0, norm = 0;
  for (std::size_t k = 0; k < a.t.size(); ++k) {
    if (a.t[k] < t1 || a.t[k] > t2) continue;
    sx += a.ux[k] * a.ux[k];
    sy += a.uy[k] * a.uy[k];
    area += a.ux[k] * a.vy[k] - a.uy[k] * a.vx[k];
    norm += std::hypot(a.ux[k], a.uy[k]) * std::hypot(a.vx[k], a.vy[k]);
  }
  return {std::sqrt(sx / sy), area / norm};
}

}  // namespace

// Recorded in docs/verification.md (Lamb's problem), per spacing (1 m, 0.5 m) and surface
// (staircase, conforming): Rayleigh-window misfit vy / vx at 150 m and 300 m, Rayleigh speed
// and H/V relative to the exact values.
struct LambRecord {
  double misfit_vy[2], misfit_vx[2];  ///< at 150 m, 300 m
  double speed_error, hv_error;       ///< speed / c_R - 1, H/V / exact - 1
};
constexpr LambRecord kRecorded[2][2] = {
    // h = 1 m: staircase, conforming
    {{{0.020, 0.039}, {0.028, 0.033}, -0.00013, 0.0146},
     {{0.157, 0.277}, {0.154, 0.277}, 0.0059, 0.0059}},
    // h = 0.5 m
    {{{0.014, 0.027}, {0.013, 0.023}, -0.0014, 0.0045},
     {{0.027, 0.046}, {0.025, 0.045}, 0.0014, 0.0034}},
};

TEST(LambVerification, StaircaseAndConformingSurfacesAgainstTheExactSolution) {
  using hpmseis::testing::expect_as_measured;
  using hpmseis::testing::expect_at_most;
  const double c_r = postproc::rayleigh_speed(kVp, kVs);
  double misfit_at[2][2][2] = {};  // [mode][receiver][h = 1, 0.5]
  for (int hi = 0; hi < 2; ++hi) {
    const double h = hi == 0 ? 1.0 : 0.5;
    // The paper's operator (Kondo's artificial force, natural surface).
    std::vector<std::vector<Trace>> runs = {
        run_hpm(h, {"particles.surface=staircase", "hpm.stabiliser=kondo", "time.scheme=verlet"}),
        run_hpm(h, {"particles.surface=conforming", "hpm.stabiliser=kondo", "time.scheme=verlet"})};
    const char* names[] = {"staircase", "conforming"};
    for (std::size_t m = 0; m < 2; ++m) {
      const std::vector<Trace>& tr = runs[m];
      const LambRecord& rec = kRecorded[hi][m];
      const std::string what = std::string(names[m]) + " h = " + (hi == 0 ? "1" : "0.5") + " m";
      // Exact traces at the HPM sample times.
      std::vector<Trace> ex;
      for (double off : kOffsets) ex.push_back(exact(off, tr[0].t));
      // Rayleigh arrival: shifts of the vy pulse against the exact one at 150 and 300 m give
      // the apparent speed between the two receivers.
      double shift[2];
      for (std::size_t r = 0; r < 2; ++r) {
        const auto [t1, t2] = rayleigh_window(kOffsets[r]);
        const auto fit = postproc::compare_waveforms({&tr[r].t, &tr[r].vy}, {&ex[r].t, &ex[r].vy},
                                                     t1, t2, 0.005);
        shift[r] = fit.time_shift;
        const auto fx = postproc::compare_waveforms({&tr[r].t, &tr[r].vx}, {&ex[r].t, &ex[r].vx},
                                                     t1, t2, 0.005);
        std::printf("h = %.1f m %-10s %3.0f m: Rayleigh window misfit vy %.4f vx %.4f, shift %+.3f ms\n",
                    h, names[m], kOffsets[r], fit.relative_l2, fx.relative_l2, 1e3 * fit.time_shift);
        const std::string at = what + strprintf(" at %.0f m", kOffsets[r]);
        if (m == 0) {
          // The staircase of a lattice-aligned flat box is exact geometry: a margin of 1.25
          // over the recorded misfit (plus 0.1 % for the two-digit rounding of the record).
          expect_at_most("Lamb misfit vy " + at, fit.relative_l2, rec.misfit_vy[r], 1.25, 0.001);
          expect_at_most("Lamb misfit vx " + at, fx.relative_l2, rec.misfit_vx[r], 1.25, 0.001);
        } else {
          // The conforming surface is known to be far off at 1 m (a layer 1.5 h thick delays
          // the Rayleigh wave): asserted as measured, both ways, 20 %.
          expect_as_measured("Lamb misfit vy " + at, fit.relative_l2, rec.misfit_vy[r], 0.2);
          expect_as_measured("Lamb misfit vx " + at, fx.relative_l2, rec.misfit_vx[r], 0.2);
        }
        misfit_at[m][r][hi] = std::max(fit.relative_l2, fx.relative_l2);
      }
      const double dx = kOffsets[1] - kOffsets[0];
      const double speed = dx / (dx / c_r + shift[1] - shift[0]);
      const Polarisation p = polarisation(tr[1], kOffsets[1]);
      const Polarisation pe = polarisation(ex[1], kOffsets[1]);
      std::printf("h = %.1f m %-10s Rayleigh speed %.2f m/s (exact %.2f, %+.3f %%), H/V %.4f "
                  "(exact %.4f, %+.3f %%), rotation %+.3f (exact %+.3f)\n",
                  h, names[m], speed, c_r, 100 * (speed / c_r - 1), p.hv, pe.hv,
                  100 * (p.hv / pe.hv - 1), p.rotation, pe.rotation);
      // Speed and H/V errors as recorded, both ways: 20 % of the recorded error plus 0.03
      // percentage points (the resolution of the shift and of the record).
      expect_as_measured("Lamb Rayleigh speed error " + what, speed / c_r - 1.0, rec.speed_error,
                         0.2, 3e-4);
      expect_as_measured("Lamb H/V error " + what, p.hv / pe.hv - 1.0, rec.hv_error, 0.2, 3e-4);
      EXPECT_GT(p.rotation, 0.8) << "retrograde (counter-clockwise for a wave going +x)";
      EXPECT_GT(pe.rotation, 0.8);
    }
  }
  // The conforming surface converges: halving h cuts its Rayleigh misfit by about 6 (observed
  // order recorded 2.54 and 2.59, asserted within 10 %).
  const double recorded_order[] = {2.54, 2.59};
  for (std::size_t r = 0; r < 2; ++r) {
    const double order = std::log2(misfit_at[1][r][0] / misfit_at[1][r][1]);
    std::printf("conforming %3.0f m: Rayleigh misfit %.4f (h = 1 m), %.4f (0.5 m), order %.2f\n",
                kOffsets[r], misfit_at[1][r][0], misfit_at[1][r][1], order);
    expect_as_measured(strprintf("Lamb conforming observed order at %.0f m", kOffsets[r]), order,
                       recorded_order[r], 0.1);
  }
}

// The defaults (dispersion-free stabiliser, consistent free surface, the fourth-order time
// scheme): Rayleigh-window misfits at 150 and 300 m, speed and H/V, at h = 1 m and 0.5 m,
// recorded in docs/verification.md. At 0.5 m every misfit is below the paper's operator's
// (kRecorded: 1.3-2.7 %), at 1 m they are below it too (0.7-1.5 % against 2.0-3.9 %); the
// Rayleigh speed is within 0.002 %, and what is left in vx is the H/V error (+1.35 % and
// +0.39 %). (With the boundary terms extrapolated linearly: 1.3-2.2 % and 0.15-0.37 %, H/V
// +1.06 / +0.31 %; with Verlet 1.8-3.3 % and 0.25-0.52 %.)
constexpr double kDefaultMisfit[2][2][2] = {{{0.0071, 0.0089}, {0.0139, 0.0149}},   // h = 1 m: vy, vx at 150, 300
                                            {{0.0013, 0.0014}, {0.0048, 0.0047}}};  // 0.5 m
constexpr double kDefaultSpeedError[2] = {1.7e-5, -5.6e-6}, kDefaultHvError[2] = {0.0135, 0.0039};

TEST(LambVerification, DefaultsAgainstTheExactSolution) {
  using hpmseis::testing::expect_as_measured;
  using hpmseis::testing::expect_at_most;
  const double c_r = postproc::rayleigh_speed(kVp, kVs);
  double worst[2] = {};
  for (int hi = 0; hi < 2; ++hi) {
    const double h = hi == 0 ? 1.0 : 0.5;
    const std::vector<Trace> tr = run_hpm(h, {});
    double shift[2];
    for (std::size_t r = 0; r < 2; ++r) {
      const Trace ex = exact(kOffsets[r], tr[r].t);
      const auto [t1, t2] = rayleigh_window(kOffsets[r]);
      const auto fy = postproc::compare_waveforms({&tr[r].t, &tr[r].vy}, {&ex.t, &ex.vy}, t1, t2, 0.005);
      const auto fx = postproc::compare_waveforms({&tr[r].t, &tr[r].vx}, {&ex.t, &ex.vx}, t1, t2, 0.005);
      shift[r] = fy.time_shift;
      const std::string at = strprintf("defaults h = %g m at %.0f m", h, kOffsets[r]);
      std::printf("%s: Rayleigh window misfit vy %.4f vx %.4f, shift %+.4f ms, amplitude %.4f\n",
                  at.c_str(), fy.relative_l2, fx.relative_l2, 1e3 * fy.time_shift,
                  fy.amplitude_ratio);
      expect_at_most("Lamb misfit vy " + at, fy.relative_l2, kDefaultMisfit[hi][0][r], 1.2, 0.0003);
      expect_at_most("Lamb misfit vx " + at, fx.relative_l2, kDefaultMisfit[hi][1][r], 1.2, 0.0003);
      worst[hi] = std::max({worst[hi], fy.relative_l2, fx.relative_l2});
      if (hi == 1) {
        EXPECT_LT(fy.relative_l2, kRecorded[1][0].misfit_vy[r]) << "better than the paper's operator";
        EXPECT_LT(fx.relative_l2, kRecorded[1][0].misfit_vx[r]) << "better than the paper's operator";
      }
    }
    const double dx = kOffsets[1] - kOffsets[0];
    const double speed = dx / (dx / c_r + shift[1] - shift[0]);
    const Trace ex = exact(kOffsets[1], tr[1].t);
    const Polarisation p = polarisation(tr[1], kOffsets[1]), pe = polarisation(ex, kOffsets[1]);
    std::printf("defaults h = %g m: Rayleigh speed %+.4f %%, H/V %+.4f %%\n", h,
                100 * (speed / c_r - 1), 100 * (p.hv / pe.hv - 1));
    expect_as_measured(strprintf("Lamb defaults Rayleigh speed error h = %g m", h),
                       speed / c_r - 1.0, kDefaultSpeedError[hi], 0.2, 3e-4);
    expect_as_measured(strprintf("Lamb defaults H/V error h = %g m", h), p.hv / pe.hv - 1.0,
                       kDefaultHvError[hi], 0.2, 3e-4);
    EXPECT_GT(p.rotation, 0.8) << "retrograde";
  }
  std::printf("defaults: worst Rayleigh-window misfit %.4f (1 m), %.4f (0.5 m), order %.2f\n",
              worst[0], worst[1], std::log2(worst[0] / worst[1]));
  // Converging (recorded order 1.64 of the worst misfit, the H/V error's in vx), where the
  // paper's staircase has 0.5.
  expect_as_measured("Lamb defaults observed order of the worst misfit",
                     std::log2(worst[0] / worst[1]), 1.64, 0.1);
}
