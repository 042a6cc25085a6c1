// Initial wavefields ([initial_wave], postproc/initial_wave.hpp) in HPM against their exact
// motion: a Rayleigh-wave packet on a flat free surface translates rigidly at c_R, so its exact
// trace at a receiver is the initial field at x_r - c_R t; a plane P or S pulse travelling up
// doubles at the free surface (the exact surface motion is twice the incident one, until the
// diffractions from the box's free sides arrive). Runs go through the scene parser and the set-up
// of `hpmseis run`. Medium: the paper's rock; h = 2 m.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/format.hpp"
#include "postproc/initial_wave.hpp"
#include "postproc/lamb2d.hpp"
#include "tests/support/measured.hpp"
#include "tests/support/scene_run.hpp"

using namespace hpmseis;

namespace {

constexpr double kVp = 4000.0, kVs = 2310.0;

using Trace = hpmseis::testing::VelocityTrace;

std::vector<Trace> run(const std::string& name, const std::string& text,
                       postproc::InitialWave* wave) {
  app::Scene scene;
  std::vector<Trace> traces = hpmseis::testing::run_scene_text("hpm", "initial_wave_" + name, text, &scene);
  *wave = *scene.initial_wave;
  return traces;
}

std::string box(double ymin, double duration, const std::string& wave, const std::string& receivers) {
  return strprintf(R"(
[domain]
type = "box"
xmin = 0.0
xmax = 1200.0
ymin = %g
ymax = 0.0
[[material]]
name = "rock"
vp = %g
vs = %g
rho = 2700.0
[hpm]
stabiliser = "auto"
[particles]
spacing = 2.0
[time]
duration = %g
[initial_wave]
%s
%s)",
                   ymin, kVp, kVs, duration, wave.c_str(), receivers.c_str());
}

double relative_l2(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return std::sqrt(num / den);
}

double norm2(const std::vector<double>& a) {
  double s = 0;
  for (double v : a) s += v * v;
  return std::sqrt(s);
}

/// Time lag of b behind a (s): the cross-correlation peak, refined by a parabola.
double lag(const Trace& a, const Trace& b) {
  const std::size_t n = a.t.size();
  const double dt = a.t[1] - a.t[0];
  double best = -INFINITY;
  long kbest = 0;
  std::vector<double> c(2 * n - 1);
  for (long k = -static_cast<long>(n) + 1; k < static_cast<long>(n); ++k) {
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const long j = static_cast<long>(i) + k;
      if (j >= 0 && j < static_cast<long>(n)) s += a.vy[i] * b.vy[static_cast<std::size_t>(j)];
    }
    c[static_cast<std::size_t>(k + static_cast<long>(n) - 1)] = s;
    if (s > best) {
      best = s;
      kbest = k;
    }
  }
  const std::size_t i = static_cast<std::size_t>(kbest + static_cast<long>(n) - 1);
  const double cm = c[i - 1], c0 = c[i], cp = c[i + 1];
  return dt * (static_cast<double>(kbest) + 0.5 * (cm - cp) / (cm - 2 * c0 + cp));
}

}  // namespace

TEST(InitialWaveVerification, RayleighPacketTravelsAtTheRayleighSpeedAndKeepsItsShape) {
  // f0 = 20 Hz: Rayleigh wavelength 106 m (53 points), envelope half-width one wavelength.
  const std::string receivers =
      "[[receiver]]\nname = \"R500\"\nposition = [500.0, 0.0]\n"
      "[[receiver]]\nname = \"R700\"\nposition = [700.0, 0.0]\n"
      "[[receiver]]\nname = \"deep\"\nposition = [600.0, -40.0]\n";
  postproc::InitialWave w;
  const std::vector<Trace> tr = run(
      "rayleigh",
      box(-400.0, 0.3, "type = \"rayleigh\"\nf0 = 20.0\nx0 = 350.0\ncycles = 1.0\namplitude = 1.0e-3",
          receivers),
      &w);
  const double cr = postproc::rayleigh_speed(kVp, kVs), hv = postproc::rayleigh_hv_ratio(kVp, kVs);
  const double xr[3] = {500.0, 700.0, 600.0}, yr[3] = {0.0, 0.0, -40.0};
  // Recorded in docs/verification.md (Initial waves): misfit vx, vy per receiver; HPM's
  // ellipticity error on the surface; the packet's speed error.
  // The defaults, fourth-order time scheme (with Verlet: 1.02 / 0.33, 0.68 / 0.28,
  // 0.20 / 0.17 %, speed +0.012 %; with the consistent surface's boundary terms extrapolated
  // linearly: 1.17 / 0.65, 0.65 / 0.14, 0.11 / 0.05 %, ellipticity +0.75 %, speed +0.005 %).
  const double recorded_misfit[3][2] = {{0.0122, 0.0070}, {0.0084, 0.0011}, {0.0009, 0.0003}};
  constexpr double kRecordedEllipticityError = 0.0093, kRecordedSpeedError = 0.000010;
  using hpmseis::testing::expect_as_measured;
  using hpmseis::testing::expect_at_most;
  std::vector<double> hv_hpm;
  for (int r = 0; r < 3; ++r) {
    const Trace& t = tr[static_cast<std::size_t>(r)];
    // The exact trace: the initial packet at x_r - c_R t.
    std::vector<double> xs(t.t.size()), ys(t.t.size(), yr[r]);
    for (std::size_t i = 0; i < t.t.size(); ++i) xs[i] = xr[r] - cr * t.t[i];
    const postproc::WaveFields e = postproc::initial_wave_fields(w, kVp, kVs, xs, ys);
    const double mx = relative_l2(t.vx, e.vx), my = relative_l2(t.vy, e.vy);
    std::printf("receiver at (%g, %g) m: misfit vx %.3f %%, vy %.3f %%; L2 ratio |vx|/|vy| %.4f "
                "(exact trace %.4f, surface ellipticity %.4f)\n",
                xr[r], yr[r], 100 * mx, 100 * my, norm2(t.vx) / norm2(t.vy),
                norm2(e.vx) / norm2(e.vy), hv);
    // HPM's own error at 58 points per S wavelength: a margin of 1.2 (+0.02 %).
    const std::string at = strprintf("Rayleigh packet at (%g, %g) m", xr[r], yr[r]);
    expect_at_most(at + " misfit vx", mx, recorded_misfit[r][0], 1.2, 2e-4);
    expect_at_most(at + " misfit vy", my, recorded_misfit[r][1], 1.2, 2e-4);
    if (yr[r] == 0.0) {
      // On the surface the exact trace's ratio is the ellipticity (the components are a
      // Hilbert pair): this checks the eigenfunction itself (recorded 0.03 % and 0 %). HPM's
      // ellipticity is 0.75 % above it (as on Lamb's problem; second order): as measured.
      expect_at_most(at + " exact trace ratio / ellipticity - 1",
                     std::fabs(norm2(e.vx) / norm2(e.vy) / hv - 1.0), 3e-4, 1.5, 1e-4);
      expect_as_measured(at + " HPM ellipticity error", norm2(t.vx) / norm2(t.vy) / hv - 1.0,
                         kRecordedEllipticityError, 0.2, 5e-4);
      hv_hpm.push_back(norm2(t.vx) / norm2(t.vy));
    }
  }
  // The packet keeps its ellipticity as it travels (recorded: 0.027 % change over 200 m).
  ASSERT_EQ(hv_hpm.size(), 2u);
  expect_at_most("Rayleigh packet ellipticity change over 200 m",
                 std::fabs(hv_hpm[1] / hv_hpm[0] - 1.0), 2.7e-4, 1.5, 1e-4);
  const double l = lag(tr[0], tr[1]), c = 200.0 / l;
  std::printf("speed between 500 m and 700 m: %.2f m/s against c_R %.2f m/s (%+.3f %%)\n", c, cr,
              100 * (c / cr - 1));
  // As recorded, both ways (20 % plus 0.005 percentage points): a dispersion regression fails.
  expect_as_measured("Rayleigh packet speed error", c / cr - 1.0, kRecordedSpeedError, 0.2, 5e-5);
}

TEST(InitialWaveVerification, PlanePulsesFromBelowDoubleAtTheFreeSurface) {
  // A Ricker pulse of f0 = 20 Hz centred 350 m deep travels up; the surface receiver at the
  // centre sees 2 u_inc(0, t) until the waves diffracted at the free sides 600 m away arrive.
  // Recorded in docs/verification.md: misfit 0.019 % (P), 0.037 % (S) (with Verlet 0.20 and
  // 0.18 %); the other component
  // 1e-15 to 4e-14 of it (round-off; asserted below 1e-12).
  for (const char* type : {"plane_p", "plane_s"}) {
    const bool p = std::string(type) == "plane_p";
    const double c = p ? kVp : kVs;
    const double y0 = p ? -350.0 : -210.0;
    const double duration = p ? 0.135 : 0.135;
    postproc::InitialWave w;
    const std::vector<Trace> tr = run(
        type,
        box(p ? -800.0 : -500.0, duration,
            strprintf("type = \"%s\"\nf0 = 20.0\ny0 = %g\namplitude = 1.0e-3", type, y0),
            "[[receiver]]\nname = \"top\"\nposition = [600.0, 0.0]\n"),
        &w);
    const Trace& t = tr[0];
    std::vector<double> xs(t.t.size(), 600.0), ys(t.t.size());
    for (std::size_t i = 0; i < t.t.size(); ++i) ys[i] = -c * t.t[i];  // u_inc(0, t) = u0(-c t)
    const postproc::WaveFields e = postproc::initial_wave_fields(w, kVp, kVs, xs, ys);
    std::vector<double> want = p ? e.vy : e.vx;
    for (double& v : want) v *= 2.0;
    const std::vector<double>& got = p ? t.vy : t.vx;
    const std::vector<double>& other = p ? t.vx : t.vy;
    const double m = relative_l2(got, want);
    std::printf("%s: surface motion against twice the incident: misfit %.3f %%, peak ratio "
                "%.4f; the other component %.2e of it\n",
                type, 100 * m,
                *std::max_element(got.begin(), got.end()) / *std::max_element(want.begin(), want.end()),
                norm2(other) / norm2(got));
    hpmseis::testing::expect_at_most(std::string(type) + " misfit against twice the incident", m,
                                     p ? 0.00015 : 0.00071, 1.25, 1e-4);
    EXPECT_LE(norm2(other), 1e-12 * norm2(got)) << type << ": a plane wave has one component";
  }
}
