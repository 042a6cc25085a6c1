// Full-space verification of HPM against the exact 2D solution, the paper's Fig. 2 setup:
// box 1000 m x 1000 m, vp 4000, vs 2310, rho 2700, x-force at the centre, Ricker 50 Hz,
// receiver at (+200, +200) m from the source; E_hat = 0.5 E; h = 1 m and 0.5 m.
// The window [0, 0.2] s holds P and S and ends before the first edge reflection (0.21 s).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/format.hpp"
#include "geometry/domain.hpp"
#include "particlizer/lattice_fill.hpp"
#include "postproc/green2d.hpp"
#include "postproc/misfit.hpp"
#include "solver/hpm/hpm_simulation.hpp"
#include "tests/support/measured.hpp"

using namespace hpmseis;

namespace {

const solver::Material kRock{"rock", 4000.0, 2310.0, 2700.0};
const Vec2 kSource{500.0, -500.0}, kReceiver{700.0, -300.0};
// A second receiver off the diagonal, where vx and vy mix P and S differently; its window
// ends before its first edge reflection (0.193 s).
const Vec2 kReceiver2{750.0, -400.0};
constexpr double kWindowEnd2 = 0.19;
constexpr double kF0 = 50.0, kT0 = 0.024, kAmplitude = 1e6, kWindowEnd = 0.2;

struct Trace {
  std::vector<double> t, vx, vy;
};
struct Traces {
  Trace r1, r2;
};

Traces run_hpm(double h, double e_hat, double* seconds,
               solver::Stabiliser stabiliser = solver::Stabiliser::kondo,
               solver::TimeScheme scheme = solver::TimeScheme::verlet) {
  const auto t0 = std::chrono::steady_clock::now();
  const geometry::Domain box = geometry::make_box({0.0, 1000.0, -1000.0, 0.0, {}});
  const particles::ParticleSet ps = particles::fill_lattice(box, {h, 0});
  solver::HpmParameters p;
  p.artificial_force_ratio = e_hat;
  p.stabiliser = stabiliser;
  const solver::HpmModel model(ps, {kRock}, p);
  solver::PointSource src;
  src.position = kSource;
  src.direction = {1.0, 0.0};
  src.amplitude = kAmplitude;
  src.wavelet = {solver::WaveletType::ricker, kF0, kT0};
  solver::TimeSettings ts;
  ts.duration = kWindowEnd;
  ts.scheme = scheme;
  solver::HpmSimulation sim(model, {src}, {{"R1", kReceiver}, {"R2", kReceiver2}}, ts);
  Traces tr;
  for (Trace* t : {&tr.r1, &tr.r2}) {
    t->t.push_back(0.0);
    t->vx.push_back(0.0);
    t->vy.push_back(0.0);
  }
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    const auto s = sim.sample_receivers();
    for (std::size_t r = 0; r < 2; ++r) {
      Trace& t = r == 0 ? tr.r1 : tr.r2;
      t.t.push_back(sim.time());
      t.vx.push_back(s[r].vx);
      t.vy.push_back(s[r].vy);
    }
  }
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("h = %.2f m: %zu particles, dt = %.4g s (Courant %.3f), %zu steps, %.1f s\n", h,
              model.size(), sim.time_step().dt, sim.time_step().courant,
              sim.time_step().n_steps, *seconds);
  return tr;
}

Trace exact_at(const std::vector<double>& times, Vec2 receiver) {
  const postproc::ExactSeismogram e = postproc::full_space_line_force(
      {kRock.vp, kRock.vs, kRock.rho}, {kSource, {1.0, 0.0}, kAmplitude, kF0, kT0}, receiver,
      times);
  return {times, e.vx, e.vy};
}

postproc::WaveformFit fit(const Trace& a, const Trace& b, bool vy, double t1, double t2) {
  return postproc::compare_waveforms({&a.t, vy ? &a.vy : &a.vx}, {&b.t, vy ? &b.vy : &b.vx}, t1,
                                     t2, 0.005);
}

}  // namespace

// Recorded in docs/verification.md (Full-space verification): relative L2 misfit of R1 and R2,
// vx and vy, at h = 1 m and 0.5 m; P and S time shifts of R1 at 1 m (s).
constexpr double kRecordedMisfit[2][2][2] = {{{0.0155, 0.0155}, {0.0308, 0.0133}},   // h = 1 m
                                             {{0.0038, 0.0038}, {0.0077, 0.0033}}};  // 0.5 m
constexpr double kRecordedShiftP = 0.009e-3, kRecordedShiftS = 0.003e-3;

TEST(FullSpaceVerification, PaperFig2SetupConvergesToTheExactSolution) {
  using hpmseis::testing::expect_as_measured;
  using hpmseis::testing::expect_at_most;
  double sec1 = 0, sec05 = 0;
  const Traces h1 = run_hpm(1.0, 0.5, &sec1);
  const Traces h05 = run_hpm(0.5, 0.5, &sec05);
  const Trace ex1 = exact_at(h1.r1.t, kReceiver), ex05 = exact_at(h05.r1.t, kReceiver);
  const Trace ex1b = exact_at(h1.r2.t, kReceiver2), ex05b = exact_at(h05.r2.t, kReceiver2);

  for (int receiver = 1; receiver <= 2; ++receiver) {
    const Trace& a1 = receiver == 1 ? h1.r1 : h1.r2;
    const Trace& a05 = receiver == 1 ? h05.r1 : h05.r2;
    const Trace& e1 = receiver == 1 ? ex1 : ex1b;
    const Trace& e05 = receiver == 1 ? ex05 : ex05b;
    const double end = receiver == 1 ? kWindowEnd : kWindowEnd2;
    for (bool vy : {false, true}) {
      const char* c = vy ? "vy" : "vx";
      const auto f1 = fit(a1, e1, vy, 0.0, end);
      const auto f05 = fit(a05, e05, vy, 0.0, end);
      const double order = std::log2(f1.relative_l2 / f05.relative_l2);
      std::printf("R%d %s: relative L2 misfit %.4f (h = 1 m), %.4f (h = 0.5 m), observed order "
                  "%.2f; amplitude ratio %.4f / %.4f\n",
                  receiver, c, f1.relative_l2, f05.relative_l2, order, f1.amplitude_ratio,
                  f05.amplitude_ratio);
      // A margin of 1.2 over the record (plus 0.05 % for its rounding), and second order.
      const std::string what = strprintf("R%d %s", receiver, c);
      expect_at_most("full-space misfit " + what + " h = 1 m", f1.relative_l2,
                     kRecordedMisfit[0][receiver - 1][vy], 1.2, 5e-4);
      expect_at_most("full-space misfit " + what + " h = 0.5 m", f05.relative_l2,
                     kRecordedMisfit[1][receiver - 1][vy], 1.2, 5e-4);
      expect_as_measured("full-space observed order " + what, order, 2.0, 0.05);
    }
  }

  // Arrival times: P and S pulses (windows of +-1/f0 about r/v + t0) shifted against the
  // exact ones as recorded (a margin of 1.5 plus 5 us for the record's rounding): a dispersion
  // regression of a few microseconds fails; the exact arrivals are checked in test_green2d.
  const double r = std::hypot(kReceiver.x - kSource.x, kReceiver.y - kSource.y);
  const double tp = r / kRock.vp + kT0, ts = r / kRock.vs + kT0;
  for (const auto& [name, tc] : {std::pair{"P", tp}, std::pair{"S", ts}}) {
    for (bool vy : {false, true}) {
      const auto f = fit(h1.r1, ex1, vy, tc - 1.0 / kF0, tc + 1.0 / kF0);
      std::printf("%s arrival (%s, h = 1 m): time shift against exact %+.4f ms\n", name,
                  vy ? "vy" : "vx", 1e3 * f.time_shift);
      expect_at_most(std::string("full-space |time shift| ") + name + (vy ? " vy" : " vx"),
                     std::fabs(f.time_shift), name[0] == 'P' ? kRecordedShiftP : kRecordedShiftS,
                     1.5, 5e-6);
    }
  }
}

// The default operator and time scheme (the dispersion-free stabiliser, scenes get it unless
// they ask for "kondo", with the fourth-order time scheme that time.scheme = "auto" gives it):
// the same set-up and receivers. Recorded in docs/verification.md: misfits of R1 and R2, vx and
// vy, at h = 1 m and 0.5 m, with the fourth-order scheme (0.024-0.071 % and 0.0026-0.0046 %,
// observed order 3.25-3.94) and with Verlet at 1 m (0.65-1.07 %). The operator's spatial error
// is fourth order, so with Verlet what is left is Verlet's time error (second order); with
// the fourth-order scheme the misfit converges at fourth order.
constexpr double kRecordedMisfitDf[2][2][2] = {{{0.00071, 0.00071}, {0.00024, 0.00050}},   // h = 1 m
                                               {{4.6e-5, 4.6e-5}, {2.6e-5, 3.3e-5}}};  // 0.5 m
constexpr double kRecordedOrderDf[2][2] = {{3.94, 3.94}, {3.25, 3.91}};  // R1, R2 x vx, vy
constexpr double kRecordedMisfitDfVerlet[2][2][2] = {{{0.0107, 0.0107}, {0.0065, 0.0095}},   // h = 1 m
                                                     {{0.0026, 0.0026}, {0.0016, 0.0024}}};  // 0.5 m

TEST(FullSpaceVerification, DispersionFreeStabiliserAgainstTheExactSolution) {
  using hpmseis::testing::expect_as_measured;
  using hpmseis::testing::expect_at_most;
  double sec1 = 0, sec05 = 0, sec_v = 0;
  const solver::Stabiliser df = solver::Stabiliser::dispersion_free;
  const solver::TimeScheme fourth = solver::TimeScheme::fourth_order;
  const Traces h1 = run_hpm(1.0, 0.0, &sec1, df, fourth);
  const Traces h05 = run_hpm(0.5, 0.0, &sec05, df, fourth);
  const Traces v1 = run_hpm(1.0, 0.0, &sec_v, df, solver::TimeScheme::verlet);
  for (int receiver = 1; receiver <= 2; ++receiver) {
    const Vec2 at = receiver == 1 ? kReceiver : kReceiver2;
    const double end = receiver == 1 ? kWindowEnd : kWindowEnd2;
    const Trace& a1 = receiver == 1 ? h1.r1 : h1.r2;
    const Trace& a05 = receiver == 1 ? h05.r1 : h05.r2;
    const Trace& av = receiver == 1 ? v1.r1 : v1.r2;
    const Trace e1 = exact_at(a1.t, at), e05 = exact_at(a05.t, at), ev = exact_at(av.t, at);
    for (bool vy : {false, true}) {
      const auto f1 = fit(a1, e1, vy, 0.0, end);
      const auto f05 = fit(a05, e05, vy, 0.0, end);
      const auto fv = fit(av, ev, vy, 0.0, end);
      const std::string what = strprintf("R%d %s", receiver, vy ? "vy" : "vx");
      std::printf("dispersion-free, fourth order %s: misfit %.4f (h = 1 m), %.4f (0.5 m), order "
                  "%.2f; Verlet at 1 m %.4f\n",
                  what.c_str(), f1.relative_l2, f05.relative_l2,
                  std::log2(f1.relative_l2 / f05.relative_l2), fv.relative_l2);
      expect_at_most("full-space defaults misfit " + what + " h = 1 m", f1.relative_l2,
                     kRecordedMisfitDf[0][receiver - 1][vy], 1.2, 5e-5);
      expect_at_most("full-space defaults misfit " + what + " h = 0.5 m", f05.relative_l2,
                     kRecordedMisfitDf[1][receiver - 1][vy], 1.2, 1e-5);
      expect_as_measured("full-space defaults observed order " + what,
                         std::log2(f1.relative_l2 / f05.relative_l2), kRecordedOrderDf[receiver - 1][vy], 0.08);
      // With Verlet (the former default) as recorded; the fourth-order scheme is better, and
      // both are better than the paper's operator (kRecordedMisfit).
      expect_at_most("full-space dispersion-free, Verlet, misfit " + what + " h = 1 m", fv.relative_l2,
                     kRecordedMisfitDfVerlet[0][receiver - 1][vy], 1.2, 5e-4);
      EXPECT_LT(f1.relative_l2, 0.5 * fv.relative_l2) << what;
      EXPECT_LT(fv.relative_l2, kRecordedMisfit[0][receiver - 1][vy]) << what;
      EXPECT_LT(f05.relative_l2, kRecordedMisfit[1][receiver - 1][vy]) << what;
    }
  }
}

// Why time.scheme = "auto" keeps Verlet with Kondo's stabiliser: its spatial error makes the
// waves slow, Verlet's time error makes them fast, and removing the time error (the
// fourth-order scheme) leaves the larger spatial one. h = 1 m, E_hat = 0.5 E.
TEST(FullSpaceVerification, KondoIsMoreAccurateWithVerletThanWithTheFourthOrderScheme) {
  using hpmseis::testing::expect_as_measured;
  double sec = 0;
  const solver::Stabiliser kondo = solver::Stabiliser::kondo;
  const Traces v = run_hpm(1.0, 0.5, &sec, kondo, solver::TimeScheme::verlet);
  const Traces f = run_hpm(1.0, 0.5, &sec, kondo, solver::TimeScheme::fourth_order);
  const double recorded[2][2][2] = {{{0.0155, 0.0155}, {0.0308, 0.0133}},   // Verlet: R1, R2 x vx, vy
                                    {{0.0299, 0.0299}, {0.0423, 0.0264}}};  // fourth order
  for (int receiver = 1; receiver <= 2; ++receiver) {
    const Vec2 at = receiver == 1 ? kReceiver : kReceiver2;
    const double end = receiver == 1 ? kWindowEnd : kWindowEnd2;
    const Trace& av = receiver == 1 ? v.r1 : v.r2;
    const Trace& af = receiver == 1 ? f.r1 : f.r2;
    const Trace ev = exact_at(av.t, at), ef = exact_at(af.t, at);
    for (bool vy : {false, true}) {
      const double mv = fit(av, ev, vy, 0.0, end).relative_l2, mf = fit(af, ef, vy, 0.0, end).relative_l2;
      const std::string what = strprintf("R%d %s", receiver, vy ? "vy" : "vx");
      std::printf("Kondo %s: misfit with Verlet %.4f, with the fourth-order scheme %.4f\n",
                  what.c_str(), mv, mf);
      expect_as_measured("full-space Kondo, Verlet, misfit " + what, mv, recorded[0][receiver - 1][vy], 0.1);
      expect_as_measured("full-space Kondo, fourth order, misfit " + what, mf, recorded[1][receiver - 1][vy], 0.1);
      EXPECT_GT(mf, 1.2 * mv) << what;
    }
  }
}
