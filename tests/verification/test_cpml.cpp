// The FDM's convolutional PML against its sponge: the same box sides, sources and receivers as
// test_sponge.cpp (normal and 45-degree incidence, a 50 Hz force, a layer one dominant P
// wavelength wide), the reflection measured against a run in a box twice as wide.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tests/support/scene_run.hpp"

using namespace hpmseis;
using hpmseis::testing::VelocityTrace;

namespace {

std::string scene(double xmax, double ymin, const std::string& absorbing, const std::string& absorber,
                  double duration, const std::string& source, const std::string& receivers) {
  return R"(
[domain]
type = "box"
xmin = 0.0
xmax = )" + std::to_string(xmax) + R"(
ymin = )" + std::to_string(ymin) + R"(
ymax = 0.0
[boundary]
absorbing = )" + absorbing + R"(
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[particles]
spacing = 1.0
[fdm]
order = 4
absorber = ")" + absorber + R"("
[time]
duration = )" + std::to_string(duration) + "\n" + source + receivers;
}

/// max |a - b| over the run / the incident peak of b (before `incident_end` s), per receiver.
std::vector<double> reflection(const std::vector<VelocityTrace>& a, const std::vector<VelocityTrace>& b,
                               double incident_end) {
  std::vector<double> out;
  for (std::size_t r = 0; r < b.size(); ++r) {
    double inc = 0.0, diff = 0.0;
    for (std::size_t k = 0; k < std::min(a[r].t.size(), b[r].t.size()); ++k) {
      if (b[r].t[k] < incident_end) inc = std::max({inc, std::fabs(b[r].vx[k]), std::fabs(b[r].vy[k])});
      diff = std::max({diff, std::fabs(a[r].vx[k] - b[r].vx[k]), std::fabs(a[r].vy[k] - b[r].vy[k])});
    }
    out.push_back(diff / inc);
  }
  return out;
}

const char* kSourceNormal = R"(
[[source]]
position = [300.0, -100.0]
direction = [1.0, 0.0]
amplitude = 1.0e6
f0 = 50.0
)";
const char* kReceiversNormal = R"(
[[receiver]]
name = "R"
position = [500.0, -100.0]
[[receiver]]
name = "R45"
position = [500.0, -50.0]
)";
const char* kSource45 = R"(
[[source]]
position = [570.0, -500.0]
direction = [0.7071067811865476, 0.7071067811865476]
amplitude = 1.0e6
f0 = 50.0
)";
const char* kReceiver45 = R"(
[[receiver]]
name = "R45"
position = [570.0, -200.0]
)";

}  // namespace

TEST(Cpml, FdmCpmlOfOneWavelengthReflectsBelowOnePercentAtNormalAnd45Degrees) {
  using hpmseis::testing::run_scene_text;
  // Normal incidence: an 800 m x 200 m box, the right side absorbing (layer 720-800 m).
  const auto ref = run_scene_text("fdm", "cpml_ref", scene(1600, -200, "[]", "sponge", 0.45, kSourceNormal, kReceiversNormal));
  const auto cpml = run_scene_text("fdm", "cpml_n", scene(800, -200, "[\"right\"]", "cpml", 0.45, kSourceNormal, kReceiversNormal));
  const auto sponge = run_scene_text("fdm", "sponge_n", scene(800, -200, "[\"right\"]", "sponge", 0.45, kSourceNormal, kReceiversNormal));
  const auto r_cpml = reflection(cpml, ref, 0.16), r_sponge = reflection(sponge, ref, 0.16);
  for (std::size_t r = 0; r < r_cpml.size(); ++r) {
    std::printf("normal, receiver %zu: reflected / incident peak %.5f (C-PML), %.5f (sponge)\n", r,
                r_cpml[r], r_sponge[r]);
    EXPECT_LT(r_cpml[r], 0.01);
    EXPECT_LT(r_cpml[r], 0.5 * r_sponge[r]);
  }
  // 45 degrees: a 700 m deep box, the reflection off the right side's layer (inner edge 720 m).
  const auto ref45 = run_scene_text("fdm", "cpml_ref45", scene(1600, -700, "[]", "sponge", 0.3, kSource45, kReceiver45));
  const auto cpml45 = run_scene_text("fdm", "cpml_45", scene(800, -700, "[\"right\"]", "cpml", 0.3, kSource45, kReceiver45));
  const auto sponge45 = run_scene_text("fdm", "sponge_45", scene(800, -700, "[\"right\"]", "sponge", 0.3, kSource45, kReceiver45));
  const double c45 = reflection(cpml45, ref45, 0.2)[0], s45 = reflection(sponge45, ref45, 0.2)[0];
  std::printf("45 degrees: reflected / incident peak %.5f (C-PML), %.5f (sponge)\n", c45, s45);
  EXPECT_LT(c45, 0.01);
  EXPECT_LT(c45, 0.5 * s45);
}

TEST(Cpml, LongRunWithFreeSurfaceCornersStaysStable) {
  // A vertical force on the free top of an 800 m x 400 m box, C-PML on the other three sides,
  // 5 s (about 20000 steps at h = 2 m): everything leaves through the layer and the energy must
  // stay down. (With a free outer edge of the layer it grew back to blow-up within 1.2 s.)
  const std::string text = scene(800, -400, "[\"left\", \"right\", \"bottom\"]", "cpml", 5.0, R"(
[[source]]
position = [400.0, -0.5]
direction = [0.0, -1.0]
amplitude = 1.0e6
f0 = 50.0
)", R"(
[[receiver]]
name = "surface"
position = [520.0, 0.0]
)");
  const std::string path = hpmseis::testing::write_temp_file("cpml_long", "scene.toml", text);
  const app::Scene s = app::load_scene(path, {"particles.spacing=2", "output.energy_interval=0.01"});
  app::Discretisation disc = app::place_points(s);
  app::MethodSetup setup = app::setup_fdm(s, disc);
  struct Energies : solver::Observer {
    std::vector<solver::EnergyRecord> records;
    void samples(double, const std::vector<solver::ReceiverSample>&) override {}
    void energy(const solver::EnergyRecord& e) override { records.push_back(e); }
  } observer;
  setup.sim->run(observer);
  double peak = 0.0, late_max = 0.0, at_1s = 0.0;
  for (const auto& e : observer.records) {
    peak = std::max(peak, e.total());
    if (e.time <= 1.0) at_1s = e.total();
    if (e.time > 1.0) late_max = std::max(late_max, e.total());
    EXPECT_FALSE(e.balance_exact);
  }
  std::printf("C-PML long run: energy at 1 s %.3e of its peak, largest after 1 s %.3e, at 5 s %.3e\n",
              at_1s / peak, late_max / peak, observer.records.back().total() / peak);
  // Measured 1.6e-12 at 1 s and 5.9e-13 at 5 s.
  EXPECT_LT(late_max, 1e-9 * peak);
  EXPECT_GT(observer.records.back().time, 4.99);
}
