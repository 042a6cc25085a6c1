// The FDM's convolutional PML against its sponge, on the scenes of test_sponge.cpp (normal and
// 45-degree incidence, a 50 Hz force, a layer one dominant P wavelength wide; the reflection
// measured against a run in a box twice as wide), and a long run with free-surface corners.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tests/support/measured.hpp"
#include "tests/support/scene_run.hpp"
#include "tests/verification/absorber_scenes.hpp"

using namespace hpmseis;
using hpmseis::testing::expect_at_most;
using hpmseis::testing::VelocityTrace;

namespace {

// Recorded in docs/verification.md (Absorbing boundaries: FDM C-PML, HPM C-PML): reflected /
// incident peak, and the late energy of the long runs relative to their peak.
constexpr double kFdmCpmlNormal0 = 3.3e-5, kFdmCpmlNormal1 = 1.7e-5, kFdmCpml45 = 9.6e-5;
constexpr double kFdmSpongeNormal0 = 0.0234, kFdmSpongeNormal1 = 0.0262, kFdmSponge45 = 0.0489;
constexpr double kFdmCpmlLongLate = 1.5e-12;
constexpr double kHpmCpmlNormal0 = 6.2e-5, kHpmCpmlNormal1 = 8.5e-5, kHpmCpml45 = 4.6e-5;
constexpr double kHpmCpmlLongLate = 4.0e-8;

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

/// The traces of `scene` by `method` ("fdm": 4th order) with the right side absorbing by
/// `absorber` ("" = a box twice as wide with free sides, the reference).
std::vector<VelocityTrace> run_with(const std::string& method, const char* scene,
                                    const std::string& name, const std::string& absorber) {
  std::vector<std::string> sets = {"fdm.order=4"};
  if (absorber.empty()) {
    sets.push_back("domain.xmax=1600");
  } else {
    sets.push_back("boundary.absorbing=[\"right\"]");
    sets.push_back(method + ".absorber=\"" + absorber + "\"");
  }
  return hpmseis::testing::run_scene_text(method, name, scene, nullptr, sets);
}
std::vector<VelocityTrace> run_fdm(const char* scene, const std::string& name, const std::string& absorber) {
  return run_with("fdm", scene, name, absorber);
}

/// The energy records (every 0.01 s) of the sponge tests' corner scene run by `method` with its
/// C-PML, h = 2 m, for `duration` s.
std::vector<solver::EnergyRecord> corner_energies(const std::string& method, double duration) {
  const std::string path = hpmseis::testing::write_temp_file(method + "_cpml_long", "scene.toml",
                                                             hpmseis::testing::kSceneCorner);
  const app::Scene s = app::load_scene(
      path, {method + ".absorber=\"cpml\"", "time.duration=" + std::to_string(duration),
             "particles.spacing=2", "output.energy_interval=0.01"});
  app::Discretisation disc = app::place_points(s);
  app::MethodSetup setup = method == "fdm" ? app::setup_fdm(s, disc) : app::setup_hpm(s, disc);
  struct Energies : solver::Observer {
    std::vector<solver::EnergyRecord> records;
    void samples(double, const std::vector<solver::ReceiverSample>&) override {}
    void energy(const solver::EnergyRecord& e) override { records.push_back(e); }
  } observer;
  setup.sim->run(observer);
  return observer.records;
}

}  // namespace

// Reflections as recorded in docs/verification.md (FDM C-PML), with a margin of 1.5.
TEST(Cpml, FdmCpmlOfOneWavelengthReflectsAsMeasuredAtNormalAnd45Degrees) {
  using hpmseis::testing::kScene;
  using hpmseis::testing::kScene45;
  // Normal incidence: an 800 m x 200 m box, the right side absorbing (layer 720-800 m).
  const auto ref = run_fdm(kScene, "cpml_ref", "");
  const auto r_cpml = reflection(run_fdm(kScene, "cpml_n", "cpml"), ref, 0.16);
  const auto r_sponge = reflection(run_fdm(kScene, "sponge_n", "sponge"), ref, 0.16);
  const double recorded_cpml[] = {kFdmCpmlNormal0, kFdmCpmlNormal1};
  const double recorded_sponge[] = {kFdmSpongeNormal0, kFdmSpongeNormal1};
  for (std::size_t r = 0; r < r_cpml.size(); ++r) {
    expect_at_most("FDM C-PML normal incidence, receiver " + std::to_string(r), r_cpml[r],
                   recorded_cpml[r], 1.5);
    hpmseis::testing::expect_as_measured(
        "FDM sponge normal incidence, receiver " + std::to_string(r), r_sponge[r],
        recorded_sponge[r], 0.05);
  }
  // 45 degrees: a 700 m deep box, the reflection off the right side's layer (inner edge 720 m).
  const auto ref45 = run_fdm(kScene45, "cpml_ref45", "");
  const double c45 = reflection(run_fdm(kScene45, "cpml_45", "cpml"), ref45, 0.2)[0];
  const double s45 = reflection(run_fdm(kScene45, "sponge_45", "sponge"), ref45, 0.2)[0];
  expect_at_most("FDM C-PML 45 degrees", c45, kFdmCpml45, 1.5);
  hpmseis::testing::expect_as_measured("FDM sponge 45 degrees", s45, kFdmSponge45, 0.05);
}

TEST(Cpml, LongRunWithFreeSurfaceCornersStaysStable) {
  // The sponge tests' corner scene (a vertical force on the free top of an 800 m x 400 m box,
  // the other three sides absorbing) with the C-PML, 5 s (about 20000 steps at h = 2 m):
  // everything leaves through the layer and the energy must stay down. (With a free outer edge
  // of the layer it grew back to blow-up within 1.2 s.)
  const std::vector<solver::EnergyRecord> records = corner_energies("fdm", 5.0);
  double peak = 0.0, late_max = 0.0, at_1s = 0.0;
  for (const auto& e : records) {
    peak = std::max(peak, e.total());
    if (e.time <= 1.0) at_1s = e.total();
    if (e.time > 1.0) late_max = std::max(late_max, e.total());
    EXPECT_FALSE(e.balance_exact);
  }
  std::printf("C-PML long run: energy at 1 s %.3e of its peak, largest after 1 s %.3e, at 5 s %.3e\n",
              at_1s / peak, late_max / peak, records.back().total() / peak);
  // A residue near round-off: margin 3.
  expect_at_most("FDM C-PML long run, largest energy after 1 s / peak", late_max / peak,
                 kFdmCpmlLongLate, 3.0);
  EXPECT_GT(records.back().time, 4.99);
}

TEST(Cpml, HpmCpmlOfOneWavelengthReflectsAsMeasuredAtNormalAnd45Degrees) {
  using hpmseis::testing::kScene;
  using hpmseis::testing::kScene45;
  // The experimental particle PML (solver/hpm/hpm_pml.hpp) on the sponge tests' scenes; the
  // sponge's figures are in test_sponge.cpp (2.34 / 2.61 / 4.85 %).
  const auto ref = run_with("hpm", kScene, "hpml_ref", "");
  const auto r_pml = reflection(run_with("hpm", kScene, "hpml_n", "cpml"), ref, 0.16);
  const double recorded[] = {kHpmCpmlNormal0, kHpmCpmlNormal1};
  for (std::size_t r = 0; r < r_pml.size(); ++r)
    expect_at_most("HPM C-PML normal incidence, receiver " + std::to_string(r), r_pml[r],
                   recorded[r], 1.5);
  const auto ref45 = run_with("hpm", kScene45, "hpml_ref45", "");
  const double c45 = reflection(run_with("hpm", kScene45, "hpml_45", "cpml"), ref45, 0.2)[0];
  expect_at_most("HPM C-PML 45 degrees", c45, kHpmCpml45, 1.5);
}

TEST(Cpml, HpmLongRunWithFreeSurfaceCornersDecays) {
  // The corner scene with the particle PML, 3 s at h = 2 m (about 12000 steps).
  const std::vector<solver::EnergyRecord> records = corner_energies("hpm", 3.0);
  double peak = 0.0, late_max = 0.0;
  for (const auto& e : records) {
    peak = std::max(peak, e.total());
    if (e.time > 1.5) late_max = std::max(late_max, e.total());
    EXPECT_FALSE(e.balance_exact);
  }
  std::printf("HPM C-PML long run: largest energy after 1.5 s %.3e of its peak, at 3 s %.3e\n",
              late_max / peak, records.back().total() / peak);
  // A 10 s run decays to 2.9e-11 (measured once, not asserted).
  expect_at_most("HPM C-PML long run, largest energy after 1.5 s / peak", late_max / peak,
                 kHpmCpmlLongLate, 1.5);
  EXPECT_GT(records.back().time, 2.99);
}
