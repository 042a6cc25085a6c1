// Moment-tensor sources against the exact full-space solution (postproc::full_space_moment):
// an explosion and a 2D double couple in the rock of the paper (vp 4000, vs 2310, rho 2700),
// 50 Hz Ricker, 16 receivers on a circle of 150 m, h = 1 m (18.5 points per S wavelength).
// The source sits off the lattice and off the mesh nodes, so its centring is tested too. The
// radiation pattern must hold: at every azimuth the P amplitude (peak radial velocity in the
// P window) and the S amplitude (peak transverse velocity in the S window) within 5 % of the
// pattern's largest exact amplitude (the issue's bound), and an explosion radiates no S.
// HPM, FEM and the FDM reference; runs go through the scene parser and the same set-up as
// `hpmseis run`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/format.hpp"
#include "postproc/green2d.hpp"
#include "postproc/misfit.hpp"
#include "tests/support/measured.hpp"
#include "tests/support/scene_run.hpp"

using namespace hpmseis;

namespace {

constexpr double kVp = 4000.0, kVs = 2310.0, kRho = 2700.0, kF0 = 50.0, kT0 = 0.024;
constexpr double kRadius = 150.0, kDuration = 0.11;
constexpr int kAzimuths = 16;
const Vec2 kSource{300.25, -300.4};

Vec2 receiver(int k) {
  const double a = 2.0 * M_PI * k / kAzimuths;
  return {kSource.x + kRadius * std::cos(a), kSource.y + kRadius * std::sin(a)};
}

std::string scene_text(const std::string& source_keys, int fdm_order) {
  std::string s = strprintf(R"(
[domain]
type = "box"
xmin = 0.0
xmax = 600.0
ymin = -600.0
ymax = 0.0
[[material]]
name = "rock"
vp = %g
vs = %g
rho = %g
[hpm]
stabiliser = "kondo"
[particles]
spacing = 1.0
[fem]
element_size = 1.0
[fdm]
spacing = 1.0
order = %d
[time]
duration = %g
[[source]]
position = [%.17g, %.17g]
%s
f0 = %g
t0 = %g
)",
                            kVp, kVs, kRho, fdm_order, kDuration, kSource.x, kSource.y,
                            source_keys.c_str(), kF0, kT0);
  for (int k = 0; k < kAzimuths; ++k) {
    const Vec2 r = receiver(k);
    s += strprintf("[[receiver]]\nname = \"A%02d\"\nposition = [%.17g, %.17g]\n", k, r.x, r.y);
  }
  return s;
}

using Trace = hpmseis::testing::VelocityTrace;

struct Run {
  std::vector<Trace> traces;
  solver::MomentTensor moment;
};

Run run(const std::string& method, const std::string& name, const std::string& source_keys,
        int fdm_order = 2) {
  app::Scene scene;
  std::vector<Trace> traces = hpmseis::testing::run_scene_text(
      method, "sources_" + name, scene_text(source_keys, fdm_order), &scene);
  return {traces, scene.sources[0].moment};
}

/// Peak radial velocity in the P window and peak transverse velocity in the S window.
std::pair<double, double> amplitudes(const Trace& tr, int k) {
  const double a = 2.0 * M_PI * k / kAzimuths, c = std::cos(a), s = std::sin(a);
  const double tp = kRadius / kVp + kT0, ts = kRadius / kVs + kT0;
  double p = 0.0, sv = 0.0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    const double radial = tr.vx[i] * c + tr.vy[i] * s, transverse = -tr.vx[i] * s + tr.vy[i] * c;
    if (std::fabs(tr.t[i] - tp) < 1.0 / kF0) p = std::max(p, std::fabs(radial));
    if (std::fabs(tr.t[i] - ts) < 1.0 / kF0) sv = std::max(sv, std::fabs(transverse));
  }
  return {p, sv};
}

/// Recorded in docs/verification.md (Moment-tensor sources): the worst P and S pattern
/// deviations (an explosion's S as a share of its P) and the worst waveform misfit.
struct PatternRecord {
  double p, s, misfit;
};

void check_pattern(const std::string& label, const Run& r, bool explosion,
                   const PatternRecord& recorded) {
  std::vector<std::pair<double, double>> got(kAzimuths), want(kAzimuths);
  std::vector<double> misfit(kAzimuths);
  double p_max = 0.0, s_max = 0.0;
  for (int k = 0; k < kAzimuths; ++k) {
    const Trace& tr = r.traces[static_cast<std::size_t>(k)];
    const postproc::ExactSeismogram e = postproc::full_space_moment(
        {kVp, kVs, kRho}, {kSource, r.moment.xx, r.moment.yy, r.moment.xy, kF0, kT0}, receiver(k),
        tr.t);
    const Trace ex{tr.t, e.vx, e.vy};
    got[static_cast<std::size_t>(k)] = amplitudes(tr, k);
    want[static_cast<std::size_t>(k)] = amplitudes(ex, k);
    p_max = std::max(p_max, want[static_cast<std::size_t>(k)].first);
    s_max = std::max(s_max, want[static_cast<std::size_t>(k)].second);
    double num2 = 0.0, den2 = 0.0;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      num2 += std::pow(tr.vx[i] - ex.vx[i], 2) + std::pow(tr.vy[i] - ex.vy[i], 2);
      den2 += ex.vx[i] * ex.vx[i] + ex.vy[i] * ex.vy[i];
    }
    misfit[static_cast<std::size_t>(k)] = std::sqrt(num2 / den2);
  }
  std::printf("%s: azimuth  P got/exact      S got/exact      misfit\n", label.c_str());
  double worst_p = 0.0, worst_s = 0.0, worst_m = 0.0;
  for (int k = 0; k < kAzimuths; ++k) {
    const auto& g = got[static_cast<std::size_t>(k)];
    const auto& w = want[static_cast<std::size_t>(k)];
    const double m = misfit[static_cast<std::size_t>(k)];
    std::printf("  %6.1f  %.4e / %.4e  %.4e / %.4e  %.2f %%\n", 360.0 * k / kAzimuths, g.first,
                w.first, g.second, w.second, 100.0 * m);
    worst_p = std::max(worst_p, std::fabs(g.first - w.first) / p_max);
    worst_m = std::max(worst_m, m);
    if (explosion)
      worst_s = std::max(worst_s, g.second / p_max);
    else
      worst_s = std::max(worst_s, std::fabs(g.second - w.second) / s_max);
  }
  std::printf("  worst: P %.2f %% of the largest P, S %.2f %% of the largest %s, misfit %.2f %%\n",
              100 * worst_p, 100 * worst_s, explosion ? "P (an explosion has no S)" : "S",
              100 * worst_m);
  // A margin of 1.25 over the record (plus 0.05 % for its rounding).
  hpmseis::testing::expect_at_most(label + " P pattern", worst_p, recorded.p, 1.25, 5e-4);
  hpmseis::testing::expect_at_most(label + (explosion ? " S / P" : " S pattern"), worst_s,
                                   recorded.s, 1.25, 5e-4);
  hpmseis::testing::expect_at_most(label + " waveform misfit", worst_m, recorded.misfit, 1.25,
                                   5e-4);
}

}  // namespace

TEST(MomentSourceVerification, ExplosionAndDoubleCoupleRadiateAsTheExactSolution) {
  const std::string explosion = "type = \"explosion\"\nmoment = 1.0e9";
  const std::string double_couple = "type = \"double_couple\"\nmoment = 1.0e9\nfault_angle = 30.0";
  // Each as recorded (P, S, misfit); FEM's misfit was 9 % when the moment sat at the centre of
  // its element instead of at the point, HPM's 1.4-10.6 % with the nearest particle's operator.
  check_pattern("HPM explosion", run("hpm", "explosion", explosion), true,
                {0.0103, 0.0020, 0.0288});
  check_pattern("HPM double couple", run("hpm", "dc", double_couple), false,
                {0.0109, 0.0002, 0.0177});
  check_pattern("FEM double couple", run("fem", "dc", double_couple), false,
                {0.0031, 0.0060, 0.0527});
  // The FDM reference: its stress-glut source on the 2nd-order divergence (both orders).
  check_pattern("FDM-2 explosion", run("fdm", "explosion2", explosion, 2), true,
                {0.0016, 0.00035, 0.0084});
  check_pattern("FDM-4 double couple", run("fdm", "dc4", double_couple, 4), false,
                {0.0030, 0.0063, 0.0076});
}
