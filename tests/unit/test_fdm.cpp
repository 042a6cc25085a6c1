// Unit tests of the staggered-grid FDM reference (solver/fdm): Courant limits and stability of
// the imaged free boundaries, input checks, rigid motion and linear exactness of the point
// coupling, reciprocity, closed-box energy, free-surface reflection, thread independence and
// the sponge.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "solver/fdm/fdm_simulation.hpp"

using namespace hpmseis;
using namespace hpmseis::solver;
using namespace hpmseis::solver::fdm;

namespace {

const Material kRock{"rock", 4000.0, 2310.0, 2700.0};

FdmModel box_model(int nx, int ny, double h, Order order, double x0 = 0.0, double y0 = 0.0) {
  FdmModel m;
  m.grid = {x0, y0, h, nx, ny};
  m.order = order;
  m.materials = {kRock};
  m.material.assign(static_cast<std::size_t>(nx + 1) * static_cast<std::size_t>(ny + 1), 0);
  return m;
}

TimeSettings time_settings(double duration, double safety = 0.8) {
  TimeSettings t;
  t.duration = duration;
  t.safety = safety;
  return t;
}

PointSource ricker_force(Vec2 at, Vec2 dir, double f0, double t0) {
  PointSource s;
  s.position = at;
  s.direction = dir;
  s.amplitude = 1e6;
  s.wavelet = {WaveletType::ricker, f0, t0};
  return s;
}

/// A smooth velocity bump (both components) centred at c with width s.
auto bump(Vec2 c, double s) {
  return [c, s](Vec2 p) {
    const double r2 = (p.x - c.x) * (p.x - c.x) + (p.y - c.y) * (p.y - c.y);
    const double g = std::exp(-r2 / (2.0 * s * s));
    return Vec2{g, -0.6 * g};
  };
}

/// max |H - H0| / H0 over the run (energy every 10 steps) in a closed 300 m x 240 m box
/// (all sides free) with a smooth initial velocity bump (width 40 m).
double closed_box_energy_error(Order order, double h, double safety, int steps) {
  const int f = static_cast<int>(std::lround(10.0 / h));
  const FdmModel m = box_model(30 * f, 24 * f, h, order);
  FdmSimulation probe(m, {}, {}, time_settings(1.0, safety));
  const double dt = probe.time_step().dt;
  FdmSimulation sim(m, {}, {}, time_settings(dt * steps, safety));
  sim.set_initial_velocity(bump({140.0, 110.0}, 40.0));
  const double h0 = sim.energy().total();
  double err = 0.0;
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    if (k % 10 == 9) err = std::max(err, std::fabs(sim.energy().total() - h0) / h0);
  }
  return err;
}

struct Traces {
  std::vector<std::vector<double>> vx, vy;
};

Traces record(FdmSimulation& sim) {
  Traces t;
  const std::size_t nr = sim.sample_receivers().size();
  t.vx.resize(nr);
  t.vy.resize(nr);
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    const auto s = sim.sample_receivers();
    for (std::size_t r = 0; r < nr; ++r) {
      t.vx[r].push_back(s[r].vx);
      t.vy[r].push_back(s[r].vy);
    }
  }
  return t;
}

double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0, n = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    d += (a[k] - b[k]) * (a[k] - b[k]);
    n += b[k] * b[k];
  }
  return std::sqrt(d / n);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FdmCourant, ClosedFormLimits) {
  EXPECT_NEAR(courant_limit(Order::second), 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(courant_limit(Order::fourth), 0.60609, 1e-5);
  const FdmModel m = box_model(20, 20, 2.0, Order::fourth);
  FdmSimulation sim(m, {}, {}, time_settings(0.01));
  const TimeStepInfo& ti = sim.time_step();
  EXPECT_NEAR(ti.stability.dt_limit, courant_limit(Order::fourth) * 2.0 / 4000.0, 1e-15);
  EXPECT_NEAR(ti.courant_limit(), courant_limit(Order::fourth), 1e-12);
  EXPECT_LE(ti.dt, 0.8 * ti.stability.dt_limit * (1 + 1e-12));
  EXPECT_NE(ti.stability.method.find("0.6061 h / vp"), std::string::npos) << ti.stability.method;
  std::printf("O2 limit %.5f, O4 limit %.5f; %s\n", courant_limit(Order::second),
              courant_limit(Order::fourth), ti.stability.method.c_str());
}

// The imaged free boundaries do not lower the Courant limit: a closed box excited on every
// wavenumber (random velocities) stays bounded at 0.99 of the limit and blows up at 1.05.
// (Near the limit the synchronised-velocity energy of the highest modes oscillates by up to a
// factor ~2, so "bounded" means: no growth from the first 1000 steps to the last 1000; a mode
// above the limit grows by a factor > 1e6 within a few hundred steps.)
TEST(FdmCourant, FreeBoundariesKeepTheLimit) {
  for (Order order : {Order::second, Order::fourth}) {
    for (double ratio : {0.99, 1.05}) {
      const FdmModel m = box_model(24, 18, 5.0, order);
      TimeSettings t = time_settings(1.0);
      const double limit = courant_limit(order) * 5.0 / 4000.0;
      t.dt = ratio * limit;
      t.allow_unstable = true;
      t.duration = 3000 * *t.dt;
      FdmSimulation sim(m, {}, {}, t);
      unsigned state = 12345u;
      sim.set_initial_velocity([&](Vec2) {
        auto rnd = [&] {
          state = state * 1664525u + 1013904223u;
          return static_cast<double>(state >> 8) / 16777216.0 - 0.5;
        };
        const double a = rnd();
        return Vec2{a, rnd()};
      });
      const double h0 = sim.energy().total();
      double first = 0.0, last = 0.0;
      for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
        sim.step();
        const double h = sim.energy().total();
        if (k < 1000) first = std::max(first, h);
        if (k >= 2000) last = std::max(last, h);
        if (!(h < 1e6 * h0)) {
          last = h;
          break;
        }
      }
      std::printf("O%d at %.2f x the Courant limit: max H / H0 %.3g (steps 1-1000), %.3g "
                  "(2001-3000 or at blow-up)\n",
                  static_cast<int>(order), ratio, first / h0, last / h0);
      if (ratio < 1.0) {
        EXPECT_LT(last / first, 1.05) << "O" << static_cast<int>(order);
        EXPECT_LT(first / h0, 3.0) << "O" << static_cast<int>(order);
      } else {
        EXPECT_FALSE(last < 1e6 * h0) << "O" << static_cast<int>(order);
      }
    }
  }
}

TEST(FdmModelCheck, ValidateGivesClearErrors) {
  FdmModel m = box_model(10, 10, 1.0, Order::fourth);
  EXPECT_EQ(error_of([&] { validate(m); }), "");
  FdmModel a = m;
  a.grid.h = 0.0;
  EXPECT_NE(error_of([&] { validate(a); }).find("spacing h = 0"), std::string::npos);
  FdmModel b = box_model(3, 10, 1.0, Order::fourth);
  EXPECT_NE(error_of([&] { validate(b); }).find("at least 4 cells"), std::string::npos);
  FdmModel c = m;
  c.material.pop_back();
  EXPECT_NE(error_of([&] { validate(c); }).find("material array has 120 entries"),
            std::string::npos)
      << error_of([&] { validate(c); });
  FdmModel d = m;
  d.material[13] = 1;
  EXPECT_NE(error_of([&] { validate(d); }).find("normal node (2, 1) has material index 1"),
            std::string::npos)
      << error_of([&] { validate(d); });
  FdmModel e = m;
  e.materials[0].vs = 5000.0;
  EXPECT_NE(error_of([&] { validate(e); }).find("FDM material 0 'rock'"), std::string::npos);
  FdmModel f = m;
  f.materials.clear();
  EXPECT_NE(error_of([&] { validate(f); }).find("no material"), std::string::npos);
}

TEST(FdmCoupling, PointsOutsideTheGridGiveAnInputError) {
  const FdmModel m = box_model(10, 10, 1.0, Order::fourth, 0.0, -10.0);
  const std::string e1 = error_of([&] {
    FdmSimulation s(m, {ricker_force({5.0, -5.0}, {1, 0}, 50, 0.024),
                        ricker_force({10.5, -5.0}, {1, 0}, 50, 0.024)},
                    {}, time_settings(0.01));
  });
  EXPECT_EQ(e1, "source 1 at (10.5, -5) lies outside the FDM grid [0, 10] x [-10, 0]");
  const std::string e2 = error_of([&] {
    FdmSimulation s(m, {}, {{"R1", {3.0, 0.25}}}, time_settings(0.01));
  });
  EXPECT_EQ(e2, "receiver 'R1' at (3, 0.25) lies outside the FDM grid [0, 10] x [-10, 0]");
  // On the boundary lines and at the corners is inside.
  EXPECT_EQ(error_of([&] {
              FdmSimulation s(m, {}, {{"a", {0.0, 0.0}}, {"b", {10.0, -10.0}}},
                              time_settings(0.01));
            }),
            "");
}

// Rigid motion (translation plus infinitesimal rotation) strains nothing; the receivers
// interpolate linear fields exactly, also beyond the outermost velocity lines.
TEST(FdmCoupling, RigidMotionAndLinearExactness) {
  for (Order order : {Order::second, Order::fourth}) {
    const FdmModel m = box_model(12, 10, 2.0, order, 100.0, -20.0);
    const std::vector<Receiver> rec = {{"in", {107.3, -11.1}},   {"top", {113.9, 0.0}},
                                       {"corner", {100.0, -20.0}}, {"right", {124.0, -3.3}},
                                       {"near", {100.6, -19.5}}};
    FdmSimulation sim(m, {}, rec, time_settings(0.002));
    auto lin = [](Vec2 p) {
      return Vec2{0.3 + 0.01 * (p.x - 100.0) - 0.02 * p.y, -0.7 + 0.03 * (p.x - 100.0) + 0.015 * p.y};
    };
    sim.set_initial_velocity(lin);
    const auto s = sim.sample_receivers();
    for (std::size_t r = 0; r < rec.size(); ++r) {
      EXPECT_NEAR(s[r].vx, lin(rec[r].position).x, 1e-13) << rec[r].name;
      EXPECT_NEAR(s[r].vy, lin(rec[r].position).y, 1e-13) << rec[r].name;
    }
    // Rigid motion: v = (a - w y, b + w x).
    const double w = 0.01;
    auto rigid = [w](Vec2 p) { return Vec2{0.5 - w * p.y, -0.25 + w * (p.x - 100.0)}; };
    sim.set_initial_velocity(rigid);
    const double k0 = sim.energy().kinetic;
    for (int k = 0; k < 20; ++k) sim.step();
    const EnergyRecord e = sim.energy();
    EXPECT_LT(e.elastic, 1e-24 * k0) << "O" << static_cast<int>(order);
    EXPECT_NEAR(e.kinetic / k0, 1.0, 1e-13);
    const auto s2 = sim.sample_receivers();
    EXPECT_NEAR(s2[0].vx, rigid(rec[0].position).x, 1e-12);
    EXPECT_NEAR(s2[0].ux, 20 * sim.time_step().dt * rigid(rec[0].position).x, 1e-12);
  }
}

// G_ij(A, B) = G_ji(B, A): vy at B from an x-force at A equals vx at A from a y-force at B,
// with one point on the free surface (extrapolated coupling) and one near a corner.
TEST(FdmCoupling, ReciprocityOfSourcesAndReceivers) {
  struct Case {
    Order order;
    Vec2 a, b;
    int nx, ny;
    double duration, tol;
  };
  // O2: exactly adjoint operators, exact reciprocity over many reflections. O4: the O2
  // closure of its stress update is not the exact adjoint, so the check stops before the
  // waves reach the boundary (its influence is then below round-off).
  const Case cases[] = {{Order::second, {123.0, 77.0}, {251.3, 240.0}, 30, 24, 0.4, 1e-11},
                        {Order::second, {14.0, 7.5}, {188.1, 101.7}, 30, 24, 0.4, 1e-11},
                        {Order::fourth, {1003.0, 977.0}, {1061.3, 1020.0}, 200, 200, 0.1, 1e-11}};
  for (const Case& c : cases) {
    const FdmModel m = box_model(c.nx, c.ny, 10.0, c.order);
    FdmSimulation ab(m, {ricker_force(c.a, {1, 0}, 40, 0.03)}, {{"B", c.b}},
                     time_settings(c.duration));
    FdmSimulation ba(m, {ricker_force(c.b, {0, 1}, 40, 0.03)}, {{"A", c.a}},
                     time_settings(c.duration));
    const Traces t1 = record(ab), t2 = record(ba);
    const double d = rel_diff(t1.vy[0], t2.vx[0]);
    std::printf("reciprocity O%d: relative difference %.3g (peak %.3g m/s)\n",
                static_cast<int>(c.order), d,
                *std::max_element(t1.vy[0].begin(), t1.vy[0].end()));
    EXPECT_LT(d, c.tol);
  }
}

// A closed box (all sides free), initial smooth velocity, 10^4 steps. O2: the operators are
// exactly adjoint, so the energy error is the leap-frog's O(dt^2) oscillation (ratio ~4 when
// dt halves). O4: the O2 closure of the stress update next to the boundaries is not the exact
// adjoint of the imaged velocity update, which adds a bounded, dt-independent energy defect
// that converges with h (measured: 0.68 % at h = 10 m and dt = 0.8 limit, 0.52 % at dt / 2,
// 0.12 % at h = 5 m and the same Courant number); it is asserted to stay below 1 %, to
// decrease with dt and to converge (ratio > 3.5) when h halves at fixed Courant number.
TEST(FdmEnergy, ClosedBoxEnergyIsConserved) {
  const double e1 = closed_box_energy_error(Order::second, 10.0, 0.8, 10000);
  const double e2 = closed_box_energy_error(Order::second, 10.0, 0.4, 20000);
  std::printf("O2 closed box: max |H - H0| / H0 = %.3g (dt = 0.8 limit, 1e4 steps), %.3g "
              "(dt / 2, 2e4 steps), ratio %.2f\n", e1, e2, e1 / e2);
  EXPECT_LT(e1, 5e-3);
  EXPECT_GT(e1 / e2, 3.5);
  EXPECT_LT(e1 / e2, 4.5);
  const double f1 = closed_box_energy_error(Order::fourth, 10.0, 0.8, 10000);
  const double f2 = closed_box_energy_error(Order::fourth, 10.0, 0.4, 20000);
  const double f3 = closed_box_energy_error(Order::fourth, 5.0, 0.4, 40000);
  std::printf("O4 closed box: max |H - H0| / H0 = %.3g (h = 10 m, dt = 0.8 limit, 1e4 steps), "
              "%.3g (dt / 2), %.3g (h = 5 m, dt / 4); ratios %.2f (dt / 2), %.2f (h / 2)\n",
              f1, f2, f3, f1 / f2, f2 / f3);
  EXPECT_LT(f1, 1e-2);
  EXPECT_LT(f2, f1);
  EXPECT_GT(f2 / f3, 3.5);
}

// A plane P pulse (initial vy(y), half of it going up) reflects at the free top with the
// right sign: velocity doubles on the surface and the reflected pulse has the incident sign.
TEST(FdmFreeSurface, PlanePWaveReflectsWithTheRightSign) {
  const FdmModel m = box_model(400, 200, 5.0, Order::fourth, 0.0, -1000.0);
  const double yc = -500.0, s = 30.0, vp = kRock.vp;
  // Receivers on the centre line: on the surface and 200 m below it.
  FdmSimulation sim(m, {}, {{"top", {1000.0, 0.0}}, {"deep", {1000.0, -200.0}}},
                    time_settings(0.22));
  sim.set_initial_velocity([&](Vec2 p) {
    return Vec2{0.0, std::exp(-(p.y - yc) * (p.y - yc) / (2 * s * s))};
  });
  const Traces t = record(sim);
  const double dt = sim.time_step().dt;
  auto peak_near = [&](const std::vector<double>& v, double tc) {
    double best = 0.0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      const double tk = (k + 1) * dt;
      if (std::fabs(tk - tc) < 0.02 && std::fabs(v[k]) > std::fabs(best)) best = v[k];
    }
    return best;
  };
  const double top = peak_near(t.vy[0], 500.0 / vp);
  const double inc = peak_near(t.vy[1], 300.0 / vp), refl = peak_near(t.vy[1], 700.0 / vp);
  std::printf("plane P: surface peak vy %.4f (exact 1), at 200 m incident %.4f, reflected %.4f "
              "(exact 0.5, 0.5); surface vx %.2g\n",
              top, inc, refl, peak_near(t.vx[0], 500.0 / vp));
  EXPECT_NEAR(top, 1.0, 0.02);
  EXPECT_NEAR(inc, 0.5, 0.01);
  EXPECT_NEAR(refl, 0.5, 0.01);
  EXPECT_LT(std::fabs(peak_near(t.vx[0], 500.0 / vp)), 1e-6);
}

namespace {

struct ThreadRun {
  std::vector<std::vector<double>> samples;
  std::vector<double> energies;
};

ThreadRun run_with_threads(int threads, Order order) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  const FdmModel m = box_model(80, 60, 5.0, order);
  PointSource inj = ricker_force({130.0, 170.0}, {0.6, 0.8}, 60, 0.02);
  inj.type = SourceType::velocity;
  inj.amplitude = 1e-3;
  FdmSimulation sim(m, {ricker_force({201.0, 149.0}, {1, 0}, 60, 0.02), inj},
                    {{"a", {300.0, 250.0}}, {"b", {42.0, 17.0}}}, time_settings(0.08),
                    {true, true, true, false}, SpongeProfile::for_velocity(60.0, kRock.vp));
  ThreadRun r;
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    for (const ReceiverSample& s : sim.sample_receivers())
      r.samples.push_back({s.vx, s.vy, s.ux, s.uy});
    if (k % 20 == 0) {
      const EnergyRecord e = sim.energy();
      r.energies.insert(r.energies.end(), {e.kinetic, e.elastic, e.source_work, e.sponge_loss});
    }
  }
  omp_set_num_threads(saved);
  return r;
}

}  // namespace

TEST(FdmThreads, OneAndTwoThreadsAreBitwiseIdentical) {
  for (Order order : {Order::second, Order::fourth}) {
    const ThreadRun a = run_with_threads(1, order), b = run_with_threads(2, order);
    ASSERT_EQ(a.samples.size(), b.samples.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < a.samples.size(); ++k)
      for (std::size_t c = 0; c < 4; ++c) differ += a.samples[k][c] != b.samples[k][c];
    for (std::size_t k = 0; k < a.energies.size(); ++k) differ += a.energies[k] != b.energies[k];
    EXPECT_EQ(differ, 0u) << "O" << static_cast<int>(order);
    EXPECT_GT(std::fabs(a.samples.back()[0]) + std::fabs(a.energies.back()), 0.0);
  }
}

// The sponge on three sides takes the wave out: the late part of a seismogram (after the
// side reflections arrive) is much weaker than without it, the energy left in the grid is
// small, and the balance H - W + D holds with the sponge's loss counted.
TEST(FdmSponge, ReducesReflectionsAndKeepsTheBalance) {
  struct Result {
    double late, energy_left, balance, work;
    std::size_t nodes;
  };
  auto run = [](bool absorbing) {
    const FdmModel m = box_model(120, 80, 5.0, Order::fourth, 0.0, -400.0);
    const AbsorbingSides sides = absorbing ? AbsorbingSides{true, true, true, false}
                                           : AbsorbingSides{};
    FdmSimulation sim(m, {ricker_force({300.0, -150.0}, {0, -1}, 40, 0.03)},
                      {{"R", {340.0, -100.0}}}, time_settings(0.4), sides,
                      SpongeProfile::for_velocity(100.0, kRock.vp));
    double late = 0.0, wmax = 0.0, bal = 0.0;
    const double dt = sim.time_step().dt;
    for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
      sim.step();
      const auto s = sim.sample_receivers();
      // Direct P and S have passed by 0.03 + 0.06 + 64 m / vs; reflections from the sides and
      // the bottom arrive after 0.1 s.
      if ((k + 1) * dt > 0.12) late += s[0].vx * s[0].vx + s[0].vy * s[0].vy;
      if (k % 10 == 9) {
        const EnergyRecord e = sim.energy();
        wmax = std::max(wmax, std::fabs(e.source_work));
        bal = std::max(bal, std::fabs(e.balance()));
      }
    }
    const EnergyRecord e = sim.energy();
    return Result{late, e.total(), bal / wmax, wmax, sim.sponge_nodes()};
  };
  const Result free = run(false), sponge = run(true);
  std::printf("sponge: late seismogram energy ratio %.3g; energy left %.3g %% (free box %.3g %%) "
              "of the work %.4g J/m; balance error %.2g (free %.2g); %zu damped nodes\n",
              sponge.late / free.late, 100 * sponge.energy_left / sponge.work,
              100 * free.energy_left / free.work, sponge.work, sponge.balance, free.balance,
              sponge.nodes);
  EXPECT_LT(sponge.late / free.late, 0.02);
  EXPECT_LT(sponge.energy_left / sponge.work, 0.02);
  EXPECT_GT(free.energy_left / free.work, 0.9);
  // The balance error (the leap-frog's O(dt^2) plus the O4 boundary defect; measured 0.48 %
  // with the sponge, 0.64 % without) is not raised by the sponge: its loss is counted.
  EXPECT_LT(sponge.balance, 1e-2);
  EXPECT_LT(free.balance, 1e-2);
  EXPECT_LT(sponge.balance, 1.2 * free.balance);
  // Nodes within 100 m of the left, right and bottom sides (vx and vy grids).
  EXPECT_GT(sponge.nodes, 2u * (120 + 80 + 80) * 20 - 2000u);
  EXPECT_EQ(free.nodes, 0u);
}

// Snapshots: the grid layout on the normal nodes, with velocities averaged onto them and
// displacements tracked only when snapshots are asked.
TEST(FdmFields, GridLayoutOnTheNormalNodes) {
  const FdmModel m = box_model(8, 6, 2.0, Order::fourth, 10.0, -12.0);
  FdmSimulation plain(m, {}, {}, time_settings(0.01));
  FdmSimulation snap(m, {}, {}, time_settings(0.01));
  snap.set_output_intervals(1, 5);
  EXPECT_GT(snap.memory_bytes(), plain.memory_bytes());
  auto rigid = [](Vec2) { return Vec2{0.25, -0.5}; };
  snap.set_initial_velocity(rigid);
  plain.set_initial_velocity(rigid);
  for (int k = 0; k < 7; ++k) {
    snap.step();
    plain.step();
  }
  const FieldView f = snap.fields();
  EXPECT_EQ(f.layout, FieldView::Layout::grid);
  EXPECT_EQ(f.nx, 9);
  EXPECT_EQ(f.ny, 7);
  EXPECT_EQ(f.n, 63u);
  EXPECT_EQ(f.x0, 10.0);
  EXPECT_EQ(f.y0, -12.0);
  EXPECT_EQ(f.h, 2.0);
  EXPECT_NEAR(f.time, 7 * snap.time_step().dt, 1e-18);
  for (std::size_t k = 0; k < f.n; ++k) {
    EXPECT_NEAR(f.vx[k], 0.25, 1e-14);
    EXPECT_NEAR(f.vy[k], -0.5, 1e-14);
    EXPECT_NEAR(f.ux[k], 0.25 * f.time, 1e-14);
    EXPECT_NEAR(f.uy[k], -0.5 * f.time, 1e-14);
  }
  const FieldView g = plain.fields();  // no snapshots asked: no displacement, no div/curl
  EXPECT_EQ(g.ux, nullptr);
  EXPECT_EQ(g.div, nullptr);
  EXPECT_NEAR(g.vx[10], 0.25, 1e-14);
}

// The P/S split of snapshots: for v = (a x + b y, c x + d y) the grid differences are exact,
// div v = a + d and curl v = c - b, on the box sides too.
TEST(FdmFields, DivergenceAndCurlAreExactForALinearVelocity) {
  const FdmModel m = box_model(8, 6, 2.0, Order::fourth, 10.0, -12.0);
  FdmSimulation sim(m, {}, {}, time_settings(0.01));
  sim.set_output_intervals(1, 5, /*snapshot_displacement=*/false, /*snapshot_div_curl=*/true);
  const double a = 0.3, b = -0.7, c = 1.1, d = 0.4;
  sim.set_initial_velocity([&](Vec2 p) { return Vec2{a * p.x + b * p.y, c * p.x + d * p.y}; });
  const FieldView f = sim.fields();
  ASSERT_NE(f.div, nullptr);
  ASSERT_NE(f.curl, nullptr);
  EXPECT_EQ(f.ux, nullptr);
  for (std::size_t k = 0; k < f.n; ++k) {
    EXPECT_NEAR(f.div[k], a + d, 1e-12) << k;
    EXPECT_NEAR(f.curl[k], c - b, 1e-12) << k;
  }
}

// Heterogeneous medium (two layers, a soft one on top; harmonic-mean mu, averaged densities),
// O2: the operators stay exactly adjoint, so the closed-box energy error is O(dt^2).
TEST(FdmEnergy, LayeredClosedBoxEnergyIsConservedAtO2) {
  auto run = [](double safety, int steps) {
    FdmModel m = box_model(30, 24, 10.0, Order::second);
    m.materials.push_back({"soft", 2000.0, 1000.0, 2000.0});
    for (int j = 16; j <= 24; ++j)
      for (int i = 0; i <= 30; ++i) m.material[static_cast<std::size_t>(i + 31 * j)] = 1;
    FdmSimulation probe(m, {}, {}, time_settings(1.0, safety));
    FdmSimulation sim(m, {}, {}, time_settings(probe.time_step().dt * steps, safety));
    sim.set_initial_velocity(bump({140.0, 130.0}, 40.0));
    const double h0 = sim.energy().total();
    double err = 0.0;
    for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
      sim.step();
      if (k % 10 == 9) err = std::max(err, std::fabs(sim.energy().total() - h0) / h0);
    }
    return err;
  };
  const double e1 = run(0.8, 5000), e2 = run(0.4, 10000);
  std::printf("O2 layered closed box: max |H - H0| / H0 = %.3g, %.3g (dt / 2), ratio %.2f\n", e1,
              e2, e1 / e2);
  EXPECT_LT(e1, 5e-3);
  EXPECT_GT(e1 / e2, 3.5);
  EXPECT_LT(e1 / e2, 4.5);
}

// The energy balance H - W + D with force and velocity-injection sources, also inside the
// sponge: the work counted as the kicks do it keeps the balance at the integrator's O(dt^2).
TEST(FdmEnergy, SourceWorkBalancesTheEnergy) {
  auto run = [](double safety) {
    const FdmModel m = box_model(60, 40, 5.0, Order::second);
    PointSource inj = ricker_force({130.0, 90.0}, {0.6, 0.8}, 40, 0.03);
    inj.type = SourceType::velocity;
    inj.amplitude = 1e-3;
    FdmSimulation sim(m, {ricker_force({151.0, 99.0}, {1, 0}, 40, 0.03),
                          ricker_force({20.0, 30.0}, {0, 1}, 40, 0.03), inj},
                      {}, time_settings(0.1, safety), {true, false, false, false},
                      SpongeProfile::for_velocity(40.0, kRock.vp));
    double err = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
      sim.step();
      const EnergyRecord e = sim.energy();
      scale = std::max({scale, e.total(), std::fabs(e.source_work)});
      err = std::max(err, std::fabs(e.balance()));
    }
    return err / scale;
  };
  const double e1 = run(0.8), e2 = run(0.4);
  std::printf("balance with force, injection and sponge (O2): %.3g, %.3g (dt / 2), ratio %.2f\n",
              e1, e2, e1 / e2);
  EXPECT_LT(e1, 1e-2);
  EXPECT_GT(e1 / e2, 3.0);
}

namespace {
/// max |v^{n+1} - v^n - dt (a^n + a^{n+1}) / 2| over a run, and the largest |v^{n+1} - v^n|:
/// the leapfrog's synchronised velocities obey the trapezoidal rule in its a^n exactly.
template <class Sim>
std::pair<double, double> acceleration_residual(Sim& sim, std::size_t n_receivers) {
  const double dt = sim.time_step().dt;
  auto s0 = sim.sample_receivers();
  double worst = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    const auto s1 = sim.sample_receivers();
    for (std::size_t r = 0; r < n_receivers; ++r) {
      worst = std::max({worst, std::fabs(s1[r].vx - s0[r].vx - 0.5 * dt * (s0[r].ax + s1[r].ax)),
                        std::fabs(s1[r].vy - s0[r].vy - 0.5 * dt * (s0[r].ay + s1[r].ay))});
      peak = std::max({peak, std::fabs(s1[r].vx - s0[r].vx), std::fabs(s1[r].vy - s0[r].vy)});
    }
    s0 = s1;
  }
  return {worst, peak};
}
}  // namespace

// Receiver strain and pressure: the gradient of the receivers' own interpolants of u on the vx
// and vy grids, exact for a linear field (after one step from a linear velocity and sigma = 0,
// u = dt v0 at every node); the acceleration is the leapfrog's a^n (the trapezoidal rule in
// it gives the synchronised velocities exactly).
TEST(FdmReceivers, StrainPressureAndAccelerationAtReceivers) {
  for (Order order : {Order::second, Order::fourth}) {
    const FdmModel m = box_model(40, 30, 2.0, order, 100.0, -60.0);
    const double K = kRock.lambda() + 2.0 * kRock.mu() / 3.0;
    const unsigned all = kReceiverAcceleration | kReceiverStrain | kReceiverPressure;
    const std::vector<Receiver> rec = {{"A", {137.3, -31.1}, all, K}, {"B", {151.1, -22.9}, all, K},
                                       {"plain", {140.0, -30.0}}};
    FdmSimulation sim(m, {}, rec, time_settings(0.002));
    const double a = 1e-3, b = -3e-4, c = 2e-4, d = -7e-4;  // v0 = (a x + b y, c x + d y) + const
    sim.set_initial_velocity([&](Vec2 p) { return Vec2{0.1 + a * p.x + b * p.y, -0.2 + c * p.x + d * p.y}; });
    sim.step();
    const double dt = sim.time_step().dt;
    const auto s = sim.sample_receivers();
    for (std::size_t r = 0; r < 2; ++r) {
      EXPECT_NEAR(s[r].exx, dt * a, 1e-12 * dt * std::fabs(a)) << rec[r].name;
      EXPECT_NEAR(s[r].eyy, dt * d, 1e-12 * dt * std::fabs(d)) << rec[r].name;
      EXPECT_NEAR(s[r].exy, dt * 0.5 * (b + c), 1e-12 * dt * std::fabs(d)) << rec[r].name;
      EXPECT_NEAR(s[r].pressure, -K * dt * (a + d), 1e-12 * K * dt * std::fabs(a + d)) << rec[r].name;
    }
    EXPECT_EQ(s[2].exx, 0.0);  // not asked: not computed
    EXPECT_EQ(s[2].ax, 0.0);

    FdmSimulation run(m, {ricker_force({141.0, -29.0}, {0.6, 0.8}, 150.0, 0.008)}, rec,
                      time_settings(0.012));
    const auto [worst, peak] = acceleration_residual(run, 2);  // A and B ask for it
    EXPECT_GT(peak, 0.0);
    EXPECT_LT(worst, 1e-9 * peak) << "O" << static_cast<int>(order);
  }
}
