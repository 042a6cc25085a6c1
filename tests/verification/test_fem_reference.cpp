// The Q4 finite-element reference against the exact solutions, on structured meshes from
// tests/support/quad_grid.hpp:
//  (a) full space, the HPM verification setup (test_fullspace.cpp): box [0, 1000] x [-1000, 0],
//      x-force 1e6 N/m at (500, -500), Ricker 50 Hz, t0 0.024 s, receivers R1 (700, -300) on
//      [0, 0.2] s and R2 (750, -400) on [0, 0.19] s (before the first edge reflections), at
//      h = 1 m and 0.5 m: relative L2 misfit of vx and vy and the observed order;
//  (b) Lamb's problem, the HPM scene (test_lamb.cpp): box [0, 760] x [-400, 0] with a free top,
//      vertical force (0, -1) 1e6 N/m on the surface node (230, 0), surface receivers at
//      x = 380 and 530, misfit of vx and vy in the Rayleigh window x / c_R + t0 +- 1.5 / f0.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "postproc/green2d.hpp"
#include "postproc/lamb2d.hpp"
#include "postproc/misfit.hpp"
#include "solver/fem/fem_model.hpp"
#include "solver/fem/fem_simulation.hpp"
#include "tests/support/quad_grid.hpp"

using namespace hpmseis;

namespace {

const solver::Material kRock{"rock", 4000.0, 2310.0, 2700.0};
constexpr double kF0 = 50.0, kT0 = 0.024, kAmplitude = 1e6;

struct Trace {
  std::vector<double> t, vx, vy;
};

struct FemRun {
  std::vector<Trace> traces;  ///< one per receiver
  double seconds = 0.0;       ///< set-up and time loop
  double seconds_loop = 0.0;  ///< time loop only
  double dt = 0.0, courant = 0.0, element_steps = 0.0;
  std::size_t n_elements = 0, n_steps = 0;
};

FemRun run_fem(const mesher::QuadMesh& mesh, const solver::PointSource& src,
            const std::vector<solver::Receiver>& receivers, double duration) {
  const auto t0 = std::chrono::steady_clock::now();
  const solver::fem::FemModel model(mesh, {kRock});
  solver::TimeSettings ts;
  ts.duration = duration;
  solver::fem::FemSimulation sim(model, {src}, receivers, ts);
  FemRun run;
  run.traces.resize(receivers.size());
  for (Trace& t : run.traces) {
    t.t.push_back(0.0);
    t.vx.push_back(0.0);
    t.vy.push_back(0.0);
  }
  const auto t_loop = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    const auto s = sim.sample_receivers();
    for (std::size_t r = 0; r < s.size(); ++r) {
      run.traces[r].t.push_back(sim.time());
      run.traces[r].vx.push_back(s[r].vx);
      run.traces[r].vy.push_back(s[r].vy);
    }
  }
  const auto t_end = std::chrono::steady_clock::now();
  run.seconds = std::chrono::duration<double>(t_end - t0).count();
  run.seconds_loop = std::chrono::duration<double>(t_end - t_loop).count();
  run.dt = sim.time_step().dt;
  run.courant = sim.time_step().courant;
  run.n_elements = model.n_elements();
  run.n_steps = sim.time_step().n_steps;
  run.element_steps = static_cast<double>(run.n_elements) * static_cast<double>(run.n_steps);
  std::printf("  %zu elements (%zu stored matrices), %zu steps of dt = %.4g s (Courant %.3f, "
              "limit %.4g s), %.1f s (loop %.1f s: %.3g element-steps/s)\n",
              run.n_elements, model.matrices.size() / 64, run.n_steps, run.dt, run.courant,
              sim.time_step().stability.dt_limit, run.seconds, run.seconds_loop,
              run.element_steps / run.seconds_loop);
  std::fflush(stdout);
  return run;
}

double misfit(const Trace& a, const postproc::ExactSeismogram& e, bool vy, double t1, double t2) {
  return postproc::compare_waveforms({&a.t, vy ? &a.vy : &a.vx}, {&e.t, vy ? &e.vy : &e.vx}, t1,
                                     t2, 0.005)
      .relative_l2;
}

}  // namespace

TEST(FemReference, FullSpaceConvergesAtSecondOrderToTheExactSolution) {
  const Vec2 source{500.0, -500.0};
  const std::vector<solver::Receiver> receivers = {{"R1", {700.0, -300.0}},
                                                   {"R2", {750.0, -400.0}}};
  const double window_end[2] = {0.2, 0.19};
  solver::PointSource src;
  src.position = source;
  src.direction = {1.0, 0.0};
  src.amplitude = kAmplitude;
  src.wavelet = {solver::WaveletType::ricker, kF0, kT0};

  // Q4 with lumped mass converges at second order but from a larger error than HPM: 6.4 % at
  // h = 1 m (HPM 2.15 %), so the 2 % needs h = 0.5 m (4e6 elements x 2310 steps, about
  // 2 minutes on 2 cores).
  const std::vector<double> hs = {1.0, 0.5};
  const std::size_t nh = hs.size();
  std::vector<FemRun> runs(nh);
  std::vector<std::array<std::array<double, 2>, 2>> m(nh);  // [h][receiver][vx, vy]
  for (std::size_t k = 0; k < nh; ++k) {
    const double h = hs[k];
    const int n = static_cast<int>(std::lround(1000.0 / h));
    std::printf("full space, h = %g m:\n", h);
    runs[k] = run_fem(hpmseis::testing::quad_grid(n, n, h, 0.0, -1000.0), src, receivers, 0.2);
    for (std::size_t r = 0; r < 2; ++r) {
      const postproc::ExactSeismogram e = postproc::full_space_line_force(
          {kRock.vp, kRock.vs, kRock.rho}, {source, {1.0, 0.0}, kAmplitude, kF0, kT0},
          receivers[r].position, runs[k].traces[r].t);
      for (std::size_t c = 0; c < 2; ++c)
        m[k][r][c] = misfit(runs[k].traces[r], e, c == 1, 0.0, window_end[r]);
    }
  }
  std::printf("\nFEM Q4 full space: relative L2 misfit against the exact solution "
              "(order: log2 of the misfit ratio to the next coarser h)\n");
  std::printf("   h (m)  R1 vx   order  R1 vy   order  R2 vx   order  R2 vy   order  wall (s)  "
              "dt (s)      Courant  element-steps/s\n");
  for (std::size_t k = 0; k < nh; ++k) {
    std::printf("   %-5g", hs[k]);
    for (std::size_t r = 0; r < 2; ++r)
      for (std::size_t c = 0; c < 2; ++c) {
        if (k == 0)
          std::printf("  %.4f   -  ", m[k][r][c]);
        else
          std::printf("  %.4f  %.2f ", m[k][r][c], std::log2(m[k - 1][r][c] / m[k][r][c]));
      }
    std::printf("  %7.1f  %.4e  %.3f    %.3g\n", runs[k].seconds, runs[k].dt, runs[k].courant,
                runs[k].element_steps / runs[k].seconds_loop);
  }
  for (std::size_t k = 1; k < nh; ++k)
    for (std::size_t r = 0; r < 2; ++r)
      for (std::size_t c = 0; c < 2; ++c) {
        const double order = std::log2(m[k - 1][r][c] / m[k][r][c]);
        const char* what = c ? " vy" : " vx";
        EXPECT_GE(order, 1.8) << "R" << r + 1 << what << " h " << hs[k];
        EXPECT_LE(order, 2.3) << "R" << r + 1 << what << " h " << hs[k];
        // The issue's bound at the finer h (measured 1.58 % at worst).
        EXPECT_LE(m[k][r][c], 0.02) << "R" << r + 1 << what << " at h = " << hs[k] << " m";
      }
}

TEST(FemReference, LambRayleighWaveMatchesTheExactSolution) {
  constexpr double kX0 = 230.0;
  const double offsets[2] = {150.0, 300.0};
  const std::vector<solver::Receiver> receivers = {{"R150", {kX0 + offsets[0], 0.0}},
                                                   {"R300", {kX0 + offsets[1], 0.0}}};
  solver::PointSource src;
  src.position = {kX0, 0.0};
  src.direction = {0.0, -1.0};
  src.amplitude = kAmplitude;
  src.wavelet = {solver::WaveletType::ricker, kF0, kT0};
  const double c_r = postproc::rayleigh_speed(kRock.vp, kRock.vs);
  // 7.1 % at 300 m with h = 1 m; h = 0.5 m (1.2e6 elements) reaches the 5 %.
  const double hs[2] = {1.0, 0.5};
  double mis[2][2][2];  // [h][receiver][vx, vy]
  for (int k = 0; k < 2; ++k) {
    const double h = hs[k];
    std::printf("Lamb, h = %g m:\n", h);
    const FemRun run = run_fem(hpmseis::testing::quad_grid(static_cast<int>(std::lround(760 / h)),
                                                           static_cast<int>(std::lround(400 / h)),
                                                           h, 0.0, -400.0),
                               src, receivers, 0.2);
    for (std::size_t r = 0; r < 2; ++r) {
      const postproc::ExactSeismogram e = postproc::lamb_line_force(
          {kRock.vp, kRock.vs, kRock.rho, 0.0}, {kX0, 0.0, {0.0, -1.0}, kAmplitude, kF0, kT0},
          kX0 + offsets[r], run.traces[r].t);
      // The Rayleigh window of test_lamb.cpp: x / c_R + t0 +- 1.5 / f0.
      const double tr = offsets[r] / c_r + kT0;
      const double t1 = tr - 1.5 / kF0, t2 = tr + 1.5 / kF0;
      mis[k][r][0] = misfit(run.traces[r], e, false, t1, t2);
      mis[k][r][1] = misfit(run.traces[r], e, true, t1, t2);
      std::printf("FEM Q4 Lamb h = %g m, %3.0f m: Rayleigh window [%.4f, %.4f] s misfit vx %.5f "
                  "vy %.5f (wall %.1f s)\n",
                  h, offsets[r], t1, t2, mis[k][r][0], mis[k][r][1], run.seconds);
    }
  }
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t c = 0; c < 2; ++c) {
      const double order = std::log2(mis[0][r][c] / mis[1][r][c]);
      const char* what = c ? " vy" : " vx";
      std::printf("FEM Q4 Lamb %3.0f m%s: order %.2f\n", offsets[r], what, order);
      EXPECT_LE(mis[1][r][c], 0.05) << "offset " << offsets[r] << what << " h = 0.5 m";
      EXPECT_GE(order, 1.8) << "offset " << offsets[r] << what;
      EXPECT_LE(order, 2.3) << "offset " << offsets[r] << what;
    }
}
