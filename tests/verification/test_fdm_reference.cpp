// The staggered-grid FDM reference against exact solutions:
//  (a) full space, exactly the HPM verification setup (tests/verification/test_fullspace.cpp):
//      box [0, 1000] x [-1000, 0] m, vp 4000, vs 2310, rho 2700, x-force 1e6 N/m at
//      (500, -500), Ricker 50 Hz, t0 0.024 s; R1 (700, -300) on [0, 0.2] s and R2 (750, -400)
//      on [0, 0.19] s (before the first edge reflections); relative L2 misfit of vx and vy
//      against postproc::full_space_line_force; observed orders of O2 and O4;
//  (b) Lamb's problem (the scene of tests/verification/test_lamb.cpp): box [0, 760] x
//      [-400, 0] m, vertical force (0, -1) 1e6 N/m at x = 230 m on the free top, receivers on
//      the surface at x = 380 and 530 m, misfit of vx and vy in the Rayleigh window
//      x / c_R + t0 +- 1.5 / f0 against postproc::lamb_line_force (depth 0).
// On the staggered grid the surface force acts on the vy nodes h/2 and 3h/2 below the surface
// with weights 1.5 and -0.5 (linear extrapolation to y = 0, the adjoint of the receivers'
// extrapolation): its resultant is F and its point of action is on the surface; the surface
// receivers read vx on the boundary line and vy extrapolated the same way.
#include <gtest/gtest.h>


#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "postproc/green2d.hpp"
#include "postproc/lamb2d.hpp"
#include "postproc/misfit.hpp"
#include "solver/fdm/fdm_simulation.hpp"

using namespace hpmseis;
using solver::fdm::FdmModel;
using solver::fdm::FdmSimulation;
using solver::fdm::Order;

namespace {

const solver::Material kRock{"rock", 4000.0, 2310.0, 2700.0};
constexpr double kF0 = 50.0, kT0 = 0.024, kAmplitude = 1e6;

struct Trace {
  std::vector<double> t, vx, vy;
};

struct FdmRun {
  std::vector<Trace> traces;
  double seconds = 0.0, dt = 0.0, courant = 0.0;
  std::size_t steps = 0, nodes = 0;
};

FdmRun run_fdm(double x0, double x1, double y0, double y1, double h, Order order, double safety,
            const solver::PointSource& src, const std::vector<solver::Receiver>& rec,
            double duration) {
  const auto start = std::chrono::steady_clock::now();
  FdmModel m;
  m.grid = {x0, y0, h, static_cast<int>(std::lround((x1 - x0) / h)),
            static_cast<int>(std::lround((y1 - y0) / h))};
  m.order = order;
  m.materials = {kRock};
  m.material.assign(static_cast<std::size_t>(m.grid.nx + 1) *
                        static_cast<std::size_t>(m.grid.ny + 1),
                    0);
  solver::TimeSettings ts;
  ts.duration = duration;
  ts.safety = safety;
  FdmSimulation sim(m, {src}, rec, ts);
  FdmRun r;
  r.traces.resize(rec.size());
  for (Trace& t : r.traces) {
    t.t.push_back(0.0);
    t.vx.push_back(0.0);
    t.vy.push_back(0.0);
  }
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    const auto s = sim.sample_receivers();
    for (std::size_t i = 0; i < rec.size(); ++i) {
      r.traces[i].t.push_back(sim.time());
      r.traces[i].vx.push_back(s[i].vx);
      r.traces[i].vy.push_back(s[i].vy);
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.dt = sim.time_step().dt;
  r.courant = sim.time_step().courant;
  r.steps = sim.time_step().n_steps;
  r.nodes = static_cast<std::size_t>(m.grid.nx + 1) * static_cast<std::size_t>(m.grid.ny + 1);
  return r;
}

double misfit(const Trace& a, const Trace& b, bool vy, double t1, double t2) {
  return postproc::compare_waveforms({&a.t, vy ? &a.vy : &a.vx}, {&b.t, vy ? &b.vy : &b.vx}, t1,
                                     t2, 0.005)
      .relative_l2;
}

}  // namespace

TEST(FdmReference, FullSpaceConvergesAtTheOrderOfTheScheme) {
  const Vec2 source{500.0, -500.0};
  const std::vector<solver::Receiver> rec = {{"R1", {700.0, -300.0}}, {"R2", {750.0, -400.0}}};
  const double window_end[2] = {0.2, 0.19};
  solver::PointSource src;
  src.position = source;
  src.direction = {1.0, 0.0};
  src.amplitude = kAmplitude;
  src.wavelet = {solver::WaveletType::ricker, kF0, kT0};

  struct Study {
    Order order;
    double safety;
    std::vector<double> h;
  };
  // O4 at the default Courant number (0.8 of the limit) is limited by the leap-frog's
  // O(dt^2) phase error at these h, so its order study runs at a fixed smaller Courant
  // number (0.25 of the limit, 0.15 h / vp); O2 at the default.
  const Study studies[] = {{Order::second, 0.8, {1.0, 0.5}},
                           {Order::fourth, 0.8, {2.0, 1.0}},
                           {Order::fourth, 0.25, {4.0, 2.0}}};
  std::printf("%-5s %-7s %-5s %-9s %-7s %-8s %-8s %-8s %-8s %-6s %-6s %-6s %-6s\n", "order",
              "Courant", "h(m)", "dt(s)", "wall(s)", "R1 vx", "R1 vy", "R2 vx", "R2 vy",
              "o R1vx", "o R1vy", "o R2vx", "o R2vy");
  for (const Study& st : studies) {
    double prev[4] = {0, 0, 0, 0};
    for (std::size_t k = 0; k < st.h.size(); ++k) {
      const double h = st.h[k];
      const FdmRun r = run_fdm(0.0, 1000.0, -1000.0, 0.0, h, st.order, st.safety, src, rec, 0.2);
      double mis[4];
      for (int i = 0; i < 2; ++i) {
        const postproc::ExactSeismogram e = postproc::full_space_line_force(
            {kRock.vp, kRock.vs, kRock.rho}, {source, {1.0, 0.0}, kAmplitude, kF0, kT0},
            rec[static_cast<std::size_t>(i)].position, r.traces[static_cast<std::size_t>(i)].t);
        const Trace ex{e.t, e.vx, e.vy};
        const Trace& a = r.traces[static_cast<std::size_t>(i)];
        mis[2 * i] = misfit(a, ex, false, 0.0, window_end[i]);
        mis[2 * i + 1] = misfit(a, ex, true, 0.0, window_end[i]);
      }
      double ord[4] = {0, 0, 0, 0};
      if (k > 0)
        for (int c = 0; c < 4; ++c) ord[c] = std::log(prev[c] / mis[c]) / std::log(st.h[k - 1] / h);
      std::printf("O%-4d %-7.3f %-5.2f %-9.3e %-7.2f %-8.5f %-8.5f %-8.5f %-8.5f %-6.2f %-6.2f "
                  "%-6.2f %-6.2f\n",
                  static_cast<int>(st.order), r.courant, h, r.dt, r.seconds, mis[0], mis[1],
                  mis[2], mis[3], ord[0], ord[1], ord[2], ord[3]);
      std::printf("      (%zu nodes, %zu steps: %.3g node-updates/s)\n", r.nodes, r.steps,
                  static_cast<double>(r.nodes) * static_cast<double>(r.steps) / r.seconds);
      for (int c = 0; c < 4; ++c) {
        // At the finer h of each study: within 2 % (the bound).
        if (k + 1 == st.h.size()) {
          EXPECT_LE(mis[c], 0.02) << c;
        }
        if (k > 0 && st.order == Order::second) {
          EXPECT_GE(ord[c], 1.7) << c;
        }
        if (k > 0 && st.order == Order::fourth && st.safety < 0.8) {
          EXPECT_GE(ord[c], 3.3) << c;
        }
        prev[c] = mis[c];
      }
    }
  }
}

TEST(FdmReference, LambProblemRayleighWindow) {
  const double x_src = 230.0, offsets[2] = {150.0, 300.0};
  solver::PointSource src;
  src.position = {x_src, 0.0};
  src.direction = {0.0, -1.0};
  src.amplitude = kAmplitude;
  src.wavelet = {solver::WaveletType::ricker, kF0, kT0};
  const std::vector<solver::Receiver> rec = {{"R150", {x_src + offsets[0], 0.0}},
                                             {"R300", {x_src + offsets[1], 0.0}}};
  const double c_r = postproc::rayleigh_speed(kRock.vp, kRock.vs);
  // The Rayleigh wave converges at about 2nd order (the O2 rows of the imaged surface):
  // measured 8.2 % at 300 m with h = 1 m, 2.1 % with 0.5 m (32 points per shortest Rayleigh
  // wavelength at 2.5 f0), so the 5 % check is made at h = 0.5 m.
  double prev[2][2] = {{0, 0}, {0, 0}};
  for (double h : {1.0, 0.5}) {
    const FdmRun r = run_fdm(0.0, 760.0, -400.0, 0.0, h, Order::fourth, 0.8, src, rec, 0.2);
    for (int i = 0; i < 2; ++i) {
      const Trace& a = r.traces[static_cast<std::size_t>(i)];
      const postproc::ExactSeismogram e = postproc::lamb_line_force(
          {kRock.vp, kRock.vs, kRock.rho, 0.0}, {x_src, 0.0, {0.0, -1.0}, kAmplitude, kF0, kT0},
          x_src + offsets[i], a.t);
      const Trace ex{e.t, e.vx, e.vy};
      const double tr = offsets[i] / c_r + kT0;
      const double t1 = tr - 1.5 / kF0, t2 = tr + 1.5 / kF0;
      const auto fx = postproc::compare_waveforms({&a.t, &a.vx}, {&ex.t, &ex.vx}, t1, t2, 0.005);
      const auto fy = postproc::compare_waveforms({&a.t, &a.vy}, {&ex.t, &ex.vy}, t1, t2, 0.005);
      const double mx = fx.relative_l2, my = fy.relative_l2;
      std::printf("Lamb O4 h = %.2f m (dt %.3e s, Courant %.3f, %.2f s): %3.0f m Rayleigh window "
                  "[%.4f, %.4f] s misfit vx %.4f vy %.4f; shift %+.4f / %+.4f ms, amplitude "
                  "ratio %.4f / %.4f\n",
                  h, r.dt, r.courant, r.seconds, offsets[i], t1, t2, mx, my, 1e3 * fx.time_shift,
                  1e3 * fy.time_shift, fx.amplitude_ratio, fy.amplitude_ratio);
      if (h == 0.5) {
        std::printf("      observed order (h = 1 -> 0.5 m): vx %.2f vy %.2f\n",
                    std::log2(prev[i][0] / mx), std::log2(prev[i][1] / my));
        EXPECT_LE(mx, 0.05) << offsets[i];
        EXPECT_LE(my, 0.05) << offsets[i];
        EXPECT_GT(std::log2(prev[i][0] / mx), 1.5) << offsets[i];
        EXPECT_GT(std::log2(prev[i][1] / my), 1.5) << offsets[i];
      }
      prev[i][0] = mx;
      prev[i][1] = my;
    }
  }
}
