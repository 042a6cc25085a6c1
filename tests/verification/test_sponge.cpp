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

using namespace hpmseis;

namespace {

const char* kScene = R"(
[domain]
type = "box"
xmin = 0.0
xmax = 800.0
ymin = -200.0
ymax = 0.0
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[particles]
spacing = 1.0
[time]
duration = 0.45
[[source]]
position = [300.0, -100.0]
direction = [1.0, 0.0]
amplitude = 1.0e6
f0 = 50.0
[[receiver]]
name = "R"
position = [500.0, -100.0]
[[receiver]]
name = "R45"
position = [500.0, -50.0]
)";

using Traces = std::vector<std::vector<solver::ReceiverSample>>;

// 45 degrees: the source 150 m from the sponge's inner edge (x = 720 m) and the receiver 300 m
// above it, so the reflection off the sponge arrives at 45 degrees of incidence; 600 m deep,
// so the free top's reflections stay away from the path.
const char* kScene45 = R"(
[domain]
type = "box"
xmin = 0.0
xmax = 800.0
ymin = -700.0
ymax = 0.0
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[particles]
spacing = 1.0
[time]
duration = 0.3
[[source]]
position = [570.0, -500.0]
direction = [0.7071067811865476, 0.7071067811865476]
amplitude = 1.0e6
f0 = 50.0
[[receiver]]
name = "R45"
position = [570.0, -200.0]
)";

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
