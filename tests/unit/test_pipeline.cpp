// Scene -> domain -> particles -> sponge: the pipeline pieces the commands share.
#include <gtest/gtest.h>

#include <cmath>

#include "cli/pipeline.hpp"
#include "cli/scene.hpp"
#include "core/error.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;

namespace {

app::Scene profile_scene(const std::vector<std::string>& sets, const std::string& extra = "") {
  const std::string prof = hpmseis::testing::write_temp_file(
      "pipeline", "terrain.csv", "distance,elevation\n0,0\n100,10\n200,0\n300,-5\n400,0\n");
  const std::string scene = hpmseis::testing::write_temp_file("pipeline", "scene.toml", R"(
[domain]
type = "profile"
file = "terrain.csv"
bottom = -150.0
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[particles]
spacing = 1.0
[time]
duration = 0.06
[[source]]
position = [200.0, 0.0]
on_surface = true
direction = [0.0, -1.0]
amplitude = 1.0e6
f0 = 100.0
[[receiver]]
name = "R"
position = [250.0, 0.0]
on_surface = true
[boundary]
width = 40.0
)" + extra);
  (void)prof;
  return app::load_scene(scene, sets);
}

}  // namespace

TEST(Pipeline, SpongeCoversExactlyTheBandAlongTheAbsorbingSides) {
  const app::Scene scene = profile_scene({});
  const app::Discretisation disc = app::discretise(scene);
  const solver::Sponge sp = app::make_sponge(scene, disc);
  ASSERT_FALSE(sp.node.empty());
  EXPECT_DOUBLE_EQ(sp.width, 40.0);
  std::vector<char> in(disc.particles.size(), 0);
  for (std::size_t k = 0; k < sp.node.size(); ++k) {
    const auto i = static_cast<std::size_t>(sp.node[k]);
    in[i] = 1;
    const double d = disc.domain.nearest_boundary(disc.particles.position(i), geometry::BoundaryKind::absorbing).distance;
    const double r = 1.0 - d / 40.0;
    EXPECT_NEAR(sp.gamma[k], sp.gamma_max * r * r, 1e-9 * sp.gamma_max) << i;
  }
  for (std::size_t i = 0; i < disc.particles.size(); ++i) {
    const double d = disc.domain.nearest_boundary(disc.particles.position(i), geometry::BoundaryKind::absorbing).distance;
    ASSERT_EQ(bool(in[i]), d < 40.0) << i << " at distance " << d;
  }
  // The source and the receiver (in the middle, on the free surface) are outside the sponge.
  EXPECT_GT(disc.domain.nearest_boundary(disc.sources[0].position, geometry::BoundaryKind::absorbing).distance, 40.0);
  EXPECT_DOUBLE_EQ(disc.sources[0].position.y, 0.0);  // moved onto the surface above x = 200
  EXPECT_DOUBLE_EQ(disc.receivers[0].position.y, -2.5);
}

TEST(Pipeline, EnergyBalanceCountsWhatTheSpongeTakesOut) {
  const app::Scene scene = profile_scene({});
  const app::Discretisation disc = app::discretise(scene);
  const solver::HpmModel model(disc.particles, scene.materials, scene.hpm);
  solver::HpmSimulation sim(model, disc.sources, disc.receivers, scene.time, app::make_sponge(scene, disc));
  struct Null : solver::Observer {
    void samples(double, const std::vector<solver::ReceiverSample>&) override {}
  } obs;
  const solver::RunResult r = sim.run(obs);
  const solver::EnergyRecord e = sim.energy();
  std::printf("sponge took %.4g J/m of %.4g J/m injected; balance error %.3e\n", e.sponge_loss,
              e.source_work, r.energy_balance_error);
  EXPECT_GT(e.sponge_loss, 0.1 * e.source_work);  // the waves have reached the sides
  EXPECT_LT(r.energy_balance_error, 2e-2);
  EXPECT_NEAR(e.balance(), 0.0, 2e-2 * e.source_work);
}

TEST(Pipeline, WidthWithoutAbsorbingBoundaryIsRefused) {
  try {
    profile_scene({"boundary.absorbing=[]"});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("boundary.width: is set but no side is absorbing"), std::string::npos)
        << e.what();
  }
}

// [[receiver_line]]: count receivers evenly from `from` to `to` (or one every `spacing` m),
// named PREFIX01 ..., with their quantities; on_surface moves each onto the terrain above its x;
// pressure gets the bulk modulus of the medium at the receiver.
TEST(Pipeline, ReceiverLinePlacesNamedReceiversOnTheSurface) {
  const app::Scene s = profile_scene({}, R"(
[[receiver_line]]
name = "L"
from = [40.0, 0.0]
to = [360.0, 0.0]
count = 9
on_surface = true
quantities = ["pressure", "acceleration"]
[[receiver_line]]
name = "D"
from = [100.0, -100.0]
to = [100.0, -20.0]
spacing = 25.0
)");
  ASSERT_EQ(s.receivers.size(), 1u + 9u + 4u);  // R, L1..L9, D1..D4 (-100, -75, -50, -25)
  EXPECT_EQ(s.receivers[1].name, "L1");
  EXPECT_EQ(s.receivers[9].name, "L9");
  EXPECT_EQ(s.receivers[10].name, "D1");
  EXPECT_EQ(s.receivers[13].name, "D4");
  EXPECT_EQ(s.receivers[13].position.y, -25.0);
  EXPECT_EQ(s.receivers[0].quantities, 0u);
  EXPECT_EQ(s.receivers[5].quantities, solver::kReceiverPressure | solver::kReceiverAcceleration);
  EXPECT_EQ(s.receivers[11].quantities, 0u);
  const app::Discretisation d = app::place_points(s);
  // The profile: 0 at x = 0, 10 at 100, 0 at 200, -5 at 300, 0 at 400 (linear between).
  auto ground = [](double x) {
    const double xs[] = {0, 100, 200, 300, 400}, zs[] = {0, 10, 0, -5, 0};
    for (int k = 0; k < 4; ++k)
      if (x <= xs[k + 1]) return zs[k] + (zs[k + 1] - zs[k]) * (x - xs[k]) / (xs[k + 1] - xs[k]);
    return 0.0;
  };
  for (int k = 0; k < 9; ++k) {
    const solver::Receiver& r = d.receivers[1 + k];
    EXPECT_DOUBLE_EQ(r.position.x, 40.0 + 40.0 * k) << r.name;
    EXPECT_NEAR(r.position.y, ground(r.position.x), 1e-9) << r.name;
    // K = lambda + 2 mu / 3 of vp 4000, vs 2310, rho 2700.
    const double mu = 2700.0 * 2310.0 * 2310.0, lambda = 2700.0 * 4000.0 * 4000.0 - 2.0 * mu;
    EXPECT_DOUBLE_EQ(r.bulk_modulus, lambda + 2.0 * mu / 3.0) << r.name;
  }
  EXPECT_EQ(d.receivers[10].position.y, -100.0);  // not on_surface: where the line puts it
  EXPECT_EQ(d.receivers[11].bulk_modulus, 0.0);   // no pressure asked
}
