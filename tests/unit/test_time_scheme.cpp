// The fourth-order time scheme of HPM (TimeScheme::fourth_order, the modified-equation step)
// against Stormer-Verlet on the same particle set: convergence order in dt of the receivers'
// u, v and a and of the final field, the stability limit sqrt(12) / omega_max, the energy
// without secular drift, and the set-ups it refuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "solver/hpm/hpm_simulation.hpp"
#include "solver/hpm/stability.hpp"
#include "tests/support/broadband.hpp"
#include "tests/support/particle_sets.hpp"

using namespace hpmseis;
using hpmseis::testing::lattice_box;
using hpmseis::testing::rock;
using solver::TimeScheme;

namespace {

/// Receiver samples (vx, vy, ux, uy, ax, ay of two receivers) at every multiple of `stride`
/// steps, then the final u field.
struct Record {
  std::vector<double> samples[6];
  std::vector<double> ux, uy;
};

Record run(const solver::HpmModel& m, TimeScheme scheme, double dt, std::size_t stride,
           double duration, bool initial_state = false) {
  solver::PointSource s;
  s.position = {20.3, 20.6};
  s.direction = {0.6, 0.8};
  s.amplitude = 1e6;
  s.wavelet = {solver::WaveletType::ricker, 200.0, 0.006};
  solver::TimeSettings ts;
  ts.duration = duration;
  ts.dt = dt;
  ts.scheme = scheme;
  std::vector<solver::Receiver> rec = {{"A", {45.3, 28.7}, solver::kReceiverAcceleration},
                                       {"B", {30.0, 35.2}, solver::kReceiverAcceleration}};
  solver::HpmSimulation sim(m, initial_state ? std::vector<solver::PointSource>{}
                                           : std::vector<solver::PointSource>{s},
                            rec, ts);
  if (initial_state) {  // a smooth bump of velocity and displacement, no source
    std::vector<double> ux(m.size()), uy(m.size()), vx(m.size()), vy(m.size());
    for (std::size_t i = 0; i < m.size(); ++i) {
      const double dx = m.ref_x[i] - 25.0, dy = m.ref_y[i] - 22.0;
      const double g = std::exp(-(dx * dx + dy * dy) / 30.0);
      vx[i] = g * (0.8 + 0.01 * dy);
      vy[i] = -0.5 * g;
      ux[i] = 1e-4 * g * dx;
      uy[i] = 2e-4 * g;
    }
    sim.set_initial_state(ux, uy, vx, vy);
  }
  Record out;
  for (std::size_t k = 1; k <= sim.time_step().n_steps; ++k) {
    sim.step();
    if (k % stride) continue;
    for (const solver::ReceiverSample& r : sim.sample_receivers()) {
      const double q[6] = {r.vx, r.vy, r.ux, r.uy, r.ax, r.ay};
      for (int c = 0; c < 6; ++c) out.samples[c].push_back(q[c]);
    }
  }
  const solver::FieldView f = sim.fields();
  out.ux.assign(f.ux, f.ux + f.n);
  out.uy.assign(f.uy, f.uy + f.n);
  return out;
}

/// max |a - ref| / max |ref| of one quantity.
double error(const std::vector<double>& a, const std::vector<double>& ref) {
  double e = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    e = std::max(e, std::fabs(a[k] - ref[k]));
    peak = std::max(peak, std::fabs(ref[k]));
  }
  return e / peak;
}

/// Largest |H - H0| / H0 of a free vibration with broadband velocities, at dt = share x the
/// scheme's own limit, every 20 steps; also the mean of (H - H0) / H0 early and late.
struct Drift {
  double max_abs = 0.0, early = 0.0, late = 0.0;
};
Drift free_vibration(const solver::HpmModel& m, TimeScheme scheme, double share, std::size_t steps) {
  const solver::StabilityEstimate est = solver::estimate_stability(m);
  solver::TimeSettings ts;
  ts.scheme = scheme;
  ts.dt = share * est.dt_limit * 0.5 * solver::stable_omega_dt(scheme);
  ts.duration = *ts.dt * static_cast<double>(steps);
  ts.allow_unstable = share > 0.95;  // a user dt that close to the limit is refused otherwise
  solver::HpmSimulation sim(m, {}, {}, ts);
  std::vector<double> vx, vy;
  hpmseis::testing::broadband_velocity(m, vx, vy, 3);
  sim.set_initial_velocity(vx, vy);
  const double h0 = sim.energy().total();
  Drift d;
  std::vector<double> rel;
  for (std::size_t k = 1; k <= steps; ++k) {
    sim.step();
    if (k % 20) continue;
    const double r = (sim.energy().total() - h0) / h0;
    rel.push_back(r);
    d.max_abs = std::max(d.max_abs, std::isfinite(r) ? std::fabs(r) : INFINITY);
    if (!std::isfinite(r) || std::fabs(r) > 1e3) return d;
  }
  auto mean = [&](double a, double b) {
    const auto i0 = static_cast<std::size_t>(a * rel.size()), i1 = static_cast<std::size_t>(b * rel.size());
    double s = 0.0;
    for (std::size_t i = i0; i < i1; ++i) s += rel[i];
    return s / static_cast<double>(i1 - i0);
  };
  d.early = mean(0.1, 0.3);
  d.late = mean(0.8, 1.0);
  return d;
}

}  // namespace

TEST(TimeScheme, FourthOrderConvergesAtFourthOrderInDtVerletAtSecond) {
  // The same particle set and source at dt0, dt0/2, dt0/4 against the fourth-order run at
  // dt0/16, compared at the multiples of dt0: the error ratio per halving is 2^4 = 16 for every
  // quantity the receivers give (u, v and a: v and a carry their own fourth-order corrections)
  // and for the final field; Verlet's is 4. A scheme without the source's g'' term, without
  // the receivers' velocity correction or with a wrong dt^2/12 factor drops to order 2.
  const auto ps = lattice_box(60, 50, 1.0);
  const solver::HpmModel m(ps, {rock()}, {});
  const double verlet_limit = solver::estimate_stability(m).dt_limit;
  const double dt0 = 0.4 * verlet_limit, duration = 80 * dt0;
  const Record ref = run(m, TimeScheme::fourth_order, dt0 / 16, 16, duration);
  const char* names[6] = {"vx", "vy", "ux", "uy", "ax", "ay"};
  for (TimeScheme scheme : {TimeScheme::fourth_order, TimeScheme::verlet}) {
    const bool fourth = scheme == TimeScheme::fourth_order;
    double e[3][7];
    for (int level = 0; level < 3; ++level) {
      const std::size_t stride = std::size_t{1} << level;
      const Record r = run(m, scheme, dt0 / static_cast<double>(stride), stride, duration);
      for (int c = 0; c < 6; ++c) e[level][c] = error(r.samples[c], ref.samples[c]);
      std::vector<double> field = r.ux, field_ref = ref.ux;
      field.insert(field.end(), r.uy.begin(), r.uy.end());
      field_ref.insert(field_ref.end(), ref.uy.begin(), ref.uy.end());
      e[level][6] = error(field, field_ref);
    }
    for (int c = 0; c < 7; ++c) {
      const double order1 = std::log2(e[0][c] / e[1][c]), order2 = std::log2(e[1][c] / e[2][c]);
      std::printf("%s %s: errors %.3e %.3e %.3e, orders %.2f %.2f\n",
                  fourth ? "fourth_order" : "verlet", c < 6 ? names[c] : "u field", e[0][c],
                  e[1][c], e[2][c], order1, order2);
      // Measured: fourth order 3.90-4.59 over the first halving, 3.67-4.04 over the second;
      // Verlet 2.00-2.02.
      const char* what = c < 6 ? names[c] : "u field";
      if (fourth) {
        EXPECT_GT(order1, 3.8) << what;
        EXPECT_GT(order2, 3.55) << what;
        EXPECT_LT(order2, 4.3) << what;
      } else {
        EXPECT_GT(order2, 1.9) << what;
        EXPECT_LT(order2, 2.1) << what;
      }
    }
    if (fourth) {
      EXPECT_LT(e[0][6], 2e-5) << "fourth order at 0.4 of Verlet's limit (measured 1.32e-5)";
    } else {
      EXPECT_GT(e[0][6], 5e-3) << "Verlet at 0.4 of its limit (measured 6.2e-3)";
    }
  }
}

TEST(TimeScheme, AnInitialWavefieldStartsAtFourthOrder) {
  // From u^0, v^0 (no source) the kick's velocity must start as u' + (dt^2 / 6) u''': without
  // that term the orders drop to 2.
  const auto ps = lattice_box(60, 50, 1.0);
  const solver::HpmModel m(ps, {rock()}, {});
  const double dt0 = 0.4 * solver::estimate_stability(m).dt_limit, duration = 60 * dt0;
  const Record ref = run(m, TimeScheme::fourth_order, dt0 / 16, 16, duration, true);
  double e[3][3];
  for (int level = 0; level < 3; ++level) {
    const std::size_t stride = std::size_t{1} << level;
    const Record r =
        run(m, TimeScheme::fourth_order, dt0 / static_cast<double>(stride), stride, duration, true);
    e[level][0] = error(r.samples[0], ref.samples[0]);
    e[level][1] = error(r.samples[2], ref.samples[2]);
    e[level][2] = error(r.ux, ref.ux);
  }
  const char* names[3] = {"vx", "ux", "u field"};
  for (int c = 0; c < 3; ++c) {
    const double order1 = std::log2(e[0][c] / e[1][c]), order2 = std::log2(e[1][c] / e[2][c]);
    std::printf("initial wavefield %s: errors %.3e %.3e %.3e, orders %.2f %.2f\n", names[c],
                e[0][c], e[1][c], e[2][c], order1, order2);
    // Measured 3.84-4.01 (without the start's term 2.01-2.07).
    EXPECT_GT(order1, 3.7) << names[c];
    EXPECT_GT(order2, 3.7) << names[c];
  }
}

TEST(TimeScheme, StableUpToSqrt12OverOmegaMaxWithoutEnergyDrift) {
  // The limit is measured, not assumed: broadband free vibration stays bounded at 0.99 of
  // sqrt(12) / omega_max and blows up at 1.02 of it; the default dt is sqrt(3) x Verlet's.
  const auto ps = lattice_box(40, 40, 1.0);
  const solver::HpmModel m(ps, {rock()}, {});
  const Drift below = free_vibration(m, TimeScheme::fourth_order, 0.99, 4000);
  const Drift above = free_vibration(m, TimeScheme::fourth_order, 1.02, 4000);
  std::printf("fourth order at 0.99 x sqrt(12)/omega_max: max |dH/H0| %.2e; at 1.02 x: %.2e\n",
              below.max_abs, above.max_abs);
  EXPECT_LT(below.max_abs, 0.06);  // measured 4.0e-2
  EXPECT_GT(above.max_abs, 10.0);

  solver::TimeSettings ts;
  ts.duration = 0.01;
  const solver::HpmSimulation verlet(m, {}, {}, ts);
  ts.scheme = TimeScheme::fourth_order;
  const solver::HpmSimulation fourth(m, {}, {}, ts);
  EXPECT_NEAR(fourth.time_step().stability.dt_limit / verlet.time_step().stability.dt_limit,
              std::sqrt(3.0), 1e-12);
  EXPECT_NE(fourth.time_step().stability.method.find("sqrt(12)"), std::string::npos);

  // At the default share (0.8 of the limit) the energy has no secular drift over 10000 steps
  // and stays within the measured bound (the reported H is the physical one, not the scheme's
  // shadow energy, so it wanders at O(dt^2)).
  const Drift d = free_vibration(m, TimeScheme::fourth_order, 0.8, 10000);
  std::printf("fourth order at 0.8 x: max |dH/H0| %.2e, mean early %.2e late %.2e\n", d.max_abs,
              d.early, d.late);
  EXPECT_LT(d.max_abs, 0.035);  // measured 2.7e-2
  EXPECT_LT(std::fabs(d.late - d.early), 0.1 * d.max_abs);
}

TEST(TimeScheme, FourthOrderRefusesTheCpml) {
  const auto ps = lattice_box(40, 40, 1.0);
  const solver::HpmModel m(ps, {rock()}, {});
  solver::TimeSettings ts;
  ts.duration = 0.01;
  ts.scheme = TimeScheme::fourth_order;
  solver::HpmPmlProfile pml;
  pml.left = true;
  pml.width = 8.0;
  pml.xmin = 0.0;
  pml.xmax = 40.0;
  pml.ymin = 0.0;
  pml.ymax = 40.0;
  ASSERT_TRUE(pml.enabled());
  try {
    solver::HpmSimulation sim(m, {}, {}, ts, {}, pml);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("C-PML"), std::string::npos) << e.what();
  }
}
