// A two-layer model, HPM against the FDM and FEM references: a slow layer (vp 2000, vs 1155,
// rho 2000) 200 m thick over the paper's rock (vp 4000, vs 2310, rho 2700), interface from the
// geometry stage ([[interface]]), a 20 Hz Ricker x-force at (200, -100) m in the upper layer.
// Receivers: in the upper layer 600 m away, where the head wave along the interface (critical
// angle 30 degrees) arrives 63 ms before the direct P; and below the interface (transmitted
// waves). All three methods see the same free box, so whole traces are compared, reflections
// from the sides included. h = 1 m for all (23 points per minimum S wavelength at 2.5 f0).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/format.hpp"
#include "core/vec2.hpp"
#include "postproc/green2d.hpp"
#include "postproc/misfit.hpp"
#include "tests/support/scene_run.hpp"

using namespace hpmseis;

namespace {

constexpr double kF0 = 20.0, kT0 = 0.06, kDuration = 0.4;

using Trace = hpmseis::testing::VelocityTrace;

std::vector<Trace> run(const std::string& method) {
  const std::string iface = hpmseis::testing::write_temp_file(
      "layers", "interface.csv", "distance,elevation\n0,-200\n1000,-200\n");
  const std::string text = strprintf(R"(
[domain]
type = "box"
xmin = 0.0
xmax = 1000.0
ymin = -600.0
ymax = 0.0
[[material]]
name = "sediment"
vp = 2000.0
vs = 1155.0
rho = 2000.0
[[material]]
name = "rock"
vp = 4000.0
vs = 2310.0
rho = 2700.0
[[interface]]
file = "%s"
material = "rock"
[hpm]
stabiliser = "kondo"
[particles]
spacing = 1.0
[fdm]
order = 4
[time]
duration = %g
[[source]]
position = [200.0, -100.0]
direction = [1.0, 0.0]
amplitude = 1.0e6
f0 = %g
t0 = %g
[[receiver]]
name = "upper"
position = [800.0, -100.0]
[[receiver]]
name = "lower"
position = [500.0, -350.0]
)",
                                     iface.c_str(), kDuration, kF0, kT0);
  return hpmseis::testing::run_scene_text(method, "layers", text);
}

postproc::WaveformFit fit(const Trace& a, const Trace& ref, bool vy, double t1, double t2) {
  return postproc::compare_waveforms({&a.t, vy ? &a.vy : &a.vx}, {&ref.t, vy ? &ref.vy : &ref.vx},
                                     t1, t2, 0.005);
}

}  // namespace

TEST(LayerVerification, HpmAgreesWithFdmAndFemOnTwoLayersIncludingTheHeadWave) {
  const std::vector<Trace> hpm = run("hpm"), fdm = run("fdm"), fem = run("fem");
  // Whole traces: every method against the other two (the references' own difference is the
  // scale of what agreement means at this resolution).
  const char* names[2] = {"upper", "lower"};
  for (std::size_t r = 0; r < 2; ++r)
    for (bool vy : {false, true}) {
      const double hf = fit(hpm[r], fdm[r], vy, 0.0, kDuration).relative_l2;
      const double he = fit(hpm[r], fem[r], vy, 0.0, kDuration).relative_l2;
      const double fe = fit(fdm[r], fem[r], vy, 0.0, kDuration).relative_l2;
      std::printf("%s %s: HPM-FDM %.2f %%, HPM-FEM %.2f %%, FDM-FEM %.2f %%\n", names[r],
                  vy ? "vy" : "vx", 100 * hf, 100 * he, 100 * fe);
      // Measured 3.6-4.6 % (FDM), 1.7-3.0 % (FEM); the references differ by 1.7-2.6 %.
      EXPECT_LE(hf, 0.06) << names[r] << (vy ? " vy" : " vx");
      EXPECT_LE(he, 0.06) << names[r] << (vy ? " vy" : " vx");
    }
  // The head wave at the upper receiver: x / v2 + 2 d cos(theta_c) / v1 + t0 with d = 100 m,
  // theta_c = asin(v1 / v2) = 30 degrees; the direct P follows 63 ms later (x / v1 + t0).
  const double x = 600.0, d = 100.0, v1 = 2000.0, v2 = 4000.0;
  const double t_head = x / v2 + 2.0 * d * std::cos(std::asin(v1 / v2)) / v1 + kT0;
  const double t_direct = x / v1 + kT0;
  std::printf("upper: head wave expected at %.4f s, direct P at %.4f s\n", t_head, t_direct);
  // In the head-wave window the motion must be there (a real arrival, not noise: at least
  // 3 % of the direct P's peak in FDM) and HPM must match the reference in shape and time.
  auto peak = [](const Trace& t, double t1, double t2) {
    double p = 0;
    for (std::size_t i = 0; i < t.t.size(); ++i)
      if (t.t[i] >= t1 && t.t[i] <= t2) p = std::max(p, std::hypot(t.vx[i], t.vy[i]));
    return p;
  };
  const double w = 0.6 / kF0;
  const double head = peak(fdm[0], t_head - w, t_head + w);
  const double direct = peak(fdm[0], t_direct - w, t_direct + w);
  const double before = peak(fdm[0], 0.0, t_head - 1.5 / kF0);
  std::printf("upper (FDM): peak |v| before the head wave %.3e, head-wave window %.3e, direct P "
              "%.3e\n", before, head, direct);
  EXPECT_GT(head, 0.03 * direct);
  EXPECT_LT(before, 0.01 * head) << "nothing arrives before the head wave";
  EXPECT_NEAR(peak(hpm[0], t_head - w, t_head + w), head, 0.1 * head) << "HPM's head wave";
  // Shape and time in the window (measured 6.4 / 8.3 %; a 1 ms shift alone would give 12 %,
  // the window's best-fit shift is ill-posed for this short oscillatory arrival).
  for (bool vy : {false, true}) {
    const auto f = fit(hpm[0], fdm[0], vy, t_head - w, t_head + w);
    std::printf("upper %s, head-wave window: HPM-FDM misfit %.2f %%\n", vy ? "vy" : "vx",
                100 * f.relative_l2);
    EXPECT_LE(f.relative_l2, 0.10) << (vy ? "vy" : "vx");
  }
}

// A gridded model (bilinear from an "x y vp vs rho" file): a constant velocity gradient,
// vp = 2000 + 1.0 x - 3.5 y m/s (x, y in m), vs = vp / sqrt 3, rho = 1800 - 0.5 y kg/m^3,
// on a 10 m grid (the linear field is interpolated exactly). Exact for a constant gradient
// g = |grad v|: the first-arrival time between points where the speeds are v1 and v2 is
// T = acosh(1 + g^2 r^2 / (2 v1 v2)) / g (circular rays). Each method's P arrival, projected on
// the source-receiver direction, is cross-correlated with the exact homogeneous-medium pulse
// of speed r / T; its time shift measures the timing error against the exact travel time.
// The three methods are also compared whole-trace, as for the two layers.
namespace {

constexpr double kGradF0 = 20.0, kGradT0 = 0.06, kGradDuration = 0.3;
constexpr double kGx = 1.0, kGy = -3.5;  // grad vp, 1/s
double grad_vp(double x, double y) { return 2000.0 + kGx * x + kGy * y; }

std::vector<Trace> run_gradient(const std::string& method) {
  std::string rows = "# x y vp vs rho: a linear gradient\n";
  for (int j = 0; j <= 80; ++j)
    for (int i = 0; i <= 80; ++i) {
      const double x = 10.0 * i, y = -10.0 * j, vp = grad_vp(x, y);
      rows += strprintf("%g %g %.10g %.10g %.10g\n", x, y, vp, vp / std::sqrt(3.0), 1800.0 - 0.5 * y);
    }
  const std::string grid = hpmseis::testing::write_temp_file("gradient", "gradient.txt", rows);
  const std::string text = strprintf(R"(
[domain]
type = "box"
xmin = 0.0
xmax = 800.0
ymin = -800.0
ymax = 0.0
[[material]]
name = "gradient"
grid = "%s"
[hpm]
stabiliser = "kondo"
[particles]
spacing = 1.0
[fdm]
order = 4
[time]
duration = %g
[[source]]
position = [400.0, -700.0]
direction = [0.0, 1.0]
amplitude = 1.0e6
f0 = %g
t0 = %g
[[receiver]]
name = "above"
position = [400.0, -150.0]
[[receiver]]
name = "oblique"
position = [700.0, -400.0]
)",
                                     grid.c_str(), kGradDuration, kGradF0, kGradT0);
  return hpmseis::testing::run_scene_text(method, "gradient", text);
}

}  // namespace

TEST(GriddedVerification, GradientModelArrivesAtTheExactTravelTimeInAllThreeMethods) {
  const std::vector<Trace> hpm = run_gradient("hpm"), fdm = run_gradient("fdm"), fem = run_gradient("fem");
  const Vec2 src{400.0, -700.0};
  const Vec2 rec[2] = {{400.0, -150.0}, {700.0, -400.0}};
  const char* names[2] = {"above", "oblique"};
  const double g = std::hypot(kGx, kGy);
  for (std::size_t r = 0; r < 2; ++r) {
    const Vec2 d = rec[r] - src;
    const double dist = norm(d), v1 = grad_vp(src.x, src.y), v2 = grad_vp(rec[r].x, rec[r].y);
    const double t_exact = std::acosh(1.0 + g * g * dist * dist / (2.0 * v1 * v2)) / g;
    const double v_eff = dist / t_exact;
    // The exact pulse of a homogeneous medium with speed v_eff (arrival at t_exact).
    Trace ref;
    for (std::size_t k = 0; k < hpm[r].t.size(); ++k) ref.t.push_back(hpm[r].t[k]);
    const postproc::ExactSeismogram e = postproc::full_space_line_force(
        {v_eff, v_eff / std::sqrt(3.0), 1800.0}, {src, {0.0, 1.0}, 1.0e6, kGradF0, kGradT0},
        rec[r], ref.t);
    const Vec2 dir = (1.0 / dist) * d;
    auto radial = [&](const Trace& a) {
      Trace p;
      p.t = a.t;
      for (std::size_t k = 0; k < a.t.size(); ++k) p.vx.push_back(dir.x * a.vx[k] + dir.y * a.vy[k]);
      return p;
    };
    for (std::size_t k = 0; k < ref.t.size(); ++k) ref.vx.push_back(dir.x * e.vx[k] + dir.y * e.vy[k]);
    const double t1 = kGradT0 + t_exact - 0.75 / kGradF0, t2 = kGradT0 + t_exact + 0.75 / kGradF0;
    std::printf("%s: r = %.1f m, v = %.0f..%.0f m/s, exact P travel time %.5f s (straight at the "
                "source speed %.5f s, at the receiver speed %.5f s)\n",
                names[r], dist, v1, v2, t_exact, dist / v1, dist / v2);
    const char* method_names[3] = {"HPM", "FDM", "FEM"};
    const Trace* traces[3] = {&hpm[r], &fdm[r], &fem[r]};
    for (int m = 0; m < 3; ++m) {
      const Trace along = radial(*traces[m]);
      const postproc::WaveformFit f =
          postproc::compare_waveforms({&along.t, &along.vx}, {&ref.t, &ref.vx}, t1, t2, 0.01);
      std::printf("  %s: P arrival shift %+.2f ms against the exact travel time, amplitude ratio "
                  "%.3f, misfit after shift %.2f %%\n",
                  method_names[m], 1e3 * f.time_shift, f.amplitude_ratio, 100 * f.relative_l2_shifted);
      // Measured -0.40..+0.04 ms (HPM +0.01 / -0.32 ms); the travel time straight at the source
      // or receiver speed is 7-44 ms off.
      EXPECT_LT(std::fabs(f.time_shift), 1.0e-3) << names[r] << " " << method_names[m];
    }
    for (bool vy : {false, true}) {
      const double hf = fit(hpm[r], fdm[r], vy, 0.0, kGradDuration).relative_l2;
      const double he = fit(hpm[r], fem[r], vy, 0.0, kGradDuration).relative_l2;
      const double fe = fit(fdm[r], fem[r], vy, 0.0, kGradDuration).relative_l2;
      std::printf("  %s: HPM-FDM %.2f %%, HPM-FEM %.2f %%, FDM-FEM %.2f %%\n", vy ? "vy" : "vx",
                  100 * hf, 100 * he, 100 * fe);
      // Measured 0.22-0.58 % (FDM), 0.38-0.78 % (FEM); the references differ by 0.21-0.74 %.
      EXPECT_LE(hf, 0.03) << names[r] << (vy ? " vy" : " vx");
      EXPECT_LE(he, 0.03) << names[r] << (vy ? " vy" : " vx");
    }
  }
}
