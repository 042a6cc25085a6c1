// Point coupling of receivers and point sources: the weighted least-squares cubic about the
// point. Exactness for cubic fields (value and gradient), the plane-wave error at 18.5 points
// per wavelength, how much the weights amplify the odd-even pattern, the support not reaching
// across a slot, the fall-back degree on a thin strip, determinism. The bounds are the measured
// values with a margin; the nearest particle's linear interpolant (the coupling before) fails
// the plane-wave and cubic checks, which is what they are for.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "geometry/profile.hpp"
#include "solver/hpm/point_coupling.hpp"
#include "tests/support/particle_sets.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;
using hpmseis::testing::lattice_box;
using hpmseis::testing::rock;

namespace {

geometry::Domain hill_domain(const std::string& name, double amplitude, double width) {
  std::string s = "distance,elevation\n";
  for (int k = 0; k <= 160; ++k) {
    const double x = 0.5 * k;
    s += std::to_string(x) + "," +
         std::to_string(30.0 + amplitude * std::exp(-std::pow((x - 40.0) / width, 2))) + "\n";
  }
  geometry::ProfileDomainSpec spec;
  spec.file = hpmseis::testing::write_temp_file("coupling", name, s);
  spec.bottom = 0.0;
  spec.spacing = 1.0;
  return geometry::make_profile_domain(spec, {});
}

double cubic(double x, double y) {
  return 0.3 * x * x * x - 0.2 * x * x * y + 0.5 * y * y * y + x * y - 2 * y + 1;
}
Vec2 cubic_gradient(double x, double y) {
  return {0.9 * x * x - 0.4 * x * y + y, -0.2 * x * x + 1.5 * y * y + x - 2};
}

struct Worst {
  double cubic = 0, cubic_gradient = 0;  ///< |error| for the cubic about x (value, gradient)
  double linear = 0;                     ///< |error| for a linear field (every point)
  int n_cubic = 0, n_linear = 0;         ///< points coupled with degree 3 and 1
  double plane_wave = 0;                 ///< max over 24 directions of |sum N_k e^{ik.(X_k-x)} - 1|
  double lebesgue = 0;                   ///< sum |N_k|
  double odd_even = 0;                   ///< |sum N_k (-1)^(i+j)| and the row, column patterns
  int min_degree = 9;
};

/// Couples every point and records the worst of each figure. The cubic is centred near x so
/// that its size is O(1) over the support.
Worst probe(const solver::HpmModel& m, const std::vector<Vec2>& points) {
  Worst w;
  for (const Vec2 x : points) {
    const solver::PointCoupling c = solver::couple_point(m, x, "test point", true);
    w.min_degree = std::min(w.min_degree, c.degree);
    (c.degree == 3 ? w.n_cubic : w.n_linear) += c.degree == 3 || c.degree == 1;
    const Vec2 o{x.x - 0.3, x.y + 0.2};  // the cubic's origin
    double value = 0, gx = 0, gy = 0, lebesgue = 0, lin = 0;
    double pattern[3] = {};
    for (std::size_t q = 0; q < c.particles.size(); ++q) {
      const double X = m.ref_x[c.particles[q]], Y = m.ref_y[c.particles[q]];
      const double f = cubic(X - o.x, Y - o.y);
      value += c.weights[q] * f;
      lin += c.weights[q] * (2.0 - 0.7 * X + 1.3 * Y);
      gx += c.grad_x[q] * f;
      gy += c.grad_y[q] * f;
      lebesgue += std::fabs(c.weights[q]);
      const long i = std::lround(X / m.spacing() - 0.5), j = std::lround(Y / m.spacing() - 0.5);
      const long e[3] = {i, j, i + j};
      for (int p = 0; p < 3; ++p) pattern[p] += c.weights[q] * (e[p] % 2 == 0 ? 1.0 : -1.0);
    }
    const Vec2 g = cubic_gradient(x.x - o.x, x.y - o.y);
    w.linear = std::max(w.linear, std::fabs(lin - (2.0 - 0.7 * x.x + 1.3 * x.y)));
    if (c.degree == 3) {
      w.cubic = std::max(w.cubic, std::fabs(value - cubic(x.x - o.x, x.y - o.y)));
      w.cubic_gradient = std::max(w.cubic_gradient, std::hypot(gx - g.x, gy - g.y));
    }
    w.lebesgue = std::max(w.lebesgue, lebesgue);
    for (double p : pattern) w.odd_even = std::max(w.odd_even, std::fabs(p));
    const double kh = 2 * M_PI / 18.5;  // 18.5 points per wavelength
    for (int a = 0; a < 24; ++a) {
      const double th = 2 * M_PI * a / 24, kx = kh * std::cos(th) / m.spacing(),
                   ky = kh * std::sin(th) / m.spacing();
      std::complex<double> r = 0;
      for (std::size_t q = 0; q < c.particles.size(); ++q)
        r += c.weights[q] * std::exp(std::complex<double>(
                                0, kx * (m.ref_x[c.particles[q]] - x.x) + ky * (m.ref_y[c.particles[q]] - x.y)));
      w.plane_wave = std::max(w.plane_wave, std::abs(r - 1.0));
    }
  }
  return w;
}

void report(const char* name, const Worst& w) {
  std::printf("%-26s %d cubic, %d linear; cubic error %.1e (gradient %.1e), linear %.1e, "
              "plane wave %.2e, sum |N| %.2f, odd-even %.2f\n",
              name, w.n_cubic, w.n_linear, w.cubic, w.cubic_gradient, w.linear, w.plane_wave,
              w.lebesgue, w.odd_even);
}

}  // namespace

solver::HpmParameters consistent() {
  solver::HpmParameters p;
  p.stabiliser = solver::Stabiliser::dispersion_free;
  p.consistent_surface = true;
  return p;
}

TEST(PointCoupling, CubicInsideAndOnAConsistentSurfaceLinearOnNaturalSides) {
  // A box with the consistent surface on its top: inside and on the top the cubic fit; on the
  // free left side and at the corners (natural surface) the nearest particle's linear MLS.
  const solver::HpmModel m(lattice_box(40, 30, 1.0), {rock()}, consistent());
  std::vector<Vec2> inside, top, natural = {{0, 0}, {40, 30}, {0, 30}, {40, 0}, {0.3, 29.8}};
  for (double x = 10; x < 11; x += 0.1)
    for (double y = 10; y < 11; y += 0.1) inside.push_back({x, y});
  for (double x = 6; x <= 34; x += 0.23) top.push_back({x, 30.0});
  for (double y = 6; y <= 24; y += 0.23) natural.push_back({0.0, y});
  const Worst in = probe(m, inside), on = probe(m, top), side = probe(m, natural);
  report("lattice inside", in);
  report("lattice consistent top", on);
  report("lattice natural sides", side);
  for (const Worst* w : {&in, &on}) {
    EXPECT_EQ(w->min_degree, 3);
    EXPECT_LT(w->cubic, 1e-11);
    EXPECT_LT(w->cubic_gradient, 1e-10);
  }
  EXPECT_EQ(side.n_cubic, 0);
  EXPECT_LT(side.linear, 1e-11);
  // Measured 1.54e-3 inside and 3.9e-3 on the top (the linear interpolant of the nearest
  // particle: 2.9e-2 and 7.0e-2); sum |N| 1.28 inside and 5.8 on the top; odd-even 0.09 inside.
  EXPECT_LT(in.plane_wave, 2.0e-3);
  EXPECT_LT(on.plane_wave, 5.0e-3);
  EXPECT_GT(side.plane_wave, 5.0e-2);  // the linear interpolant's, for contrast
  EXPECT_LT(in.lebesgue, 1.4);
  EXPECT_LT(in.odd_even, 0.15);
  EXPECT_LT(on.lebesgue, 7.0);
}

TEST(PointCoupling, CubicOnAndBelowACurvedConsistentSurface) {
  for (const auto& [amplitude, width] : {std::pair{8.0, 10.0}, std::pair{15.0, 5.0}}) {
    const geometry::Domain d = hill_domain("hill.csv", amplitude, width);
    for (const auto mode : {particles::SurfaceMode::staircase, particles::SurfaceMode::fitted,
                            particles::SurfaceMode::conforming}) {
      particles::LatticeSpec spec(1.0, 0);
      spec.surface = mode;
      const solver::HpmModel m(particles::fill_lattice(d, spec), {rock()}, consistent());
      std::vector<Vec2> surface, below;
      for (double x = 8; x < 72; x += 0.37) {
        double y;
        ASSERT_TRUE(d.free_surface_height(x, y));
        surface.push_back({x, y});
        below.push_back({x, y - 1.3});
      }
      const std::string name = std::string(particles::surface_mode_name(mode)) +
                               (amplitude > 10 ? " steep" : " hill");
      const Worst on = probe(m, surface), under = probe(m, below);
      report((name + " surface").c_str(), on);
      report((name + " below").c_str(), under);
      for (const Worst* w : {&on, &under}) {
        EXPECT_LT(w->cubic, 1e-11) << name;
        EXPECT_LT(w->cubic_gradient, 1e-10) << name;
        EXPECT_LT(w->linear, 1e-11) << name;
      }
      if (mode == particles::SurfaceMode::fitted && amplitude < 10) {
        // The closure covers the whole gentle hill: every point cubic. Measured plane-wave
        // error 4.0e-3 on and 1.8e-3 below (linear: 6.1e-2, 2.6e-2), sum |N| 6.2 and 1.9.
        EXPECT_EQ(on.min_degree, 3);
        EXPECT_EQ(under.min_degree, 3);
        EXPECT_LT(on.plane_wave, 5.0e-3);
        EXPECT_LT(under.plane_wave, 2.5e-3);
        EXPECT_LT(on.lebesgue, 7.5);
      }
    }
  }
}

TEST(PointCoupling, IrregularParticlesStillDetermineTheCubic) {
  const solver::HpmModel m(hpmseis::testing::irregular_block(14, 12, 1.0, 0.25), {rock()}, {});
  std::vector<Vec2> points;
  for (double x = 2.1; x < 12; x += 0.7)
    for (double y = 2.1; y < 7; y += 0.7) points.push_back({x, y});  // inside, below the notch
  const Worst w = probe(m, points);
  report("irregular block", w);
  EXPECT_EQ(w.min_degree, 3);
  EXPECT_LT(w.cubic, 1e-10);
  EXPECT_LT(w.cubic_gradient, 1e-9);
}

TEST(PointCoupling, DoesNotReachAcrossASlot) {
  // Two 20 x 30 blocks joined by their bottom 5 rows, a slot 2 h wide and 25 h deep between
  // them: a point 1.4 h from the slot's left wall near the top takes no particle of the right
  // block (it lies 3.4 h from the right block, inside the fit's radius).
  particles::ParticleSet ps;
  ps.spacing = 1.0;
  for (int j = 0; j < 30; ++j)
    for (int i = 0; i < 42; ++i)
      if (j < 5 || i < 20 || i >= 22) ps.add({i + 0.5, j + 0.5}, 1.0, 0, 0);
  const solver::HpmModel m(ps, {rock()}, {});
  const solver::PointCoupling c = solver::couple_point(m, {18.6, 25.2}, "point by the slot");
  EXPECT_EQ(c.degree, 3);
  for (std::size_t k : c.particles) EXPECT_LT(m.ref_x[k], 20.0) << "particle across the slot";
  // Sorted by index (deterministic sums), and the same twice.
  for (std::size_t q = 1; q < c.particles.size(); ++q) EXPECT_LT(c.particles[q - 1], c.particles[q]);
  const solver::PointCoupling again = solver::couple_point(m, {18.6, 25.2}, "point by the slot");
  EXPECT_EQ(again.particles, c.particles);
  EXPECT_EQ(again.weights, c.weights);
}

TEST(PointCoupling, AThinStripFallsBackToTheDegreeItsParticlesDetermine) {
  // Two rows of particles (both on a natural surface) take the linear interpolant, exact for
  // linear fields, with total force and point of action exact.
  particles::ParticleSet ps;
  ps.spacing = 1.0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 30; ++i) ps.add({i + 0.5, j + 0.5}, 1.0, 0, 0);
  const solver::HpmModel m(ps, {rock()}, {});
  const Vec2 x{14.3, 1.6};
  const solver::PointCoupling c = solver::couple_point(m, x, "strip point", true);
  EXPECT_EQ(c.degree, 1);
  double s0 = 0, sx = 0, sy = 0, f = 0;
  for (std::size_t q = 0; q < c.particles.size(); ++q) {
    const double X = m.ref_x[c.particles[q]], Y = m.ref_y[c.particles[q]];
    s0 += c.weights[q];
    sx += c.weights[q] * X;
    sy += c.weights[q] * Y;
    f += c.weights[q] * (2.0 - 0.7 * X + 1.3 * Y);
  }
  EXPECT_NEAR(s0, 1.0, 1e-12);
  EXPECT_NEAR(sx, x.x, 1e-11);
  EXPECT_NEAR(sy, x.y, 1e-11);
  EXPECT_NEAR(f, 2.0 - 0.7 * x.x + 1.3 * x.y, 1e-11);
  // Capping the degree gives the lower fits too (exact for what they reproduce).
  const solver::HpmModel box(lattice_box(20, 20, 1.0), {rock()}, consistent());
  for (const int cap : {1, 2}) {
    const solver::PointCoupling low = solver::couple_point(box, {10.2, 19.9}, "p", false, cap);
    EXPECT_EQ(low.degree, cap);
    double q = 0, want = 0;
    for (std::size_t k = 0; k < low.particles.size(); ++k) {
      const double X = box.ref_x[low.particles[k]], Y = box.ref_y[low.particles[k]];
      q += low.weights[k] * (cap == 2 ? X * X - 0.5 * X * Y + Y : X - Y);
    }
    want = cap == 2 ? 10.2 * 10.2 - 0.5 * 10.2 * 19.9 + 19.9 : 10.2 - 19.9;
    EXPECT_NEAR(q, want, 1e-9);
  }
}
