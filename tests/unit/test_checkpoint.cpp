// Checkpoint state: records round-trip, a state restored into a fresh simulation
// continues bitwise, and a checkpoint of another set-up is refused with the difference named.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/state_io.hpp"
#include "solver/hpm/hpm_simulation.hpp"
#include "tests/support/particle_sets.hpp"

using namespace hpmseis;
using hpmseis::testing::lattice_box;
using hpmseis::testing::rock;

namespace {

/// Records every receiver sample (bitwise comparisons) and stops or checkpoints on request.
struct Recorder : solver::Observer {
  std::vector<double> values;
  std::size_t stop_at = 0;  ///< 0: never
  std::string state;        ///< the checkpoint written at stop_at
  void samples(double t, const std::vector<solver::ReceiverSample>& s) override {
    values.push_back(t);
    for (const auto& r : s) values.insert(values.end(), {r.vx, r.vy, r.ux, r.uy});
  }
  void energy(const solver::EnergyRecord& e) override {
    values.insert(values.end(), {e.kinetic, e.elastic, e.artificial, e.source_work, e.sponge_loss});
  }
  bool stop_requested() override { return stop_at && !state.size() && at_ >= stop_at; }
  void progress(const solver::ProgressInfo& p) override { at_ = p.step; }
  void checkpoint(const solver::Simulation& sim) override {
    StateWriter w;
    sim.save_state(w);
    state = w.bytes();
  }
  std::size_t at_ = 0;
};

solver::TimeSettings settings(solver::TimeScheme scheme = solver::TimeScheme::verlet) {
  solver::TimeSettings ts;
  ts.duration = 0.02;
  ts.scheme = scheme;
  return ts;
}

solver::PointSource source() {
  solver::PointSource s;
  s.position = {20.3, 14.6};
  s.amplitude = 1e6;
  s.wavelet = {solver::WaveletType::ricker, 150.0, 0.008};
  return s;
}

solver::Sponge sponge(const solver::HpmModel& m) {  // the bottom rows absorb
  solver::Sponge sp;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m.ref_y[i] < 4.0) {
      sp.node.push_back(static_cast<std::int32_t>(i));
      sp.gamma.push_back(300.0 * (4.0 - m.ref_y[i]));
    }
  return sp;
}

}  // namespace

TEST(StateIo, RecordsRoundTripAndMismatchesAreNamed) {
  StateWriter w;
  w.value("step", std::uint64_t{42});
  w.array("ux", std::vector<double>{1.0, -0.0, 3.5});
  w.text("scene", "a = 1\n");
  const std::string bytes = w.bytes();
  {
    StateReader r(bytes, "cp.bin");
    std::uint64_t step = 0;
    std::vector<double> ux(3);
    std::string scene;
    r.value("step", step);
    r.array("ux", ux);
    r.text("scene", scene);
    EXPECT_EQ(step, 42u);
    EXPECT_TRUE(std::signbit(ux[1]));
    EXPECT_EQ(ux[2], 3.5);
    EXPECT_EQ(scene, "a = 1\n");
    EXPECT_TRUE(r.at_end());
  }
  auto message = [&](auto&& read) {
    try {
      StateReader r(bytes, "cp.bin");
      read(r);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([](StateReader& r) { std::uint64_t s; r.value("steps", s); })
                .find("record 'step' found where 'steps' was expected"),
            std::string::npos);
  EXPECT_NE(message([](StateReader& r) {
              std::uint64_t s;
              r.value("step", s);
              std::vector<double> ux(4);
              r.array("ux", ux);
            }).find("'ux' holds 3 values, this run has 4"),
            std::string::npos);
  const std::string cut = bytes.substr(0, bytes.size() - 3);
  try {
    StateReader r(cut, "cp.bin");
    std::uint64_t s;
    std::vector<double> ux(3);
    std::string scene;
    r.value("step", s);
    r.array("ux", ux);
    r.text("scene", scene);
    FAIL() << "a truncated state was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cp.bin: "), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, RestoredHpmStateContinuesBitwise) {
  // Sponge, force source and the active region (still growing at the stop): every piece of
  // state a step reads must be in the checkpoint, for both time schemes (the fourth-order one
  // also keeps the receivers' acceleration history).
  const auto ps = lattice_box(40, 30, 1.0);
  const solver::HpmModel m(ps, {rock()}, {});
  const std::vector<solver::Receiver> rec = {{"A", {30.0, 20.0}}, {"B", {5.5, 2.5}}};
  for (const solver::TimeScheme scheme : {solver::TimeScheme::verlet, solver::TimeScheme::fourth_order}) {
  SCOPED_TRACE(scheme == solver::TimeScheme::verlet ? "verlet" : "fourth_order");
  auto settings = [&] { return ::settings(scheme); };
  solver::HpmSimulation whole(m, {source()}, rec, settings(), sponge(m));
  Recorder ref;
  whole.run(ref);
  ASSERT_GT(whole.steps_done(), 45u);  // 95 Verlet steps, 53 fourth-order ones

  solver::HpmSimulation first(m, {source()}, rec, settings(), sponge(m));
  Recorder part;
  part.stop_at = 37;
  const auto r1 = first.run(part);
  ASSERT_TRUE(r1.interrupted);
  ASSERT_FALSE(part.state.empty());
  ASSERT_LT(first.updated_fraction().value(), 1.0);  // the active region was in use

  solver::HpmSimulation second(m, {source()}, rec, settings(), sponge(m));
  StateReader r(part.state, "checkpoint");
  second.load_state(r);
  EXPECT_TRUE(r.at_end());
  EXPECT_EQ(second.steps_done(), first.steps_done());
  const auto r2 = second.run(part);
  EXPECT_FALSE(r2.interrupted);
  ASSERT_EQ(part.values.size(), ref.values.size());
  EXPECT_EQ(std::memcmp(part.values.data(), ref.values.data(), sizeof(double) * ref.values.size()), 0);
  EXPECT_EQ(r2.energy_balance_error, whole.run(ref).energy_balance_error);  // loop state restored
  EXPECT_EQ(second.updated_fraction(), whole.updated_fraction());
  }
}

TEST(Checkpoint, AnotherSetUpIsRefused) {
  const auto ps = lattice_box(40, 30, 1.0);
  const solver::HpmModel m(ps, {rock()}, {});
  solver::HpmSimulation sim(m, {source()}, {{"A", {30.0, 20.0}}}, settings());
  StateWriter w;
  sim.save_state(w);
  auto refused = [&](const solver::HpmModel& other, const solver::TimeSettings& ts,
                     const std::string& what) {
    solver::HpmSimulation s(other, {source()}, {{"A", {30.0, 20.0}}}, ts);
    StateReader r(w.bytes(), "cp.bin");
    try {
      s.load_state(r);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  solver::TimeSettings longer = settings();
  longer.duration = 0.03;
  longer.dt = sim.time_step().dt;
  refused(m, longer, "the number of steps differs");
  solver::TimeSettings smaller = settings();
  smaller.dt = 1e-5;
  refused(m, smaller, "the time step differs");
  // Same particle count, other positions (a changed profile file, say).
  auto moved = lattice_box(40, 30, 1.0);
  moved.x[5] += 0.01;
  const solver::HpmModel m2(moved, {rock()}, {});
  solver::TimeSettings same_dt = settings();
  same_dt.dt = sim.time_step().dt;
  refused(m2, same_dt, "the particle set");
}
