// A non-flat free surface (the paper's Fig. 7 experiment, samples/paper_fig7): HPM against the
// Q4 FEM reference on the same Gaussian hill, at the receiver behind the hill, in the P, S and
// Rayleigh windows separately, for the staircase, conforming and fitted surfaces. Both run
// through the same set-up code as `hpmseis run` (cli/method_setup.hpp), so this also checks the
// --method fem path end to end.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "cli/method_setup.hpp"
#include "cli/scene.hpp"
#include "core/format.hpp"
#include "postproc/lamb2d.hpp"
#include "postproc/misfit.hpp"
#include "tests/support/measured.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;

namespace {

constexpr double kVp = 4000.0, kVs = 2310.0, kF0 = 50.0, kT0 = 0.024;
const Vec2 kSource{250.0, -20.0};
constexpr double kReceiverX = 850.0;  // behind the hill (top at x = 700, 50 m high)

// The sample's hill, y = 50 exp(-((x - 700)/80)^2) m, cut to the part the waves need before
// the end of the run (x 100..1000 m, bottom at -300 m; sides and bottom absorbing with the
// default one-wavelength sponge, which both methods apply alike), and a run long enough for the
// Rayleigh wave to pass the receiver (it arrives at about 0.31 s).
std::string profile_file() {
  std::string text = "distance,elevation\n";
  for (int k = 0; k <= 450; ++k) {
    const double x = 100.0 + 2.0 * k;
    text += strprintf("%g,%.9f\n", x, 50.0 * std::exp(-std::pow((x - 700.0) / 80.0, 2)));
  }
  return hpmseis::testing::write_temp_file("hill_profile", "hill.csv", text);
}

std::string scene_text(const std::string& surface, double h) {
  return strprintf(R"(
[domain]
type = "profile"
file = "%s"
bottom = -300.0
[[material]]
name = "rock"
vp = 4000.0
vs = 2310.0
rho = 2700.0
[hpm]
stabiliser = "kondo"
[particles]
spacing = %g
surface = "%s"
[time]
duration = 0.36
[[source]]
position = [250.0, -20.0]
direction = [1.0, 0.0]
amplitude = 1.0e6
f0 = 50.0
t0 = 0.024
[[receiver]]
name = "behind_hill"
position = [850.0, 0.0]
on_surface = true
)", profile_file().c_str(), h, surface.c_str());
}

struct Trace {
  std::vector<double> t, vx, vy;
};

class Collect : public solver::Observer {
 public:
  void samples(double t, const std::vector<solver::ReceiverSample>& v) override {
    trace.t.push_back(t);
    trace.vx.push_back(v[0].vx);
    trace.vy.push_back(v[0].vy);
  }
  Trace trace;
};

Trace run(const std::string& method, const std::string& surface, double h, double* seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string path =
      hpmseis::testing::write_temp_file("hill_" + method + "_" + surface, "scene.toml",
                                        scene_text(surface, h));
  const app::Scene scene = app::load_scene(path, {});
  app::Discretisation disc = app::place_points(scene);
  app::MethodSetup setup =
      method == "hpm" ? app::setup_hpm(scene, disc) : app::setup_fem(scene, disc);
  Collect c;
  setup.sim->run(c);
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& ts = setup.sim->time_step();
  std::printf("%s (%s), h = %g m: %zu %s, dt %.4g s (Courant %.3f), %zu steps, %.1f s\n",
              method.c_str(), surface.c_str(), h, setup.n_points, setup.points.c_str(), ts.dt,
              ts.courant, ts.n_steps, *seconds);
  return c.trace;
}

}  // namespace

TEST(HillVerification, HpmAgreesWithFemBehindTheHill) {
  // Windows about the arrivals at the receiver (on the surface at x = 850 m, y = 1.5 m):
  // direct P and S along the straight ray, the Rayleigh wave along the surface (c_R for this
  // rock 2124 m/s; the hill's arc length adds about 8 m), each about the Ricker peak; S ends
  // where the Rayleigh window begins.
  const double r = std::hypot(kReceiverX - kSource.x, 1.5 - kSource.y);
  const double c_r = postproc::rayleigh_speed(kVp, kVs);
  const double tp = r / kVp + kT0, ts = r / kVs + kT0;
  const double tr = (kReceiverX - kSource.x + 8.0) / c_r + kT0;
  struct Window {
    const char* name;
    double t1, t2;
  };
  const Window windows[] = {{"P", tp - 1.0 / kF0, tp + 1.0 / kF0},
                            {"S", ts - 1.0 / kF0, tr - 0.5 / kF0},
                            {"Rayleigh", tr - 0.5 / kF0, tr + 1.2 / kF0}};
  std::printf("arrivals at the receiver: P %.3f s, S %.3f s, Rayleigh %.3f s\n", tp, ts, tr);

  const double spacings[] = {1.0, 0.5};
  const char* runs[] = {"fem staircase", "hpm staircase", "hpm conforming", "hpm fitted"};
  constexpr int kRuns = 4;
  Trace traces[2][kRuns];
  for (int k = 0; k < 2; ++k)
    for (int m = 0; m < kRuns; ++m) {
      const std::string what = runs[m];
      double seconds = 0;
      traces[k][m] = run(what.substr(0, 3), what.substr(4), spacings[k], &seconds);
    }
  auto misfit = [&](const Trace& a, const Trace& ref, const Window& w, bool vy) {
    return postproc::compare_waveforms({&a.t, vy ? &a.vy : &a.vx},
                                       {&ref.t, vy ? &ref.vy : &ref.vx}, w.t1, w.t2, 0.005)
        .relative_l2;
  };
  // Relative L2 difference of HPM to FEM at the same spacing, as recorded in
  // docs/verification.md (Non-flat free surface): [window P, S, Rayleigh][run: staircase,
  // conforming, fitted][h = 1, 0.5 m][vx, vy]. Each is asserted with a margin of 1.25 over the
  // record (plus 0.1 % for its rounding), so that a regression fails. The results known to be
  // bad are asserted as measured, both ways (20 %), so that an improvement is noticed too: the
  // staircase's Rayleigh window at both spacings (16-28 %, no convergence towards FEM: the
  // stairs of a curved surface scatter and delay the Rayleigh wave) and the conforming
  // surface's at 1 m (40 %: the layer of surface particles 1.5 h thick delays it).
  // Besides: the conforming surface converges towards FEM (the difference at 0.5 m below half
  // of that at 1 m in every window), so does the fitted one in the body-wave windows (its
  // Rayleigh difference, 4.5-6.0 % at 1 m and 2.1-2.6 % at 0.5 m, is of the size of FEM's own error
  // there), the fitted surface is closer than the staircase in every window at 0.5 m, and the
  // staircase's body waves converge at first order (down by 1.4x from 1 m to 0.5 m).
  constexpr double kRecorded[3][3][2][2] = {
      // P: staircase, conforming, fitted
      {{{0.087, 0.149}, {0.044, 0.071}},
       {{0.059, 0.047}, {0.016, 0.014}},
       {{0.044, 0.038}, {0.011, 0.010}}},
      // S
      {{{0.105, 0.123}, {0.053, 0.070}},
       {{0.127, 0.233}, {0.017, 0.034}},
       {{0.037, 0.061}, {0.005, 0.012}}},
      // Rayleigh
      {{{0.162, 0.284}, {0.194, 0.157}},
       {{0.403, 0.406}, {0.057, 0.056}},
       {{0.060, 0.045}, {0.021, 0.026}}},
  };
  // FEM at 1 m against FEM at 0.5 m (vx, vy) per window: the reference's own change, for scale.
  constexpr double kRecordedFem[3][2] = {{0.017, 0.017}, {0.036, 0.075}, {0.054, 0.054}};
  double staircase_at_half[3][2] = {};
  std::printf("\nrelative L2 difference to FEM at the same spacing (vx / vy)\n");
  std::printf("%-9s %-16s %-18s %-18s\n", "window", "run", "h = 1 m", "h = 0.5 m");
  for (int wi = 0; wi < 3; ++wi) {
    const Window& w = windows[wi];
    for (int m = 1; m < kRuns; ++m) {
      double d[2][2];
      for (int k = 0; k < 2; ++k)
        for (int c = 0; c < 2; ++c) d[k][c] = misfit(traces[k][m], traces[k][0], w, c == 1);
      std::printf("%-9s %-16s %.4f / %.4f    %.4f / %.4f\n", w.name, runs[m], d[0][0], d[0][1],
                  d[1][0], d[1][1]);
      for (int k = 0; k < 2; ++k)
        for (int c = 0; c < 2; ++c) {
          const std::string what = std::string("hill ") + w.name + " " + runs[m] +
                                   (c ? " vy" : " vx") + (k == 0 ? " h = 1 m" : " h = 0.5 m");
          const double rec = kRecorded[wi][m - 1][k][c];
          const bool known_bad = wi == 2 && (m == 1 || (m == 2 && k == 0));
          if (known_bad) {
            hpmseis::testing::expect_as_measured(what, d[k][c], rec, 0.2);
          } else {
            hpmseis::testing::expect_at_most(what, d[k][c], rec, 1.25, 0.001);
          }
        }
      for (int c = 0; c < 2; ++c) {
        const std::string what = std::string(w.name) + " " + runs[m] + (c ? " vy" : " vx");
        if (m == 1) staircase_at_half[wi][c] = d[1][c];
        if (m == 2 || (m == 3 && wi < 2)) {
          EXPECT_LT(d[1][c], 0.5 * d[0][c]) << what << ": does not converge";
        }
        if (m == 3) {
          EXPECT_LT(d[1][c], staircase_at_half[wi][c]) << what << ": not better than the staircase";
        }
        if (m == 1 && wi < 2) {
          EXPECT_LT(d[1][c], d[0][c] / 1.4) << what;
        }
      }
    }
    // The reference's own change from 1 m to 0.5 m, for scale.
    const double fx = misfit(traces[0][0], traces[1][0], w, false);
    const double fy = misfit(traces[0][0], traces[1][0], w, true);
    std::printf("%-9s %-16s %.4f / %.4f (FEM 1 m against FEM 0.5 m)\n", w.name, "fem", fx, fy);
    hpmseis::testing::expect_as_measured(std::string("hill ") + w.name + " FEM 1 m vs 0.5 m vx", fx,
                                         kRecordedFem[wi][0], 0.1, 0.001);
    hpmseis::testing::expect_as_measured(std::string("hill ") + w.name + " FEM 1 m vs 0.5 m vy", fy,
                                         kRecordedFem[wi][1], 0.1, 0.001);
  }
}
