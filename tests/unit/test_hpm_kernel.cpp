// The HPM operator: consistency, invariance, conservation (docs/method.md).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/error.hpp"
#include "solver/hpm/hpm_kernel.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "tests/support/particle_sets.hpp"

using namespace hpmseis;
using hpmseis::testing::irregular_block;
using hpmseis::testing::lattice_box;
using hpmseis::testing::rock;

namespace {

/// Identities that hold to round-off hold to the round-off of the stored M_i: double normally,
/// single precision in the mixed-precision build (HPMSEIS_MIXED_PRECISION; the same bound as in
/// double builds otherwise, since 50 eps(double) is far below every bound used here).
double round_off(double bound) {
  return std::max(bound, 50.0 * std::numeric_limits<solver::StressScalar>::epsilon());
}

solver::HpmParameters params(double e_hat, bool nonlinear) {
  solver::HpmParameters p;
  p.artificial_force_ratio = e_hat;
  p.nonlinear = nonlinear;
  return p;
}

double max_abs(const std::vector<double>& a) {
  double m = 0.0;
  for (double v : a) m = std::max(m, std::fabs(v));
  return m;
}

/// u = G X + c.
void affine(const solver::HpmModel& m, double gxx, double gxy, double gyx, double gyy,
            std::vector<double>& ux, std::vector<double>& uy) {
  ux.resize(m.size());
  uy.resize(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    ux[i] = gxx * m.ref_x[i] + gxy * m.ref_y[i] + 0.3;
    uy[i] = gyx * m.ref_x[i] + gyy * m.ref_y[i] - 0.2;
  }
}

double total_energy(const solver::HpmModel& m, const std::vector<double>& ux,
                    const std::vector<double>& uy) {
  solver::HpmScratch s;
  const solver::StrainEnergy e = solver::strain_energy(m, ux.data(), uy.data(), s);
  return e.elastic + e.artificial;
}

}  // namespace

TEST(HpmKernel, LatticeModelFindsStencilRunsAndBoundaryParticles) {
  const auto ps = lattice_box(20, 10, 1.0);
  const solver::HpmModel m(ps, {rock()}, params(0.5, true));
  EXPECT_EQ(m.n_regular(), 18u * 8u);            // interior particles
  EXPECT_EQ(m.irregular.size(), 200u - 144u);    // the surface ring
  EXPECT_EQ(m.runs.size(), 8u);                  // one run per interior row
  EXPECT_EQ(m.min_neighbours, 3u);               // corners
  EXPECT_EQ(m.max_neighbours, 8u);
  EXPECT_LT(m.max_condition_number, 1.8);        // 1.76 for rectangle corners
}

TEST(HpmKernel, DeformationGradientIsExactForAffineFieldsEverywhere) {
  for (int which = 0; which < 2; ++which) {
    const auto ps = which == 0 ? lattice_box(12, 9, 0.5) : irregular_block(14, 12, 1.0, 0.25);
    const solver::HpmModel m(ps, {rock()}, params(0.5, true));
    std::vector<double> ux, uy, hxx, hxy, hyx, hyy;
    affine(m, 0.31, -0.17, 0.42, -0.05, ux, uy);
    solver::displacement_gradient(m, ux, uy, hxx, hxy, hyx, hyy);
    for (std::size_t i = 0; i < m.size(); ++i) {  // includes edges, corners, notch corners
      EXPECT_NEAR(hxx[i], 0.31, 1e-12) << "particle " << i;
      EXPECT_NEAR(hxy[i], -0.17, 1e-12) << "particle " << i;
      EXPECT_NEAR(hyx[i], 0.42, 1e-12) << "particle " << i;
      EXPECT_NEAR(hyy[i], -0.05, 1e-12) << "particle " << i;
    }
  }
}

TEST(HpmKernel, FiniteRigidRotationGivesZeroElasticAndArtificialForces) {
  const auto ps = irregular_block(14, 12, 1.0, 0.25);
  const double angle = 0.7;  // rad
  const double c = std::cos(angle), s = std::sin(angle);
  for (double e_hat : {0.0, 0.5}) {
    const solver::HpmModel m(ps, {rock()}, params(e_hat, true));
    std::vector<double> ux, uy, fx, fy;
    affine(m, c - 1.0, -s, s, c - 1.0, ux, uy);  // u = (R - I) X + const
    solver::internal_forces(m, ux, uy, fx, fy);
    // Scale: the force a unit strain would produce on one particle, E h.
    const double scale = rock().young() * ps.spacing;
    EXPECT_LT(max_abs(fx), round_off(1e-11) * scale) << "E_hat = " << e_hat;
    EXPECT_LT(max_abs(fy), round_off(1e-11) * scale) << "E_hat = " << e_hat;
  }
  // The same rotation with the small-strain kernel is not force-free (it is not objective).
  const solver::HpmModel lin(ps, {rock()}, params(0.0, false));
  std::vector<double> ux, uy, fx, fy;
  affine(lin, c - 1.0, -s, s, c - 1.0, ux, uy);
  solver::internal_forces(lin, ux, uy, fx, fy);
  EXPECT_GT(max_abs(fx), 1e-3 * rock().young() * ps.spacing);
}

TEST(HpmKernel, ArtificialForceVanishesForAffineMotion) {
  const auto ps = irregular_block(14, 12, 1.0, 0.25);
  for (bool nonlinear : {false, true}) {
    const solver::HpmModel with(ps, {rock()}, params(1.0, nonlinear));
    const solver::HpmModel without(ps, {rock()}, params(0.0, nonlinear));
    std::vector<double> ux, uy, fx1, fy1, fx0, fy0;
    affine(with, 0.02, -0.01, 0.015, 0.03, ux, uy);
    solver::internal_forces(with, ux, uy, fx1, fy1);
    solver::internal_forces(without, ux, uy, fx0, fy0);
    double diff = 0.0;
    for (std::size_t i = 0; i < ux.size(); ++i)
      diff = std::max({diff, std::fabs(fx1[i] - fx0[i]), std::fabs(fy1[i] - fy0[i])});
    // Boundary particles carry elastic forces of order E h |G|; the artificial part is round-off.
    EXPECT_GT(max_abs(fx0), 1e-3 * rock().young());
    EXPECT_LT(diff, round_off(1e-12) * rock().young() * ps.spacing) << "nonlinear = " << nonlinear;
    // And its potential is zero.
    solver::HpmScratch s;
    EXPECT_LT(solver::strain_energy(with, ux.data(), uy.data(), s).artificial,
              1e-20 * rock().young());
  }
}

TEST(HpmKernel, ForcesAreMinusTheGradientOfTheirPotentials) {
  // Irregular particles, free boundary with corners, random volumes (so C_i and V_i vary),
  // large nonlinear deformation: the formulas of docs/method.md must be exact gradients.
  const auto ps = irregular_block(9, 8, 1.0, 0.25);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int variant = 0; variant < 4; ++variant) {
    const bool nonlinear = variant / 2 == 1;
    const double e_hat = variant % 2 == 0 ? 0.0 : 0.8;
    const solver::HpmModel m(ps, {rock()}, params(e_hat, nonlinear));
    const std::size_t n = m.size();
    std::vector<double> ux(n), uy(n);
    const double amp = nonlinear ? 0.08 : 0.01;
    for (std::size_t i = 0; i < n; ++i) {  // stretch + rotation + random wiggles
      ux[i] = 0.15 * m.ref_x[i] - 0.3 * m.ref_y[i] + amp * u(rng);
      uy[i] = 0.3 * m.ref_x[i] - 0.1 * m.ref_y[i] + amp * u(rng);
    }
    std::vector<double> fx, fy;
    solver::internal_forces(m, ux, uy, fx, fy);
    const double fmax = std::max(max_abs(fx), max_abs(fy));
    const double eps = 1e-6;
    double worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      for (int comp = 0; comp < 2; ++comp) {
        std::vector<double>& w = comp == 0 ? ux : uy;
        const double keep = w[i];
        w[i] = keep + eps;
        const double up = total_energy(m, ux, uy);
        w[i] = keep - eps;
        const double dn = total_energy(m, ux, uy);
        w[i] = keep;
        const double grad = (up - dn) / (2.0 * eps);
        const double f = comp == 0 ? fx[i] : fy[i];
        worst = std::max(worst, std::fabs(f + grad));
      }
    }
    EXPECT_LT(worst, 1e-6 * fmax) << "nonlinear " << nonlinear << ", E_hat " << e_hat
                                  << ": max |f + dU/dx| = " << worst << ", max |f| = " << fmax;
  }
}

TEST(HpmKernel, InteriorStencilForcesAreGradientsWithVaryingVolumesAndMaterials) {
  // Lattice particles (most on the interior stencil path) with random volumes and two
  // materials, so V_i, lambda_i, mu_i and C_i differ between neighbours.
  auto ps = lattice_box(12, 10, 1.0);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0), vol(0.7, 1.3);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ps.volume[i] = vol(rng);
    ps.material[i] = u(rng) > 0 ? 1 : 0;
  }
  const std::vector<solver::Material> mats = {rock(), {"soft", 2000.0, 900.0, 2000.0}};
  for (bool nonlinear : {false, true}) {
    const solver::HpmModel m(ps, mats, params(0.7, nonlinear));
    ASSERT_GT(m.n_regular(), 70u);
    const std::size_t n = m.size();
    std::vector<double> ux(n), uy(n), fx, fy;
    for (std::size_t i = 0; i < n; ++i) {
      ux[i] = 0.05 * m.ref_y[i] + 0.02 * u(rng);
      uy[i] = -0.03 * m.ref_x[i] + 0.02 * u(rng);
    }
    solver::internal_forces(m, ux, uy, fx, fy);
    const double fmax = std::max(max_abs(fx), max_abs(fy));
    const double eps = 1e-6;
    double worst = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (int comp = 0; comp < 2; ++comp) {
        std::vector<double>& w = comp == 0 ? ux : uy;
        const double keep = w[i];
        w[i] = keep + eps;
        const double up = total_energy(m, ux, uy);
        w[i] = keep - eps;
        const double dn = total_energy(m, ux, uy);
        w[i] = keep;
        worst = std::max(worst, std::fabs((comp == 0 ? fx[i] : fy[i]) + (up - dn) / (2 * eps)));
      }
    EXPECT_LT(worst, 1e-6 * fmax) << "nonlinear " << nonlinear;
  }
}

TEST(HpmKernel, DuplicateParticlesAreRejected) {
  auto ps = lattice_box(6, 6, 1.0);
  ps.add(ps.position(14), 1.0, 0, 0);
  try {
    const solver::HpmModel m(ps, {rock()}, params(0.5, true));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("particles 14 and 36 share the position"),
              std::string::npos)
        << e.what();
  }
}

TEST(HpmKernel, TotalForceAndTorqueVanish) {
  const auto ps = irregular_block(14, 12, 1.0, 0.25);
  const solver::HpmModel m(ps, {rock()}, params(0.5, true));
  const std::size_t n = m.size();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> ux(n), uy(n), fx, fy;
  for (std::size_t i = 0; i < n; ++i) {
    ux[i] = 0.2 * m.ref_y[i] + 0.05 * u(rng);
    uy[i] = -0.1 * m.ref_x[i] + 0.05 * u(rng);
  }
  solver::internal_forces(m, ux, uy, fx, fy);
  double sx = 0, sy = 0, torque = 0, scale_f = 0, scale_t = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = m.ref_x[i] + ux[i], y = m.ref_y[i] + uy[i];
    sx += fx[i];
    sy += fy[i];
    torque += x * fy[i] - y * fx[i];
    scale_f += std::hypot(fx[i], fy[i]);
    scale_t += std::hypot(x, y) * std::hypot(fx[i], fy[i]);
  }
  EXPECT_LT(std::fabs(sx), 1e-13 * scale_f);
  EXPECT_LT(std::fabs(sy), 1e-13 * scale_f);
  EXPECT_LT(std::fabs(torque), round_off(1e-13) * scale_t);
}

TEST(HpmKernel, LatticeStencilPathAgreesWithExplicitPairs) {
  const auto ps = lattice_box(30, 20, 1.0);
  std::vector<std::size_t> perm;
  const auto sh = hpmseis::testing::shuffled(ps, perm);
  for (bool nonlinear : {false, true}) {
    const solver::HpmModel fast(ps, {rock()}, params(0.5, nonlinear));
    const solver::HpmModel generic(sh, {rock()}, params(0.5, nonlinear));
    ASSERT_GT(fast.n_regular(), 500u);
    ASSERT_LT(generic.n_regular(), 20u);  // shuffling destroys the runs
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-1e-3, 1e-3);
    std::vector<double> ux(ps.size()), uy(ps.size()), sux(ps.size()), suy(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) {
      ux[i] = u(rng);
      uy[i] = u(rng);
    }
    for (std::size_t k = 0; k < perm.size(); ++k) {
      sux[k] = ux[perm[k]];
      suy[k] = uy[perm[k]];
    }
    std::vector<double> fx, fy, gx, gy;
    solver::internal_forces(fast, ux, uy, fx, fy);
    solver::internal_forces(generic, sux, suy, gx, gy);
    const double scale = std::max(max_abs(fx), max_abs(fy));
    for (std::size_t k = 0; k < perm.size(); ++k) {
      EXPECT_NEAR(gx[k], fx[perm[k]], 1e-12 * scale);
      EXPECT_NEAR(gy[k], fy[perm[k]], 1e-12 * scale);
    }
    solver::HpmScratch s1, s2;
    const auto e1 = solver::strain_energy(fast, ux.data(), uy.data(), s1);
    const auto e2 = solver::strain_energy(generic, sux.data(), suy.data(), s2);
    EXPECT_NEAR(e1.elastic, e2.elastic, 1e-12 * e1.elastic);
    EXPECT_NEAR(e1.artificial, e2.artificial, 1e-12 * e1.artificial);
  }
}

TEST(HpmKernel, SkippedArtificialPassEqualsAVanishingArtificialForce) {
  // E_hat = 0 compiles the artificial-force terms out of both passes (lattice runs and pair
  // lists); the straightforward path computes them with C_i ~ 1e-20 of the usual size. The
  // forces must agree to round-off, and differ at the usual E_hat (so the switch is live).
  const auto ps = irregular_block(30, 20, 1.0, 0.2);
  const auto lattice = lattice_box(30, 20, 1.0);
  for (const auto* set : {&ps, &lattice}) {
    const solver::HpmModel off(*set, {rock()}, params(0.0, false));
    const solver::HpmModel tiny(*set, {rock()}, params(1e-20, false));
    const solver::HpmModel usual(*set, {rock()}, params(0.5, false));
    ASSERT_FALSE(off.artificial_force_enabled());
    ASSERT_TRUE(tiny.artificial_force_enabled());
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1e-3, 1e-3);
    std::vector<double> ux(set->size()), uy(set->size());
    for (std::size_t i = 0; i < set->size(); ++i) {
      ux[i] = u(rng);
      uy[i] = u(rng);
    }
    std::vector<double> fx, fy, gx, gy, hx, hy;
    solver::internal_forces(off, ux, uy, fx, fy);
    solver::internal_forces(tiny, ux, uy, gx, gy);
    solver::internal_forces(usual, ux, uy, hx, hy);
    const double scale = std::max(max_abs(fx), max_abs(fy));
    double diff = 0.0, art = 0.0;
    for (std::size_t i = 0; i < set->size(); ++i) {
      diff = std::max({diff, std::fabs(fx[i] - gx[i]), std::fabs(fy[i] - gy[i])});
      art = std::max({art, std::fabs(fx[i] - hx[i]), std::fabs(fy[i] - hy[i])});
    }
    EXPECT_LT(diff, 1e-14 * scale);
    EXPECT_GT(art, 1e-2 * scale);
  }
}

TEST(HpmKernel, ResultsAreBitwiseIdenticalForOneAndTwoThreads) {
  const auto ps = irregular_block(60, 50, 1.0, 0.2);
  const auto box = lattice_box(70, 60, 1.0);
  for (const auto* set : {&ps, &box}) {
    const solver::HpmModel m(*set, {rock()}, params(0.5, true));
    std::vector<double> ux(m.size()), uy(m.size());
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-1e-3, 1e-3);
    for (std::size_t i = 0; i < m.size(); ++i) {
      ux[i] = u(rng);
      uy[i] = u(rng);
    }
    std::vector<double> f1x, f1y, f2x, f2y;
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    solver::internal_forces(m, ux, uy, f1x, f1y);
    solver::HpmScratch s;
    const auto e1 = solver::strain_energy(m, ux.data(), uy.data(), s);
    omp_set_num_threads(2);
    solver::internal_forces(m, ux, uy, f2x, f2y);
    const auto e2 = solver::strain_energy(m, ux.data(), uy.data(), s);
    omp_set_num_threads(saved);
    EXPECT_EQ(0, std::memcmp(f1x.data(), f2x.data(), f1x.size() * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(f1y.data(), f2y.data(), f1y.size() * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(&e1.elastic, &e2.elastic, sizeof(double)));
    EXPECT_EQ(0, std::memcmp(&e1.artificial, &e2.artificial, sizeof(double)));
  }
}

TEST(HpmKernel, SingularMomentMatrixIsRejectedWithAClearError) {
  // A one-particle-wide column on a block: its tip has collinear neighbours only.
  auto ps = lattice_box(6, 3, 1.0);
  for (int k = 0; k < 3; ++k) ps.add({2.5, 3.5 + k}, 1.0, 0, 0);
  try {
    const solver::HpmModel m(ps, {rock()}, params(0.5, true));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("singular or ill-conditioned"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(2.5, 5.5)"), std::string::npos) << msg;  // names the tip particle
  }
  // An isolated particle far away has no neighbours at all.
  auto lone = lattice_box(6, 6, 1.0);
  lone.add({50.0, 50.0}, 1.0, 0, 0);
  EXPECT_THROW(solver::HpmModel(lone, {rock()}, params(0.5, true)), InputError);
}
