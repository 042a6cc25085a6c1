// The absorbing layer: reflection of a 50 Hz wavefield from a box side with the sponge, against
// a reference run in a box twice as wide (whose far side reflects only after the window), near
// normal incidence and at 45 degrees.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli/pipeline.hpp"
#include "cli/scene.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "tests/support/temp_files.hpp"
#include "tests/verification/absorber_scenes.hpp"

using namespace hpmseis;
using hpmseis::testing::kScene;
using hpmseis::testing::kScene45;
using hpmseis::testing::kSceneCorner;

namespace {

using Traces = std::vector<std::vector<solver::ReceiverSample>>;


Traces run(const std::vector<std::string>& sets, solver::Sponge* used = nullptr,
           const char* text = kScene) {
  const std::string path = hpmseis::testing::write_temp_file("sponge", "scene.toml", text);
  const app::Scene scene = app::load_scene(path, sets);
  const app::Discretisation disc = app::discretise(scene);
  const solver::HpmModel model(disc.particles, scene.materials, scene.hpm);
  solver::Sponge sponge = app::make_sponge(scene, disc);
  if (used) *used = sponge;
  solver::HpmSimulation sim(model, disc.sources, disc.receivers, scene.time, sponge);
  Traces out;
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    out.push_back(sim.sample_receivers());
  }
  return out;
}

/// max |a - b| over the run / incident peak of b (before `incident_end` s), per receiver.
std::vector<double> reflection(const Traces& a, const Traces& b, double dt,
                               double incident_end = 0.16, double diff_end = 1e9) {
  std::vector<double> out;
  for (std::size_t r = 0; r < b[0].size(); ++r) {
    double inc = 0.0, diff = 0.0;
    for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
      if ((k + 1) * dt < incident_end) inc = std::max({inc, std::fabs(b[k][r].vx), std::fabs(b[k][r].vy)});
      if ((k + 1) * dt < diff_end)
        diff = std::max({diff, std::fabs(a[k][r].vx - b[k][r].vx), std::fabs(a[k][r].vy - b[k][r].vy)});
    }
    out.push_back(diff / inc);
  }
  return out;
}

}  // namespace

TEST(Sponge, AbsorbsTheWavefieldAtTheBoxSide) {
  const Traces reference = run({"domain.xmax=1600"});
  solver::Sponge sponge;
  const Traces one = run({"boundary.absorbing=[\"right\"]"}, &sponge);
  const Traces two = run({"boundary.absorbing=[\"right\"]", "boundary.width=160"});
  const Traces free = run({});
  const double dt = 0.45 / static_cast<double>(reference.size());
  EXPECT_NEAR(sponge.width, 80.0, 1e-9);  // default: one dominant P wavelength, vp / f0
  const auto r_free = reflection(free, reference, dt);
  const auto r_one = reflection(one, reference, dt);
  const auto r_two = reflection(two, reference, dt);
  for (std::size_t r = 0; r < r_one.size(); ++r) {
    std::printf("receiver %zu: reflected / incident peak %.4f (free side), %.4f (sponge 1 "
                "wavelength), %.4f (2 wavelengths)\n",
                r, r_free[r], r_one[r], r_two[r]);
    EXPECT_GT(r_free[r], 0.3);   // the free side reflects strongly
    EXPECT_LT(r_one[r], 0.035);  // measured 0.023-0.026
    EXPECT_LT(r_two[r], 0.012);  // measured 0.008-0.010
  }
}

TEST(Sponge, AbsorbsAt45DegreesOfIncidence) {
  // Reference: the box twice as wide. The direct P and S pass the receiver by 0.13 s and
  // 0.154 s; the reflection off the right side (image path 549 m) follows from 0.16 s.
  const Traces reference = run({"domain.xmax=1600"}, nullptr, kScene45);
  const Traces one = run({"boundary.absorbing=[\"right\"]"}, nullptr, kScene45);
  // Two wavelengths with the same inner edge (x = 720 m), so the incidence stays 45 degrees.
  const Traces two = run({"domain.xmax=880", "boundary.absorbing=[\"right\"]",
                          "boundary.width_wavelengths=2"}, nullptr, kScene45);
  const Traces free = run({}, nullptr, kScene45);
  const double dt = 0.3 / static_cast<double>(reference.size());
  const double r_free = reflection(free, reference, dt, 0.2)[0];
  const double r_one = reflection(one, reference, dt, 0.2)[0];
  const double r_two = reflection(two, reference, dt, 0.2)[0];
  std::printf("45 degrees: reflected / incident peak %.4f (free side), %.4f (sponge 1 "
              "wavelength), %.4f (2 wavelengths)\n", r_free, r_one, r_two);
  // Measured 69 %, 4.85 % and 0.89 %: one wavelength is not enough at 45 degrees (the issue's
  // 1 % needs two), see docs/verification.md.
  EXPECT_GT(r_free, 0.3);
  EXPECT_LT(r_one, 0.06);
  EXPECT_LT(r_two, 0.012);
}

namespace {

// Grazing incidence on an absorbing bottom: source and receivers 20 m above the sponge's
// inner edge (y = -220 m), 300-600 m apart: the bottom's reflection arrives at 86-88 degrees
// from the normal, within a few ms of the direct wave.
const char* kSceneGrazing = R"(
[domain]
type = "box"
xmin = 0.0
xmax = 800.0
ymin = -300.0
ymax = 0.0
[boundary]
absorbing = ["bottom"]
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[hpm]
stabiliser = "kondo"
[particles]
spacing = 1.0
[time]
duration = 0.25
[[source]]
position = [100.0, -200.0]
direction = [1.0, 0.0]
amplitude = 1.0e6
f0 = 50.0
[[receiver]]
name = "R300"
position = [400.0, -200.0]
[[receiver]]
name = "R600"
position = [700.0, -200.0]
)";

}  // namespace

TEST(Sponge, TheCornerOfTheFreeSurfaceAbsorbsTheRayleighWaveAndStaysStable) {
  // Reference: the box twice as wide and deep (its sponges reflect only after the window).
  const Traces reference = run({"domain.xmax=1600", "domain.ymin=-800", "source.0.position=[400.0, -0.5]"},
                               nullptr, kSceneCorner);
  const Traces corner = run({}, nullptr, kSceneCorner);
  const Traces free_right = run({"boundary.absorbing=[\"left\", \"bottom\"]"}, nullptr, kSceneCorner);
  const double dt = 0.4 / static_cast<double>(reference.size());
  // The Rayleigh wave passes the receivers by 0.13 s; the right side's echo (image path
  // >= 400 m from the sponge's inner edge at 720 m) comes after 0.2 s, the bottom's P echo
  // after 0.17 s.
  const auto r_corner = reflection(corner, reference, dt, 0.16);
  const auto r_free = reflection(free_right, reference, dt, 0.16);
  for (std::size_t r = 0; r < r_corner.size(); ++r) {
    std::printf("corner, receiver %zu: reflected / incident peak %.4f (free right side), %.4f "
                "(sponge 1 wavelength)\n", r, r_free[r], r_corner[r]);
    EXPECT_GT(r_free[r], 0.2);
  }
  // Measured 0.87 % (the surface receiver: the Rayleigh wave) and 1.49 % (60 m deep).
  EXPECT_LT(r_corner[0], 0.015);
  EXPECT_LT(r_corner[1], 0.025);
}

TEST(Sponge, LongRunsWithSpongeCornersDecayWithoutGrowth) {
  // 1.5 s (about 9700 steps): every wave ends in the sponge; energy must fall, never grow.
  // Measured: 2.4e-8 of the maximum left at 1.5 s, balance error 8.9e-4.
  const std::string path = hpmseis::testing::write_temp_file("sponge_long", "scene.toml", kSceneCorner);
  const app::Scene scene = app::load_scene(path, {"time.duration=1.5"});
  const app::Discretisation disc = app::discretise(scene);
  const solver::HpmModel model(disc.particles, scene.materials, scene.hpm);
  solver::HpmSimulation sim(model, disc.sources, disc.receivers, scene.time, app::make_sponge(scene, disc));
  double e_max = 0.0, e_after = 0.0, worst_balance = 0.0;
  std::vector<double> late;
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    if (k % 100 != 99) continue;
    const solver::EnergyRecord e = sim.energy();
    e_max = std::max(e_max, e.total());
    worst_balance = std::max(worst_balance, std::fabs(e.balance()));
    if (e.time > 0.5) late.push_back(e.total());
    e_after = e.total();
  }
  bool growing = false;
  for (std::size_t k = 1; k < late.size(); ++k) growing |= late[k] > 1.05 * late[k - 1] && late[k] > 1e-6 * e_max;
  std::printf("long run: energy at 1.5 s %.3e of its maximum; balance error %.2e of the maximum\n",
              e_after / e_max, worst_balance / e_max);
  EXPECT_LT(e_after, 1e-3 * e_max);
  EXPECT_FALSE(growing) << "the energy grew after 0.5 s";
  EXPECT_LT(worst_balance, 0.02 * e_max);
}

TEST(Sponge, GrazingIncidenceIsMeasured) {
  const Traces reference = run({"domain.ymin=-700"}, nullptr, kSceneGrazing);
  const Traces one = run({}, nullptr, kSceneGrazing);
  const Traces two = run({"domain.ymin=-380", "boundary.width_wavelengths=2"}, nullptr, kSceneGrazing);
  const Traces free = run({"boundary.absorbing=[]"}, nullptr, kSceneGrazing);
  const double dt = 0.25 / static_cast<double>(reference.size());
  // The reflection overlaps the direct wave: the difference over the whole run, relative to the
  // direct wave's peak.
  const auto r_free = reflection(free, reference, dt, 0.25);
  const auto r_one = reflection(one, reference, dt, 0.25);
  const auto r_two = reflection(two, reference, dt, 0.25);
  for (std::size_t r = 0; r < r_one.size(); ++r) {
    std::printf("grazing, receiver %zu: reflected / incident peak %.4f (free bottom), %.4f "
                "(sponge 1 wavelength), %.4f (2 wavelengths)\n", r, r_free[r], r_one[r], r_two[r]);
    // Measured 127 / 66 % (free), 25 / 58 % (one wavelength), 8.8 / 31 % (two): at grazing
    // incidence the layer also damps the direct wave's Fresnel zone; keep sources and
    // receivers away from it (docs/verification.md).
    EXPECT_GT(r_free[r], 0.3);
    EXPECT_LT(r_one[r], 0.9 * r_free[r]);
    EXPECT_LT(r_two[r], 0.6 * r_one[r]);
  }
}
