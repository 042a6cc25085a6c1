// The consistent free surface (solver/hpm/surface_closure.hpp): it is active where it should
// be, its forces are minus the gradient of the energy (the method stays Hamiltonian), it is
// exact for affine motion (uniform strain gives the continuum energy, rigid motion none), its
// energy is positive, and results do not depend on the thread count. Its accuracy (the
// Rayleigh wave's convergence) is asserted by verification.rayleigh_dispersion.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "geometry/domain.hpp"
#include "particlizer/lattice_fill.hpp"
#include "solver/hpm/hpm_kernel.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "solver/hpm/surface_closure.hpp"
#include "tests/support/particle_sets.hpp"

using namespace hpmseis;
using hpmseis::testing::lattice_box;
using hpmseis::testing::rock;

namespace {

solver::HpmParameters params(bool consistent) {
  solver::HpmParameters p;
  p.stabiliser = solver::Stabiliser::dispersion_free;
  p.consistent_surface = consistent;
  return p;
}

/// A 40 m x ~20 m block with a Gaussian hill 4 m high on its top (all sides free), filled with
/// the fitted surface at h = 1 m: sloping column tops up to about 30 degrees.
particles::ParticleSet hill_block() {
  geometry::Domain d;
  d.type = "polygon";
  d.outer = {{0.0, 0.0}, {40.0, 0.0}};
  for (int k = 80; k >= 0; --k) {
    const double x = 0.5 * k;
    d.outer.push_back({x, 20.0 + 4.0 * std::exp(-((x - 20.0) / 6.0) * ((x - 20.0) / 6.0))});
  }
  d.update_bounds();
  geometry::tag_boundary(d, [](std::size_t, std::size_t) {
    geometry::BoundarySegment s;
    s.origin = "test hill";
    return s;
  });
  particles::LatticeSpec spec(1.0, 0);
  spec.surface = particles::SurfaceMode::fitted;
  spec.material_names = {"rock"};
  return particles::fill_lattice(d, spec);
}

double energy(const solver::HpmModel& m, const std::vector<double>& ux,
              const std::vector<double>& uy) {
  solver::HpmScratch s;
  const solver::StrainEnergy e = solver::strain_energy(m, ux.data(), uy.data(), s);
  return e.elastic + e.artificial;
}

double max_abs(const std::vector<double>& a) {
  double r = 0.0;
  for (double v : a) r = std::max(r, std::fabs(v));
  return r;
}

/// Smooth plus rough random displacements (m).
void random_field(const solver::HpmModel& m, unsigned seed, std::vector<double>& ux,
                  std::vector<double>& uy) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ux.resize(m.size());
  uy.resize(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    ux[i] = 1e-3 * std::sin(0.3 * m.ref_x[i] + 0.2 * m.ref_y[i]) + 1e-4 * u(rng);
    uy[i] = 1e-3 * std::cos(0.25 * m.ref_x[i] - 0.35 * m.ref_y[i]) + 1e-4 * u(rng);
  }
}

}  // namespace

TEST(SurfaceClosure, CoversTheInnerColumnsOfAFreeTop) {
  // Box 20 x 12: the closure takes every column whose top has two free-top columns on either
  // side (16 of 20; the two at each corner keep the natural surface). Of each column's three
  // ghosts only the first lies within r_e = 1.9 h of a particle.
  const particles::ParticleSet box = lattice_box(20, 12, 1.0);
  const solver::HpmModel m(box, {rock()}, params(true));
  ASSERT_TRUE(m.closure);
  EXPECT_EQ(m.closure->n_columns(), 16u);
  EXPECT_EQ(m.closure->n_ghosts(), 16u);
  EXPECT_FALSE(m.closure->owned().empty());
  const solver::HpmModel natural(box, {rock()}, params(false));
  EXPECT_FALSE(natural.closure);
  // The kinetic boundary term changes the masses of the top three particles of each column by
  // (2, -3, 1) rho h^2 / 24 on a flat top: the total mass stays.
  double dm_sum = 0.0, dm_top = 0.0;
  for (const auto& [i, dm] : m.closure->mass_changes()) {
    dm_sum += dm;
    if (m.ref_y[static_cast<std::size_t>(i)] > 11.0) dm_top = std::max(dm_top, dm);
  }
  EXPECT_NEAR(dm_sum, 0.0, 1e-9 * rock().rho);
  EXPECT_NEAR(dm_top, 2.0 * rock().rho / 24.0, 1e-9 * rock().rho);
  EXPECT_EQ(m.closure->mass_changes().size(), 3u * 16u);
  // The closure changes the forces near the top, and only there: no particle deeper than
  // 3 r_e + 3 h (the operator's reach with the closure) below the surface moves.
  std::vector<double> ux, uy, fx, fy, nx, ny;
  random_field(m, 5, ux, uy);
  solver::internal_forces(m, ux, uy, fx, fy);
  solver::internal_forces(natural, ux, uy, nx, ny);
  double largest = 0.0, deepest = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double d = std::hypot(fx[i] - nx[i], fy[i] - ny[i]);
    largest = std::max(largest, d);
    if (d > 0.0) deepest = std::max(deepest, 12.0 - m.ref_y[i]);
  }
  EXPECT_GT(largest, 1e-3 * max_abs(fx));
  std::printf("deepest particle the closure changes: %g h below the surface\n", deepest);
  EXPECT_LE(deepest, 3 * 1.9 + 3.0);
  // The fitted hill: every column of the top but the two at each side.
  const particles::ParticleSet hill = hill_block();
  const solver::HpmModel mh(hill, {rock()}, params(true));
  EXPECT_EQ(mh.closure->n_columns(), 36u);
}

TEST(SurfaceClosure, ForcesAreMinusTheGradientOfTheEnergy) {
  const particles::ParticleSet box = lattice_box(16, 12, 1.0);
  const particles::ParticleSet hill = hill_block();
  for (const particles::ParticleSet* set : {&box, &hill}) {
    const solver::HpmModel m(*set, {rock()}, params(true));
    std::vector<double> ux, uy, fx, fy;
    random_field(m, 11, ux, uy);
    solver::internal_forces(m, ux, uy, fx, fy);
    const double fmax = std::max(max_abs(fx), max_abs(fy));
    // The energy is quadratic in u: central differences are exact up to rounding.
    const double eps = 1e-6;
    double worst = 0.0;
    for (std::size_t i = 0; i < m.size(); ++i)
      for (int c = 0; c < 2; ++c) {
        std::vector<double>& w = c == 0 ? ux : uy;
        const double keep = w[i];
        w[i] = keep + eps;
        const double up = energy(m, ux, uy);
        w[i] = keep - eps;
        const double dn = energy(m, ux, uy);
        w[i] = keep;
        worst = std::max(worst, std::fabs((c == 0 ? fx[i] : fy[i]) + (up - dn) / (2 * eps)));
      }
    EXPECT_LT(worst, 1e-6 * fmax) << (set == &box ? "box" : "fitted hill");
  }
}

TEST(SurfaceClosure, ExactForAffineMotion) {
  const particles::ParticleSet box = lattice_box(16, 12, 1.0);
  const particles::ParticleSet hill = hill_block();
  const solver::Material r = rock();
  const double mu = r.rho * r.vs * r.vs, lambda = r.rho * r.vp * r.vp - 2 * mu;
  for (const particles::ParticleSet* set : {&box, &hill}) {
    const solver::HpmModel m(*set, {r}, params(true));
    double volume = 0.0;
    for (double v : set->volume) volume += v;
    // Uniform strain: the continuum energy density times the volume.
    const double exx = 1e-4, eyy = -3e-5, exy = 2e-5, rot = 7e-5;
    std::vector<double> ux(m.size()), uy(m.size()), fx, fy;
    for (std::size_t i = 0; i < m.size(); ++i) {
      ux[i] = exx * m.ref_x[i] + (exy - rot) * m.ref_y[i] + 0.01;
      uy[i] = (exy + rot) * m.ref_x[i] + eyy * m.ref_y[i] - 0.02;
    }
    const double w = 0.5 * lambda * (exx + eyy) * (exx + eyy) +
                     mu * (exx * exx + eyy * eyy + 2 * exy * exy);
    EXPECT_NEAR(energy(m, ux, uy), w * volume, 1e-11 * w * volume)
        << (set == &box ? "box" : "fitted hill");
    // Rigid motion (translation and infinitesimal rotation): no energy, no force.
    for (std::size_t i = 0; i < m.size(); ++i) {
      ux[i] = 0.01 - rot * m.ref_y[i];
      uy[i] = -0.02 + rot * m.ref_x[i];
    }
    solver::internal_forces(m, ux, uy, fx, fy);
    // (rounding: the energy sums terms of order mu |u|^2 ~ 1e7 J/m for these offsets)
    EXPECT_LT(std::fabs(energy(m, ux, uy)), 1e-10 * w * volume);
    EXPECT_LT(std::max(max_abs(fx), max_abs(fy)), 1e-9 * mu * 1e-4);
  }
}

TEST(SurfaceClosure, EnergyIsPositive) {
  const particles::ParticleSet hill = hill_block();
  const solver::HpmModel m(hill, {rock()}, params(true));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> ux(m.size()), uy(m.size());
  for (int trial = 0; trial < 200; ++trial) {
    // Rough fields localised at the surface, where the closure acts.
    for (std::size_t i = 0; i < m.size(); ++i) {
      const double near_top = m.ref_y[i] > 14.0 ? 1.0 : 0.0;
      ux[i] = near_top * u(rng);
      uy[i] = near_top * u(rng);
    }
    EXPECT_GT(energy(m, ux, uy), 0.0) << "trial " << trial;
  }
}

TEST(SurfaceClosure, ResultsAreBitwiseIdenticalForOneAndTwoThreads) {
  const particles::ParticleSet box = lattice_box(60, 40, 1.0);
  const solver::HpmModel m(box, {rock()}, params(true));
  std::vector<double> ux, uy, f1x, f1y, f2x, f2y;
  random_field(m, 23, ux, uy);
  const int keep = omp_get_max_threads();
  omp_set_num_threads(1);
  solver::internal_forces(m, ux, uy, f1x, f1y);
  const double e1 = energy(m, ux, uy);
  omp_set_num_threads(2);
  solver::internal_forces(m, ux, uy, f2x, f2y);
  const double e2 = energy(m, ux, uy);
  omp_set_num_threads(keep);
  EXPECT_EQ(std::memcmp(f1x.data(), f2x.data(), f1x.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(f1y.data(), f2y.data(), f1y.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&e1, &e2, sizeof e1), 0);
}
