// The time loop: energy conservation, stability limit, time stamps, reciprocity, threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <random>

#include "core/error.hpp"
#include "core/format.hpp"
#include "solver/common/wavelet.hpp"
#include "solver/hpm/hpm_simulation.hpp"
#include "tests/support/broadband.hpp"
#include "tests/support/particle_sets.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;
using hpmseis::testing::broadband_velocity;
using hpmseis::testing::lattice_box;
using hpmseis::testing::rock;

namespace {

solver::HpmParameters params(double e_hat, bool nonlinear = true) {
  solver::HpmParameters p;
  p.artificial_force_ratio = e_hat;
  p.nonlinear = nonlinear;
  return p;
}

struct EnergyHistory {
  std::vector<double> rel;  // (H - H0) / H0 every `every` steps
  double max_abs = 0.0;
};

EnergyHistory free_vibration(const solver::HpmModel& m, double courant, std::size_t steps,
                             std::size_t every, bool allow_unstable = false) {
  const double dt = courant * m.spacing() / rock().vp;
  solver::TimeSettings ts;
  ts.duration = dt * static_cast<double>(steps);
  ts.dt = dt;
  ts.allow_unstable = allow_unstable;
  solver::HpmSimulation sim(m, {}, {}, ts);
  std::vector<double> vx, vy;
  broadband_velocity(m, vx, vy);
  sim.set_initial_velocity(vx, vy);
  const double h0 = sim.energy().total();
  EnergyHistory hist;
  for (std::size_t k = 1; k <= steps; ++k) {
    sim.step();
    if (k % every == 0) {
      const double r = (sim.energy().total() - h0) / h0;
      hist.rel.push_back(r);
      hist.max_abs = std::max(hist.max_abs, std::isfinite(r) ? std::fabs(r) : INFINITY);
      if (!std::isfinite(r) || std::fabs(r) > 1e3) break;
    }
  }
  return hist;
}

double window_mean(const std::vector<double>& v, double a, double b) {
  const auto i0 = static_cast<std::size_t>(a * v.size()), i1 = static_cast<std::size_t>(b * v.size());
  double s = 0.0;
  for (std::size_t i = i0; i < i1; ++i) s += v[i];
  return s / static_cast<double>(i1 - i0);
}

}  // namespace

TEST(Simulation, FreeBlockEnergyHasNoSecularDriftAndSecondOrderError) {
  const auto ps = lattice_box(40, 40, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5));
  const EnergyHistory coarse = free_vibration(m, 0.4, 10000, 10);
  const EnergyHistory fine = free_vibration(m, 0.2, 20000, 20);
  ASSERT_EQ(coarse.rel.size(), 1000u);
  ASSERT_EQ(fine.rel.size(), 1000u);
  // Bounded error: the shadow-Hamiltonian plateau (about 1e-3 at Courant 0.4).
  EXPECT_LT(coarse.max_abs, 5e-3);
  // No secular drift: the mean error late in the run equals the mean early in the run.
  for (const EnergyHistory* h : {&coarse, &fine}) {
    const double early = window_mean(h->rel, 0.1, 0.3), late = window_mean(h->rel, 0.8, 1.0);
    EXPECT_LT(std::fabs(late - early), 0.1 * h->max_abs)
        << "early " << early << ", late " << late << ", max " << h->max_abs;
  }
  // Second order in dt: halving dt divides the energy error by about 4.
  const double ratio = coarse.max_abs / fine.max_abs;
  std::printf("energy error: max |dH/H0| %.3e at Courant 0.4, %.3e at 0.2 (ratio %.2f); "
              "drift late-early %.2e / %.2e\n",
              coarse.max_abs, fine.max_abs, ratio,
              window_mean(coarse.rel, 0.8, 1.0) - window_mean(coarse.rel, 0.1, 0.3),
              window_mean(fine.rel, 0.8, 1.0) - window_mean(fine.rel, 0.1, 0.3));
  EXPECT_GT(ratio, 3.5) << "ratio " << ratio;
  EXPECT_LT(ratio, 4.5) << "ratio " << ratio;
}

TEST(Simulation, StabilityEstimateMatchesLatticeAnalysisAndRealRuns) {
  const auto ps = lattice_box(40, 40, 1.0);
  // Courant limits of a finite block with free surfaces and 90-degree corners from an
  // independent Lanczos computation on the same operator (docs/method.md, Stability): 1.215 for
  // E_hat = 0, 1.094 for 0.5 E, 0.947 for 1.0 E.
  const double expected[3][2] = {{0.0, 1.215}, {0.5, 1.094}, {1.0, 0.947}};
  for (const auto& [e_hat, courant] : expected) {
    const solver::HpmModel m(ps, {rock()}, params(e_hat));
    const solver::StabilityEstimate est = solver::estimate_stability(m);
    const double c_est = rock().vp * est.dt_limit / m.spacing();
    EXPECT_NEAR(c_est, courant, 0.003 * courant) << "E_hat " << e_hat;
    std::printf("E_hat %.2f E: estimated Courant limit %.4f (%d power iterations)\n", e_hat,
                c_est, est.iterations);
    // Measured by running: stable just below the estimate, unstable just above it.
    const EnergyHistory below = free_vibration(m, 0.99 * c_est, 4000, 20);
    const EnergyHistory above = free_vibration(m, 1.02 * c_est, 4000, 20, true);
    std::printf("  run at 0.99 x: max |dH/H0| %.2e; at 1.02 x: %.2e\n", below.max_abs, above.max_abs);
    EXPECT_LT(below.max_abs, 0.05) << "E_hat " << e_hat << " at 0.99 x estimate";
    EXPECT_GT(above.max_abs, 10.0) << "E_hat " << e_hat << " at 1.02 x estimate";
  }
}

TEST(Simulation, UserTimeStepAboveTheLimitIsRefused) {
  const auto ps = lattice_box(20, 20, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5));
  solver::TimeSettings ts;
  ts.duration = 0.01;
  ts.dt = 1.2 * 1.094 / rock().vp;
  try {
    solver::HpmSimulation sim(m, {}, {}, ts);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds the stability limit"), std::string::npos);
  }
}

TEST(Simulation, BlowUpIsDetectedAndReported) {
  const auto ps = lattice_box(30, 30, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5));
  solver::TimeSettings ts;
  ts.dt = 1.3 * 1.094 / rock().vp;
  ts.duration = 2000 * *ts.dt;
  ts.allow_unstable = true;
  solver::PointSource src;
  src.position = {15.2, 14.9};
  src.amplitude = 1e6;
  src.wavelet = {solver::WaveletType::ricker, 200.0, 0.006};
  solver::HpmSimulation sim(m, {src}, {{"R", {10.0, 10.0}}}, ts);
  struct Count : solver::Observer {
    std::size_t n = 0;
    void samples(double, const std::vector<solver::ReceiverSample>&) override { ++n; }
  } obs;
  try {
    sim.run(obs);
    FAIL() << "expected a blow-up";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("blow-up"), std::string::npos) << e.what();
    // The message names where (guards, docs/stability.md) and the fix for a user dt.
    EXPECT_NE(std::string(e.what()).find("The largest velocities"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("reduce time.dt to at most"), std::string::npos) << e.what();
  }
  EXPECT_GT(obs.n, 1u);
  EXPECT_LT(sim.steps_done(), 2000u);  // stopped early
}

TEST(Guards, LatticeAndBlockReferencesOfTheStabilityLimit) {
  // The free block's limit (Courant 1.094 at E_hat = 0.5 E, above) is set by its surfaces and
  // corners, below the infinite lattice's; the reference block reproduces it, and the fastest
  // mode of the block lives at a corner or surface particle.
  const auto ps = lattice_box(30, 30, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5));
  solver::TimeSettings ts;
  ts.duration = 0.001;
  solver::HpmSimulation sim(m, {}, {}, ts);
  const auto& lm = sim.limiting_mode();
  ASSERT_FALSE(lm.particles.empty());
  const std::size_t i = lm.particles.front();
  EXPECT_LT(sim.neighbour_count(i), 8u) << "particle " << i;
  const double c_block = rock().vp * lm.block_dt_limit / m.spacing();
  const double c_lattice = rock().vp * lm.lattice_dt_limit / m.spacing();
  const double c_model = sim.time_step().courant_limit();
  std::printf("Courant limits: model %.4f, reference block %.4f, infinite lattice %.4f\n",
              c_model, c_block, c_lattice);
  EXPECT_NEAR(c_block, c_model, 0.003 * c_model);
  EXPECT_GT(c_lattice, 1.2 * c_block);
  // The interior particle's lattice value does not depend on which particle is asked.
  const std::size_t centre = 15 * 30 + 15;
  EXPECT_NEAR(solver::lattice_omega_max(m, centre), solver::lattice_omega_max(m, i),
              1e-9 * solver::lattice_omega_max(m, i));
}

TEST(Guards, NonaffineGuardFailsOnAGrowingZeroEnergyModeAndStaysQuietOnASmoothOne) {
  // E_hat = 1e-6 E: the checkerboard (a zero-energy mode of the MLS gradient) hardly feels a
  // restoring force, so its non-affine content grows for the whole run; a smooth motion has
  // little. With E_hat = 0 (switched off by the scene) the guard only warns.
  const auto ps = lattice_box(30, 30, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(1e-6, false));
  solver::TimeSettings ts;
  ts.duration = 400 * 0.8 * 1.2 / rock().vp;
  std::vector<double> vx(m.size()), vy(m.size(), 0.0), sx(m.size()), sy(m.size(), 0.0);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const auto a = static_cast<long>(std::lround(m.ref_x[i] - 0.5)),
               b = static_cast<long>(std::lround(m.ref_y[i] - 0.5));
    vx[i] = ((a + b) % 2 ? 1.0 : -1.0) * 1e-3 + 1e-3 * std::sin(0.2 * m.ref_y[i]);
    sx[i] = 1e-3 * std::sin(0.2 * m.ref_y[i]);
  }
  struct Warnings : solver::Observer {
    std::vector<std::string> text;
    void samples(double, const std::vector<solver::ReceiverSample>&) override {}
    void warning(double, const std::string& w) override { text.push_back(w); }
  };
  {
    solver::HpmSimulation sim(m, {}, {}, ts);
    sim.set_initial_velocity(vx, vy);
    Warnings obs;
    try {
      sim.run(obs);
      FAIL() << "expected the non-affine guard to stop the run";
    } catch (const RuntimeFailure& e) {
      EXPECT_NE(std::string(e.what()).find("non-affine growth"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("raise hpm.artificial_force"), std::string::npos)
          << e.what();
    }
    EXPECT_EQ(obs.text.size(), 1u);
    EXPECT_TRUE(sim.nonaffine_warned());
    std::printf("checkerboard: E_na / max H %.3g at t = %.4g s\n", sim.max_nonaffine_fraction(),
                sim.max_nonaffine_time());
  }
  {
    const solver::HpmModel off(ps, {rock()}, params(0.0, false));
    solver::HpmSimulation sim(off, {}, {}, ts);
    sim.set_initial_velocity(vx, vy);
    Warnings obs;
    sim.run(obs);  // no failure
    ASSERT_EQ(obs.text.size(), 1u);
    EXPECT_NE(obs.text[0].find("set hpm.artificial_force = 0.5"), std::string::npos) << obs.text[0];
    EXPECT_GT(sim.max_nonaffine_fraction(), solver::HpmSimulation::kNonaffineFail);
  }
  {
    // The default E_hat = 0.5 E with the smooth shear field (Ê = 0 would let the free
    // surfaces' particle-scale modes grow too).
    const solver::HpmModel normal(ps, {rock()}, params(0.5, false));
    solver::HpmSimulation sim(normal, {}, {}, ts);
    sim.set_initial_velocity(sx, sy);
    Warnings obs;
    sim.run(obs);
    EXPECT_TRUE(obs.text.empty());
    EXPECT_FALSE(sim.nonaffine_warned());
    EXPECT_LT(sim.max_nonaffine_fraction(), solver::HpmSimulation::kNonaffineWarn);
    std::printf("smooth shear: E_na / max H %.3g\n", sim.max_nonaffine_fraction());
  }
}

TEST(Simulation, VelocityTimeStampsAreExact) {
  // A free block pushed by a Ricker force: its momentum is the time integral of the force,
  // P(t_n) = int_0^t_n F dt. Velocities stamped half a step off would differ from it by
  // about dt/2 F(t); the trapezoidal error of the exact stamps is far smaller.
  const auto ps = lattice_box(30, 20, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5));
  solver::PointSource src;
  src.position = {12.3, 8.7};
  src.direction = {0.6, 0.8};
  src.amplitude = 1e6;
  const double f0 = 100.0, t0 = 0.012;
  src.wavelet = {solver::WaveletType::ricker, f0, t0};
  solver::TimeSettings ts;
  ts.duration = 0.03;
  ts.dt = 2.5e-5;
  solver::HpmSimulation sim(m, {src}, {}, ts);
  // int Ricker = (t - t0) exp(-a (t - t0)^2), a = pi^2 f0^2.
  auto integral = [&](double t) {
    const double a = M_PI * M_PI * f0 * f0;
    return (t - t0) * std::exp(-a * (t - t0) * (t - t0)) + t0 * std::exp(-a * t0 * t0);
  };
  double worst = 0.0, half_step_error = 0.0;
  for (std::size_t k = 0; k < 1200; ++k) {
    sim.step();
    const solver::FieldView f = sim.fields();
    double px = 0.0, py = 0.0;
    for (std::size_t i = 0; i < f.n; ++i) {
      px += f.vx[i] / m.inv_mass[i];
      py += f.vy[i] / m.inv_mass[i];
    }
    const double p = 1e6 * integral(sim.time());
    worst = std::max({worst, std::fabs(px - 0.6 * p), std::fabs(py - 0.8 * p)});
    half_step_error =
        std::max(half_step_error, 1e6 * std::fabs(integral(sim.time()) - integral(sim.time() - 0.5 * *ts.dt)));
  }
  std::printf("momentum error %.3e, a half-step stamp error would be %.3e\n", worst, half_step_error);
  EXPECT_LT(worst, 0.05 * half_step_error);
}

TEST(Simulation, EnergyBalanceHoldsOnAStableRunWithAForceSource) {
  // H - H0 equals the work of the source up to the integrator's O(dt^2) error (a wrong work
  // bookkeeping leaves an O(dt) or O(1) mismatch); a stable run is not flagged as a blow-up.
  const auto ps = lattice_box(120, 100, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5));
  solver::PointSource src;
  src.position = {60.3, 50.2};
  src.amplitude = 1e6;
  src.wavelet = {solver::WaveletType::ricker, 150.0, 0.008};  // 15 points per S wavelength
  struct Null : solver::Observer {
    void samples(double, const std::vector<solver::ReceiverSample>&) override {}
  } obs;
  auto balance = [&](std::optional<double> dt) {
    solver::TimeSettings ts;
    ts.duration = 0.03;
    ts.dt = dt;
    solver::HpmSimulation sim(m, {src}, {{"R", {80.0, 70.0}}}, ts);
    const solver::RunResult r = sim.run(obs);
    EXPECT_EQ(r.steps_done, sim.time_step().n_steps);
    const solver::EnergyRecord e = sim.energy();
    EXPECT_GT(e.source_work, 0.0);
    return std::pair{r.energy_balance_error, sim.time_step().dt};
  };
  const auto [coarse, dt] = balance(std::nullopt);  // default dt, Courant 0.875
  const auto fine = balance(0.5 * dt).first;
  std::printf("energy balance error %.3e at the default dt, %.3e at dt/2 (ratio %.2f)\n", coarse,
              fine, coarse / fine);
  EXPECT_LT(coarse, 2e-2);
  EXPECT_GT(coarse / fine, 3.0);
  EXPECT_LT(coarse / fine, 5.0);
}

TEST(Simulation, ReceiverInterpolationIsExactForLinearFieldsAndSourcesKeepTheirMoments) {
  const auto ps = hpmseis::testing::irregular_block(14, 12, 1.0, 0.25);
  const solver::HpmModel m(ps, {rock()}, params(0.5));
  std::vector<double> f(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) f[i] = 2.0 - 0.7 * m.ref_x[i] + 1.3 * m.ref_y[i];
  for (const Vec2 x : {Vec2{3.3, 4.1}, Vec2{0.2, 0.3}, Vec2{13.8, 11.7}, Vec2{7.0, 6.0}}) {
    const solver::PointCoupling c = solver::couple_point(m, x, "test point");
    EXPECT_NEAR(c.interpolate(f.data()), 2.0 - 0.7 * x.x + 1.3 * x.y, 1e-12);
    double s0 = 0, sx = 0, sy = 0;
    for (std::size_t q = 0; q < c.particles.size(); ++q) {
      s0 += c.weights[q];
      sx += c.weights[q] * m.ref_x[c.particles[q]];
      sy += c.weights[q] * m.ref_y[c.particles[q]];
    }
    EXPECT_NEAR(s0, 1.0, 1e-13);  // total force
    EXPECT_NEAR(sx, x.x, 1e-12);  // point of action
    EXPECT_NEAR(sy, x.y, 1e-12);
  }
  EXPECT_THROW(solver::couple_point(m, {40.0, 40.0}, "outside"), InputError);
}

TEST(Simulation, DiscreteSolutionIsReciprocal) {
  // Small-strain HPM with MLS receivers and the adjoint source spreading is exactly
  // reciprocal: u_j(B) for a force e_i at A equals u_i(A) for a force e_j at B.
  const auto ps = lattice_box(60, 50, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5, false));
  const Vec2 a{20.3, 21.7}, b{41.6, 30.2};
  solver::TimeSettings ts;
  ts.duration = 0.012;
  auto response = [&](Vec2 at, Vec2 dir, Vec2 rec) {
    solver::PointSource s;
    s.position = at;
    s.direction = dir;
    s.amplitude = 1e6;
    s.wavelet = {solver::WaveletType::ricker, 300.0, 0.004};
    solver::HpmSimulation sim(m, {s}, {{"R", rec}}, ts);
    std::vector<solver::ReceiverSample> out;
    for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
      sim.step();
      out.push_back(sim.sample_receivers()[0]);
    }
    return out;
  };
  const auto ab = response(a, {1.0, 0.0}, b);  // force x at A, read at B
  const auto ba = response(b, {0.0, 1.0}, a);  // force y at B, read at A
  double peak = 0.0, diff = 0.0;
  for (std::size_t k = 0; k < ab.size(); ++k) {
    peak = std::max(peak, std::fabs(ab[k].uy));
    diff = std::max(diff, std::fabs(ab[k].uy - ba[k].ux));  // u_y(B; e_x at A) = u_x(A; e_y at B)
  }
  EXPECT_GT(peak, 0.0);
  // To round-off: that of the stored M_i in the mixed-precision build (HPMSEIS_MIXED_PRECISION).
  const double bound = std::max(1e-9, 50.0 * std::numeric_limits<solver::StressScalar>::epsilon());
  EXPECT_LT(diff, bound * peak) << "peak " << peak << " diff " << diff;
}

TEST(Simulation, RunsAreBitwiseIdenticalForOneAndTwoThreads) {
  const auto ps = lattice_box(80, 60, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5));
  solver::PointSource s;
  s.position = {40.3, 30.6};
  s.amplitude = 1e6;
  s.wavelet = {solver::WaveletType::ricker, 300.0, 0.004};
  solver::TimeSettings ts;
  ts.duration = 0.006;
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    solver::HpmSimulation sim(m, {s}, {{"R", {55.5, 44.4}}}, ts);
    std::vector<double> trace;
    for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
      sim.step();
      const auto r = sim.sample_receivers()[0];
      trace.insert(trace.end(), {r.vx, r.vy, r.ux, r.uy});
    }
    const solver::EnergyRecord e = sim.energy();
    trace.insert(trace.end(), {e.kinetic, e.elastic, e.artificial, sim.time_step().dt});
    const solver::FieldView f = sim.fields();
    trace.insert(trace.end(), f.vx, f.vx + f.n);
    trace.insert(trace.end(), f.uy, f.uy + f.n);
    return trace;
  };
  const int saved = omp_get_max_threads();
  const auto one = run(1), two = run(2);
  omp_set_num_threads(saved);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(double)));
}

TEST(Simulation, VelocityInjectionAddsTheWaveletToTheSourceVelocityEachStep) {
  // The paper's source: v_k += N_k A s(t_n) d at every step. Momentum grows by
  // m A s(t_n) per step (uniform masses), and the energy balance counts the injected energy.
  const auto ps = lattice_box(40, 30, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5));
  solver::PointSource src;
  src.position = {20.2, 15.1};
  src.type = solver::SourceType::velocity;
  src.direction = {0.0, 1.0};
  src.amplitude = 1e-3;  // m/s
  src.wavelet = {solver::WaveletType::ricker, 50.0, 0.024};  // 18 points per S wavelength
  solver::TimeSettings ts;
  ts.duration = 0.05;
  solver::HpmSimulation sim(m, {src}, {}, ts);
  const double mass = 1.0 / m.inv_mass[0];
  double expected = 0.0, worst = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    expected += mass * src.amplitude * src.wavelet.value(sim.time());
    const solver::FieldView f = sim.fields();
    double px = 0.0, py = 0.0;
    for (std::size_t i = 0; i < f.n; ++i) {
      px += mass * f.vx[i];
      py += mass * f.vy[i];
    }
    worst = std::max({worst, std::fabs(py - expected), std::fabs(px)});
    peak = std::max(peak, std::fabs(expected));
  }
  EXPECT_GT(peak, 0.0);
  EXPECT_LT(worst, 1e-10 * peak);
  const solver::EnergyRecord e = sim.energy();
  EXPECT_GT(e.source_work, 0.0);
  // Balance to the O(dt^2) level of Stormer-Verlet at the default Courant number.
  EXPECT_NEAR(e.total(), e.source_work, 0.005 * e.source_work);
}

// The MLS gradient is exact for linear fields on any particle set (A_i^-1 consistency), so the
// snapshot P/S split gives div v = a + d and curl v = c - b at every particle, at the free
// surfaces and on a jittered set too; without the request the snapshot carries neither.
TEST(Simulation, SnapshotDivergenceAndCurlAreExactForALinearVelocity) {
  for (const double jitter : {0.0, 0.3}) {
    const auto ps = hpmseis::testing::irregular_block(20, 16, 1.0, jitter);
    const solver::HpmModel m(ps, {rock()}, params(0.5));
    solver::TimeSettings ts;
    ts.duration = 1e-3;
    solver::HpmSimulation sim(m, {}, {}, ts);
    EXPECT_EQ(sim.fields().div, nullptr);
    sim.set_output_intervals(1, 1, true, true);
    const double a = 0.3, b = -0.7, c = 1.1, d = 0.4;
    std::vector<double> vx(m.size()), vy(m.size());
    for (std::size_t i = 0; i < m.size(); ++i) {
      vx[i] = a * m.ref_x[i] + b * m.ref_y[i];
      vy[i] = c * m.ref_x[i] + d * m.ref_y[i];
    }
    sim.set_initial_velocity(vx, vy);
    const solver::FieldView f = sim.fields();
    ASSERT_NE(f.div, nullptr);
    ASSERT_NE(f.curl, nullptr);
    for (std::size_t i = 0; i < m.size(); ++i) {
      EXPECT_NEAR(f.div[i], a + d, 1e-11) << "jitter " << jitter << ", particle " << i;
      EXPECT_NEAR(f.curl[i], c - b, 1e-11) << "jitter " << jitter << ", particle " << i;
    }
  }
}

// Receiver strain and pressure come from the gradient of the receiver's interpolant built
// from the particles' MLS operators: exact for a linear displacement on any particle set, at
// the free surface too. Receivers that ask for nothing get nothing (zeros, no gradient).
TEST(Simulation, ReceiverStrainAndPressureAreExactForALinearDisplacement) {
  for (const double jitter : {0.0, 0.3}) {
    const auto ps = hpmseis::testing::irregular_block(20, 16, 1.0, jitter);
    const solver::HpmModel m(ps, {rock()}, params(0.5));
    solver::TimeSettings ts;
    ts.duration = 1e-3;
    const double K = rock().lambda() + 2.0 * rock().mu() / 3.0;
    const unsigned all = solver::kReceiverAcceleration | solver::kReceiverStrain | solver::kReceiverPressure;
    const std::vector<solver::Receiver> rec = {{"inside", {6.3, 7.7}, all, K},
                                               {"surface", {17.2, 16.0}, all, K},
                                               {"strain_only", {9.9, 3.1}, solver::kReceiverStrain, K},
                                               {"plain", {10.5, 5.5}}};
    solver::HpmSimulation sim(m, {}, rec, ts);
    const double a = 1e-4, b = -3e-5, c = 2e-5, d = -7e-5;  // u = (a x + b y, c x + d y)
    std::vector<double> ux(m.size()), uy(m.size()), zero(m.size(), 0.0);
    for (std::size_t i = 0; i < m.size(); ++i) {
      ux[i] = a * m.ref_x[i] + b * m.ref_y[i];
      uy[i] = c * m.ref_x[i] + d * m.ref_y[i];
    }
    sim.set_initial_state(ux, uy, zero, zero);
    const auto s = sim.sample_receivers();
    for (std::size_t r = 0; r < 3; ++r) {
      EXPECT_NEAR(s[r].exx, a, 1e-15) << rec[r].name << ", jitter " << jitter;
      EXPECT_NEAR(s[r].eyy, d, 1e-15) << rec[r].name << ", jitter " << jitter;
      EXPECT_NEAR(s[r].exy, 0.5 * (b + c), 1e-15) << rec[r].name << ", jitter " << jitter;
    }
    EXPECT_NEAR(s[0].pressure, -K * (a + d), 1e-15 * K) << "jitter " << jitter;
    EXPECT_NEAR(s[1].pressure, -K * (a + d), 1e-15 * K) << "jitter " << jitter;
    EXPECT_EQ(s[2].pressure, 0.0);  // not asked
    EXPECT_EQ(s[3].exx, 0.0);
    EXPECT_EQ(s[3].ax, 0.0);
  }
}

// The receiver's acceleration is the method's a = f / m at the sample time: with a constant
// force density, the interpolated a equals f / rho at the start; over a short run its time
// integral is the velocity change (trapezoidal rule, the kick-drift-kick's own).
TEST(Simulation, ReceiverAccelerationIntegratesToTheVelocity) {
  const auto ps = lattice_box(60, 60, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5));
  solver::TimeSettings ts;
  ts.duration = 0.01;
  solver::PointSource src;
  src.position = {30.2, 29.7};
  src.direction = {0.6, 0.8};
  src.amplitude = 1e6;
  src.wavelet = {solver::WaveletType::ricker, 200.0, 0.006};
  const std::vector<solver::Receiver> rec = {{"R", {34.0, 31.5}, solver::kReceiverAcceleration, 0.0}};
  solver::HpmSimulation sim(m, {src}, rec, ts);
  const double dt = sim.time_step().dt;
  auto s0 = sim.sample_receivers()[0];
  double worst = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    const auto s1 = sim.sample_receivers()[0];
    // v^{n+1} - v^n = dt (a^n + a^{n+1}) / 2 exactly for Stormer-Verlet (no sponge here).
    worst = std::max({worst, std::fabs(s1.vx - s0.vx - 0.5 * dt * (s0.ax + s1.ax)),
                      std::fabs(s1.vy - s0.vy - 0.5 * dt * (s0.ay + s1.ay))});
    peak = std::max({peak, std::fabs(s1.vx - s0.vx), std::fabs(s1.vy - s0.vy)});
    s0 = s1;
  }
  EXPECT_GT(peak, 0.0);
  EXPECT_LT(worst, 1e-9 * peak);
}

namespace {

/// Everything a run produces, step by step: receiver samples, energies at every 10th step,
/// and the final fields (u, v, and the snapshot's div/curl).
struct RunRecord {
  std::vector<double> values;
  std::vector<double> receivers;  ///< vx, vy, ux, uy of each receiver, step by step
  double updated_mid = 1.0, updated_end = 1.0;
};

RunRecord record_run(const solver::HpmModel& m, const std::vector<solver::PointSource>& sources,
                     const solver::Sponge& sponge, double duration, int threads,
                     const std::vector<double>* initial_vx = nullptr,
                     const std::vector<double>* initial_vy = nullptr,
                     solver::TimeScheme scheme = solver::TimeScheme::verlet) {
  omp_set_num_threads(threads);
  solver::TimeSettings ts;
  ts.duration = duration;
  ts.scheme = scheme;
  ts.snapshot_div_curl = true;
  solver::HpmSimulation sim(m, sources, {{"R1", {55.5, 44.4}}, {"R2", {12.25, 3.0}}}, ts, sponge);
  sim.set_output_intervals(1, 1, true, true);
  if (initial_vx) sim.set_initial_velocity(*initial_vx, *initial_vy);
  RunRecord rec;
  const std::size_t n = sim.time_step().n_steps;
  for (std::size_t k = 0; k < n; ++k) {
    sim.step();
    for (const auto& r : sim.sample_receivers()) {
      rec.values.insert(rec.values.end(), {r.vx, r.vy, r.ux, r.uy});
      rec.receivers.insert(rec.receivers.end(), {r.vx, r.vy, r.ux, r.uy});
    }
    if (k % 10 == 0) {
      const solver::EnergyRecord e = sim.energy();
      rec.values.insert(rec.values.end(), {e.kinetic, e.elastic, e.artificial, e.source_work, e.sponge_loss});
    }
    if (k == n / 4) rec.updated_mid = sim.updated_fraction().value_or(1.0);
  }
  rec.updated_end = sim.updated_fraction().value_or(1.0);
  const solver::FieldView f = sim.fields();
  for (const double* a : {f.ux, f.uy, f.vx, f.vy, f.div, f.curl}) rec.values.insert(rec.values.end(), a, a + f.n);
  return rec;
}

solver::HpmParameters with_active_region(solver::HpmParameters p, bool on) {
  p.active_region = on;
  return p;
}

}  // namespace

TEST(ActiveRegion, SkippingParticlesAtRestIsBitwiseIdenticalToUpdatingEverything) {
  // A lattice box (interior runs and surface particles with pair lists), a jittered block with
  // a notch (every particle irregular), small and finite strain, with and without the
  // artificial force, a sponge on one side, two sources (one starting late): the active
  // region must give the same bits as updating every particle, for 1 and 2 threads, with both
  // time schemes (the fourth-order step reaches four rings).
  struct Case {
    const char* name;
    particles::ParticleSet ps;
    solver::HpmParameters p;
  };
  std::vector<Case> cases;
  cases.push_back({"lattice, small strain, 0.5 E", lattice_box(200, 120, 1.0), params(0.5, false)});
  cases.push_back({"lattice, finite strain, E_hat 0", lattice_box(200, 120, 1.0), params(0.0, true)});
  cases.push_back({"jittered notch, small strain, 0.5 E",
                   hpmseis::testing::irregular_block(200, 120, 1.0, 0.25), params(0.5, false)});
  const int saved = omp_get_max_threads();
  for (const solver::TimeScheme scheme : {solver::TimeScheme::verlet, solver::TimeScheme::fourth_order})
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.name) + (scheme == solver::TimeScheme::verlet ? ", verlet" : ", fourth order"));
    const solver::HpmModel on(c.ps, {rock()}, with_active_region(c.p, true));
    const solver::HpmModel off(c.ps, {rock()}, with_active_region(c.p, false));
    solver::PointSource s1, s2;
    s1.position = {20.3, 30.6};
    s1.amplitude = 1e6;
    s1.wavelet = {solver::WaveletType::ricker, 400.0, 0.003};
    s2 = s1;
    s2.position = {150.2, 40.1};
    s2.direction = {0.0, 1.0};
    s2.wavelet.t0 = 0.006;  // starts (numerically) late: its region must grow from its particles
    solver::Sponge sponge;
    for (std::size_t i = 0; i < on.size(); ++i)
      if (on.ref_x[i] > 190.0) {
        sponge.node.push_back(static_cast<std::int32_t>(i));
        sponge.gamma.push_back(300.0 * (on.ref_x[i] - 190.0) / 10.0);
      }
    const RunRecord ref = record_run(off, {s1, s2}, sponge, 0.012, 1, nullptr, nullptr, scheme);
    const RunRecord one = record_run(on, {s1, s2}, sponge, 0.012, 1, nullptr, nullptr, scheme);
    const RunRecord two = record_run(on, {s1, s2}, sponge, 0.012, 2, nullptr, nullptr, scheme);
    ASSERT_EQ(ref.values.size(), one.values.size());
    EXPECT_EQ(0, std::memcmp(ref.values.data(), one.values.data(), ref.values.size() * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(ref.values.data(), two.values.data(), ref.values.size() * sizeof(double)));
    // The test must exercise the skipping: early in the run most particles are at rest.
    EXPECT_EQ(ref.updated_end, 1.0);
    // Its reach per unit time is 4 rings per sqrt(3) Verlet steps with the fourth-order scheme.
    EXPECT_LT(one.updated_mid, scheme == solver::TimeScheme::verlet ? 0.6 : 0.8)
        << "the active region skipped too little";
    std::printf("%s: updated at a quarter of the run %.3f\n",
                scheme == solver::TimeScheme::verlet ? "verlet" : "fourth order", one.updated_mid);
    EXPECT_LT(one.updated_end, 1.0);
    EXPECT_EQ(one.updated_end, two.updated_end);
  }
  omp_set_num_threads(saved);
}

TEST(ActiveRegion, InitialVelocitiesStartTheRegionWhereTheyAreNonzero) {
  const auto ps = lattice_box(90, 60, 1.0);
  const solver::HpmModel on(ps, {rock()}, with_active_region(params(0.5, false), true));
  const solver::HpmModel off(ps, {rock()}, with_active_region(params(0.5, false), false));
  std::vector<double> vx(on.size(), 0.0), vy(on.size(), 0.0);
  for (std::size_t i = 0; i < on.size(); ++i) {
    const double r2 = std::pow(on.ref_x[i] - 60.0, 2) + std::pow(on.ref_y[i] - 20.0, 2);
    if (r2 < 16.0) vy[i] = std::exp(-r2 / 4.0);  // a bump without any source
  }
  const RunRecord ref = record_run(off, {}, {}, 0.006, 2, &vx, &vy);
  const RunRecord act = record_run(on, {}, {}, 0.006, 2, &vx, &vy);
  ASSERT_EQ(ref.values.size(), act.values.size());
  EXPECT_EQ(0, std::memcmp(ref.values.data(), act.values.data(), ref.values.size() * sizeof(double)));
  EXPECT_LT(act.updated_mid, 0.6);
}

TEST(ActiveRegion, DistanceRuleSkipsMoreAndChangesResultsBelowAMillionthOfThePeak) {
  // hpm.active_region_margin: particles farther than vp_max t + margin from every source are
  // not updated. That drops the operator's tiny precursor ahead of the P front, so the results
  // are not bitwise those of a full update; with a margin of 20 h the receivers must agree to
  // 1e-6 of their peak while the rule skips more than the exact one. (The paper's Fig. 2 run:
  // 3e-6 at 5 h, 4e-7 at 10 h, 1e-8 at 20 h; docs/performance.md.)
  const auto ps = lattice_box(200, 120, 1.0);
  solver::HpmParameters p = with_active_region(params(0.5, false), true);
  const solver::HpmModel exact(ps, {rock()}, p);
  p.active_region_margin = 20.0;
  const solver::HpmModel distance(ps, {rock()}, p);
  const solver::HpmModel off(ps, {rock()}, with_active_region(params(0.5, false), false));
  solver::PointSource s;
  s.position = {40.3, 60.6};
  s.amplitude = 1e6;
  s.wavelet = {solver::WaveletType::ricker, 150.0, 0.008};  // 6 points per S wavelength
  const RunRecord ref = record_run(off, {s}, {}, 0.03, 2);
  const RunRecord ex = record_run(exact, {s}, {}, 0.03, 2);
  const RunRecord dist = record_run(distance, {s}, {}, 0.03, 2);
  ASSERT_EQ(ref.receivers.size(), dist.receivers.size());
  // Per receiver and component (8 series): the largest difference relative to the series' peak.
  double worst = 0.0;
  for (std::size_t c = 0; c < 8; ++c) {
    double peak = 0.0, diff = 0.0;
    for (std::size_t k = c; k < ref.receivers.size(); k += 8) {
      peak = std::max(peak, std::fabs(ref.receivers[k]));
      diff = std::max(diff, std::fabs(ref.receivers[k] - dist.receivers[k]));
    }
    ASSERT_GT(peak, 0.0);
    worst = std::max(worst, diff / peak);
  }
  std::printf("distance rule: largest receiver difference %.2e of the peak; updated %.3f "
              "(exact rule %.3f)\n", worst, dist.updated_end, ex.updated_end);
  EXPECT_LT(worst, 1e-6);
  EXPECT_NE(0, std::memcmp(ref.values.data(), dist.values.data(), ref.values.size() * sizeof(double)))
      << "the distance rule is expected to drop the precursor (else the test says nothing)";
  EXPECT_LT(dist.updated_end, ex.updated_end - 0.05) << "the distance rule should skip more";
}

// ---------------------------------------------------------------- moment sources, wavelets

TEST(MomentSource, NodalForcesHaveNoResultantTheTensorAsMomentAndAreCentredOnThePoint) {
  // grad N_k at x: zero sum (no net force), sum_k X_k grad N_k^T = I (first moment M), exact
  // gradients of linear fields everywhere (also on an irregular block, at its corners), and on
  // the lattice exact gradients of quadratic fields at x: the force system sits at x, not at the
  // nearest particle.
  auto check = [](const solver::HpmModel& m, Vec2 x, bool quadratic) {
    const solver::PointCoupling c = solver::couple_point(m, x, "test point", true);
    ASSERT_EQ(c.grad_x.size(), c.particles.size());
    double sx = 0, sy = 0, xx = 0, xy = 0, yx = 0, yy = 0, lx = 0, ly = 0, qx = 0, qy = 0;
    for (std::size_t q = 0; q < c.particles.size(); ++q) {
      const double X = m.ref_x[c.particles[q]], Y = m.ref_y[c.particles[q]];
      const double gx = c.grad_x[q], gy = c.grad_y[q];
      sx += gx;
      sy += gy;
      xx += gx * X;
      xy += gy * X;
      yx += gx * Y;
      yy += gy * Y;
      const double lin = 2.0 - 0.7 * X + 1.3 * Y;
      lx += gx * lin;
      ly += gy * lin;
      const double quad = (X - 1.1) * (X - 1.1) + (Y - 0.4) * (X + 2.0) - 0.3 * Y * Y;
      qx += gx * quad;
      qy += gy * quad;
    }
    EXPECT_NEAR(sx, 0.0, 1e-12);
    EXPECT_NEAR(sy, 0.0, 1e-12);
    EXPECT_NEAR(xx, 1.0, 1e-12);
    EXPECT_NEAR(xy, 0.0, 1e-12);
    EXPECT_NEAR(yx, 0.0, 1e-12);
    EXPECT_NEAR(yy, 1.0, 1e-12);
    EXPECT_NEAR(lx, -0.7, 1e-12);
    EXPECT_NEAR(ly, 1.3, 1e-12);
    if (quadratic) {
      EXPECT_NEAR(qx, 2.0 * (x.x - 1.1) + (x.y - 0.4), 1e-10) << x.x << ", " << x.y;
      EXPECT_NEAR(qy, (x.x + 2.0) - 0.6 * x.y, 1e-10) << x.x << ", " << x.y;
    }
  };
  const solver::HpmModel lattice(lattice_box(20, 20, 1.0), {rock()}, params(0.5));
  for (const Vec2 x : {Vec2{10.0, 10.0}, Vec2{9.7, 10.35}, Vec2{8.5, 11.5}, Vec2{12.2, 7.9}})
    check(lattice, x, true);
  const solver::HpmModel block(hpmseis::testing::irregular_block(14, 12, 1.0, 0.25), {rock()},
                               params(0.5));
  for (const Vec2 x : {Vec2{3.3, 4.1}, Vec2{0.2, 0.3}, Vec2{13.8, 11.7}, Vec2{7.0, 6.0}})
    check(block, x, false);
}

TEST(MomentSource, EnergyBalanceHoldsAndSeveralSourcesSuperpose) {
  // The work of a moment source is counted like a force's (H - H0 = W up to O(dt^2)); the
  // response to an explosion plus a force equals the sum of their responses (small strain).
  const auto ps = lattice_box(120, 100, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5, false));
  solver::PointSource moment;
  moment.type = solver::SourceType::moment;
  moment.position = {60.3, 50.2};
  moment.moment = {1e6, -4e5, 3e5};
  moment.wavelet = {solver::WaveletType::ricker, 150.0, 0.008};
  solver::PointSource force;
  force.position = {40.0, 30.6};
  force.direction = {0.6, 0.8};
  force.amplitude = 1e6;
  force.wavelet = {solver::WaveletType::gaussian_derivative, 120.0, 0.01};
  struct Keep : solver::Observer {
    void samples(double, const std::vector<solver::ReceiverSample>& v) override {
      vx.push_back(v[0].vx);
      vy.push_back(v[0].vy);
    }
    std::vector<double> vx, vy;
  };
  auto run = [&](std::vector<solver::PointSource> sources, std::optional<double> dt, Keep& k) {
    solver::TimeSettings ts;
    ts.duration = 0.03;
    ts.dt = dt;
    solver::HpmSimulation sim(m, sources, {{"R", {80.0, 70.0}}}, ts);
    const solver::RunResult r = sim.run(k);
    return std::pair{r.energy_balance_error, sim.time_step().dt};
  };
  Keep a, b, both, half;
  const auto [coarse, dt] = run({moment}, std::nullopt, a);
  const double fine = run({moment}, 0.5 * dt, half).first;
  std::printf("moment source: energy balance error %.3e at the default dt, %.3e at dt/2\n",
              coarse, fine);
  EXPECT_LT(coarse, 2e-2);
  EXPECT_GT(coarse / fine, 3.0);
  EXPECT_LT(coarse / fine, 5.0);
  run({force}, std::nullopt, b);
  run({moment, force}, std::nullopt, both);
  ASSERT_EQ(both.vx.size(), a.vx.size());
  double peak = 0, diff = 0;
  for (std::size_t k = 0; k < a.vx.size(); ++k) {
    peak = std::max({peak, std::fabs(a.vx[k] + b.vx[k]), std::fabs(a.vy[k] + b.vy[k])});
    diff = std::max({diff, std::fabs(both.vx[k] - a.vx[k] - b.vx[k]),
                     std::fabs(both.vy[k] - a.vy[k] - b.vy[k])});
  }
  EXPECT_GT(peak, 0.0);
  EXPECT_LT(diff, 1e-12 * peak);
}

TEST(Wavelet, AnalyticWaveletsPeakWhereTheirT0SaysAndFilesAreInterpolatedAndChecked) {
  using solver::Wavelet;
  using solver::WaveletType;
  const double f0 = 40.0, t0 = 0.03;
  const Wavelet ricker(WaveletType::ricker, f0, t0), gauss(WaveletType::gaussian, f0, t0),
      dgauss(WaveletType::gaussian_derivative, f0, t0);
  EXPECT_DOUBLE_EQ(ricker.value(t0), 1.0);
  EXPECT_DOUBLE_EQ(gauss.value(t0), 1.0);
  EXPECT_DOUBLE_EQ(dgauss.value(t0), 0.0);
  const double te = 1.0 / (std::sqrt(2.0) * M_PI * f0);
  EXPECT_NEAR(dgauss.value(t0 - te), 1.0, 1e-14);
  EXPECT_NEAR(dgauss.value(t0 + te), -1.0, 1e-14);
  EXPECT_LT(dgauss.value(t0 - 1.01 * te), 1.0);
  EXPECT_LT(dgauss.value(t0 - 0.99 * te), 1.0);
  // The derivative wavelet is d/dt of the Gaussian, scaled: compare with a central difference.
  const double d = 1e-7, scale = std::sqrt(2.0 * M_E) / (2.0 * M_PI * f0);
  for (double t : {0.01, 0.025, 0.033, 0.05})
    EXPECT_NEAR(dgauss.value(t), scale * (gauss.value(t + d) - gauss.value(t - d)) / (2 * d), 1e-7);
  EXPECT_NEAR(gauss.max_frequency(), 2.1 * f0, 1e-12);

  // A Ricker written to a file at 1e-4 s (50 samples per period of f0) and read back.
  std::string text = "# a Ricker\nt,s\n";
  for (int k = 0; k <= 600; ++k) text += strprintf("%.6f, %.17g\n", 1e-4 * k, ricker.value(1e-4 * k));
  const std::string path = hpmseis::testing::write_temp_file("wavelet", "ricker.csv", text);
  const auto w = solver::read_wavelet_file(path);
  ASSERT_EQ(w->t.size(), 601u);
  Wavelet sampled;
  sampled.type = WaveletType::sampled;
  sampled.samples = w;
  sampled.t0 = 0.002;  // a shift
  double err = 0;
  for (double t = 0.0; t < 0.065; t += 1.3e-5)
    err = std::max(err, std::fabs(sampled.value(t + 0.002) - ricker.value(t)));
  std::printf("sampled Ricker: max interpolation error %.2e; band edge %.1f Hz (f0 %g Hz)\n", err,
              w->max_frequency, f0);
  EXPECT_LT(err, 1e-4);
  EXPECT_EQ(sampled.value(-0.001), 0.0);
  EXPECT_EQ(sampled.value(0.07), 0.0);
  EXPECT_GT(w->max_frequency, 2.5 * f0);  // 1 % of the peak spectrum: about 2.8 f0
  EXPECT_LT(w->max_frequency, 3.1 * f0);

  auto error_of = [](const std::string& name, const std::string& body) {
    const std::string p = hpmseis::testing::write_temp_file("wavelet", name, body);
    try {
      solver::read_wavelet_file(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error_of("back.csv", "0 0\n0.1 1\n0.1 0.5\n0.2 0\n").find("back.csv:3: time 0.1 s is not after"), std::string::npos);
  EXPECT_NE(error_of("short.csv", "0 0\n0.1 1\n0.2 0\n").find("3 sample(s)"), std::string::npos);
  EXPECT_NE(error_of("abrupt.csv", "0 0\n0.1 1\n0.2 1\n0.3 0.5\n").find("ends at 0.3"), std::string::npos);
  EXPECT_NE(error_of("three.csv", "0 0 1\n").find("three.csv:1: expected two columns"), std::string::npos);
  EXPECT_NE(error_of("text.csv", "t s\n0 0\nx 1\n").find("text.csv:3: 'x 1' is not two numbers"), std::string::npos);
}

TEST(HpmModel, ArtificialForcePerMaterialOverridesTheSceneValue) {
  auto ps = lattice_box(20, 10, 1.0);
  for (std::size_t i = 0; i < ps.size(); ++i) ps.material[i] = ps.x[i] > 10.0 ? 1 : 0;
  const std::vector<solver::Material> mats = {rock(), {"soft", 2000.0, 1000.0, 2000.0}};
  auto with = [&](double global, std::vector<double> per) {
    solver::HpmParameters p = params(global, false);
    p.artificial_force_per_material = std::move(per);
    return solver::HpmModel(ps, mats, p);
  };
  const solver::HpmModel uniform = with(0.5, {}), same = with(0.0, {0.5, 0.5});
  const solver::HpmModel mixed = with(0.0, {0.0, 0.7}), reference = with(0.7, {});
  const solver::HpmModel none = with(0.5, {0.0, 0.0});
  EXPECT_TRUE(same.artificial_force_enabled());
  EXPECT_TRUE(mixed.artificial_force_enabled());
  EXPECT_FALSE(none.artificial_force_enabled()) << "all zero: the pass is skipped";
  EXPECT_FALSE(with(0.0, {}).artificial_force_enabled());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ASSERT_EQ(same.art_coeff[i], uniform.art_coeff[i]) << i;
    if (ps.material[i] == 0)
      ASSERT_EQ(mixed.art_coeff[i], 0.0) << i;
    else
      ASSERT_EQ(mixed.art_coeff[i], reference.art_coeff[i]) << i;
    ASSERT_EQ(none.art_coeff[i], 0.0) << i;
  }
  EXPECT_THROW(with(0.5, {0.5, -1.0}), InputError);
}
