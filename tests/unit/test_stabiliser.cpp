// The dispersion-free stabiliser (solver/hpm/stabiliser.hpp): its coefficients, that its forces
// are the gradient of its energy on lattices and irregular sets, that it vanishes for affine
// motion, and that the lattice operator it gives is fourth order in phase velocity.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <random>

#include "solver/hpm/hpm_kernel.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "solver/hpm/stabiliser.hpp"
#include "tests/support/particle_sets.hpp"

using namespace hpmseis;
using hpmseis::testing::irregular_block;
using hpmseis::testing::lattice_box;
using hpmseis::testing::rock;

namespace {

solver::HpmParameters params(solver::Stabiliser s, bool nonlinear = false,
                             WeightFunction w = WeightFunction::mps) {
  solver::HpmParameters p;
  p.stabiliser = s;
  p.nonlinear = nonlinear;
  p.weight = w;
  return p;
}

double max_abs(const std::vector<double>& a) {
  double m = 0.0;
  for (double v : a) m = std::max(m, std::fabs(v));
  return m;
}

double total_energy(const solver::HpmModel& m, const std::vector<double>& ux,
                    const std::vector<double>& uy) {
  solver::HpmScratch s;
  const solver::StrainEnergy e = solver::strain_energy(m, ux.data(), uy.data(), s);
  return e.elastic + e.artificial;
}

/// max |f_i + dU/du_i| over all particles and components (central differences of U).
double gradient_mismatch(const solver::HpmModel& m, std::vector<double> ux,
                         std::vector<double> uy, double& fmax) {
  std::vector<double> fx, fy;
  solver::internal_forces(m, ux, uy, fx, fy);
  fmax = std::max(max_abs(fx), max_abs(fy));
  const double eps = 1e-6;
  double worst = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i)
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
  return worst;
}

/// Phase-velocity errors (c / c_exact - 1) of the P and S waves of an infinite lattice of the
/// model's operator, from the response of the centre particle of `box` (nx = ny = side) to unit
/// displacements: the dynamical matrix D(k) = sum_j K_cj exp(i k.(x_j - x_c)) / m_c.
struct PhaseErrors {
  double p, s;
};
PhaseErrors lattice_phase_errors(const solver::HpmModel& m, int side, double ppw_s,
                                 double angle) {
  const std::size_t n = m.size();
  const std::size_t c = static_cast<std::size_t>(side / 2) * side + side / 2;
  const double h = m.spacing();
  std::vector<double> ux(n, 0.0), uy(n, 0.0), fx, fy;
  // K_cj columns (2 x 2 per particle j)
  std::vector<double> k(4 * n);
  for (std::size_t j = 0; j < n; ++j)
    for (int comp = 0; comp < 2; ++comp) {
      (comp == 0 ? ux : uy)[j] = 1.0;
      solver::internal_forces(m, ux, uy, fx, fy, solver::Strain::linearised);
      (comp == 0 ? ux : uy)[j] = 0.0;
      k[4 * j + 0 + comp] = -fx[c];  // row x, column comp
      k[4 * j + 2 + comp] = -fy[c];
    }
  const double mass = 1.0 / m.inv_mass[c];
  const solver::Material mat = rock();
  const double vs = mat.vs, vp = mat.vp;
  PhaseErrors out{};
  for (int wave = 0; wave < 2; ++wave) {
    const double v = wave == 0 ? vp : vs;
    // the same frequency for both waves: omega = 2 pi vs / (ppw_s h)
    const double kk = 2.0 * 3.14159265358979 * vs / (ppw_s * h) / v;
    const double kx = kk * std::cos(angle), ky = kk * std::sin(angle);
    std::complex<double> d[4] = {};
    for (std::size_t j = 0; j < n; ++j) {
      const std::complex<double> ph =
          std::polar(1.0, kx * (m.ref_x[j] - m.ref_x[c]) + ky * (m.ref_y[j] - m.ref_y[c]));
      for (int q = 0; q < 4; ++q) d[q] += k[4 * j + q] * ph;
    }
    // eigenvalues of the Hermitian 2x2 matrix (d + d^H) / 2
    const double a = d[0].real(), b = d[3].real();
    const std::complex<double> off = 0.5 * (d[1] + std::conj(d[2]));
    const double mean = 0.5 * (a + b), rad = std::hypot(0.5 * (a - b), std::abs(off));
    const double lo = (mean - rad) / mass, hi = (mean + rad) / mass;
    const double c_num = std::sqrt(wave == 0 ? hi : lo) / kk;
    (wave == 0 ? out.p : out.s) = c_num / v - 1.0;
  }
  return out;
}

}  // namespace

TEST(Stabiliser, DispersionFreeCoefficientsMatchAnIndependentDerivation) {
  // From a separate symbolic derivation (the O(h^2) energy density must be a divergence):
  // mps weight, r_e = 1.9 h, lambda = mu (Poisson 0.25).
  const auto k = solver::dispersion_free_coefficients(WeightFunction::mps, 1.9, 1.0);
  EXPECT_NEAR(k.axis_l, 1.580897, 2e-6);
  EXPECT_NEAR(k.axis_t, 0.099416, 2e-6);
  EXPECT_NEAR(k.diag_l, 1.397814, 2e-6);
  EXPECT_NEAR(k.diag_t, 0.282499, 2e-6);
  // Linear in lambda/mu: Poisson 0.4 (lambda = 4 mu) from the Bloch fit of the same operator.
  const auto k4 = solver::dispersion_free_coefficients(WeightFunction::mps, 1.9, 4.0);
  EXPECT_NEAR(k4.axis_l, 3.3222, 2e-4);
  EXPECT_NEAR(k4.axis_t, -0.3815, 2e-4);
  EXPECT_NEAR(k4.diag_l, 2.8644, 2e-4);
  EXPECT_NEAR(k4.diag_t, 0.0761, 2e-4);
  EXPECT_THROW(solver::dispersion_free_coefficients(WeightFunction::mps, 2.5, 1.0), InputError);
}

TEST(Stabiliser, ForcesAreMinusTheGradientOfTheEnergy) {
  // Irregular particles (explicit pairs, free boundary, corners, random volumes) and a lattice
  // with random volumes and two materials of different Poisson ratio (the interior stencil path,
  // neighbours with different coefficients), small and finite strain.
  auto lattice = lattice_box(12, 10, 1.0);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0), vol(0.7, 1.3);
  for (std::size_t i = 0; i < lattice.size(); ++i) {
    lattice.volume[i] = vol(rng);
    lattice.material[i] = u(rng) > 0 ? 1 : 0;
  }
  const std::vector<solver::Material> mats = {rock(), {"soft", 2000.0, 800.0, 2000.0}};
  const particles::ParticleSet block = irregular_block(9, 8, 1.0, 0.25);
  for (const particles::ParticleSet* set :
       std::initializer_list<const particles::ParticleSet*>{&lattice, &block})
    for (bool nonlinear : {false, true}) {
      const solver::HpmModel m(*set, mats, params(solver::Stabiliser::dispersion_free, nonlinear));
      if (set == &lattice) {
        ASSERT_GT(m.n_regular(), 70u);
      }
      std::vector<double> ux(m.size()), uy(m.size());
      const double amp = nonlinear ? 0.05 : 0.01;
      for (std::size_t i = 0; i < m.size(); ++i) {
        ux[i] = 0.05 * m.ref_y[i] + amp * u(rng);
        uy[i] = -0.03 * m.ref_x[i] + amp * u(rng);
      }
      double fmax = 0.0;
      const double worst = gradient_mismatch(m, ux, uy, fmax);
      EXPECT_LT(worst, 1e-6 * fmax) << (set == &lattice ? "lattice" : "irregular")
                                    << " nonlinear " << nonlinear;
    }
}

TEST(Stabiliser, VanishesForAffineMotion) {
  // Its energy is zero and the forces are the elastic ones alone (Kondo's term switched off).
  const particles::ParticleSet ps = irregular_block(14, 12, 1.0, 0.25);
  const particles::ParticleSet box = lattice_box(14, 12, 1.0);
  for (const particles::ParticleSet* set : {&ps, &box}) {
    const solver::HpmModel df(*set, {rock()}, params(solver::Stabiliser::dispersion_free));
    solver::HpmParameters off = params(solver::Stabiliser::kondo);
    off.artificial_force_ratio = 0.0;
    const solver::HpmModel plain(*set, {rock()}, off);
    std::vector<double> ux(df.size()), uy(df.size()), f1x, f1y, f0x, f0y;
    for (std::size_t i = 0; i < df.size(); ++i) {
      ux[i] = 0.02 * df.ref_x[i] - 0.01 * df.ref_y[i] + 0.3;
      uy[i] = 0.015 * df.ref_x[i] + 0.03 * df.ref_y[i] - 0.2;
    }
    solver::internal_forces(df, ux, uy, f1x, f1y);
    solver::internal_forces(plain, ux, uy, f0x, f0y);
    double diff = 0.0;
    for (std::size_t i = 0; i < ux.size(); ++i)
      diff = std::max({diff, std::fabs(f1x[i] - f0x[i]), std::fabs(f1y[i] - f0y[i])});
    EXPECT_GT(max_abs(f0x), 1e-3 * rock().young());
    EXPECT_LT(diff, 1e-12 * rock().young());
    solver::HpmScratch s;
    EXPECT_LT(std::fabs(solver::strain_energy(df, ux.data(), uy.data(), s).artificial),
              1e-20 * rock().young());
  }
}

TEST(Stabiliser, LatticeStencilPathAgreesWithExplicitPairs) {
  const auto ps = lattice_box(30, 20, 1.0);
  std::vector<std::size_t> perm;
  const auto sh = hpmseis::testing::shuffled(ps, perm);
  const solver::HpmModel fast(ps, {rock()}, params(solver::Stabiliser::dispersion_free));
  const solver::HpmModel generic(sh, {rock()}, params(solver::Stabiliser::dispersion_free));
  ASSERT_GT(fast.n_regular(), 500u);
  ASSERT_LT(generic.n_regular(), 20u);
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
  EXPECT_NEAR(e1.artificial, e2.artificial, 1e-12 * e1.artificial);
  EXPECT_GT(e1.artificial, 1e-3 * e1.elastic);  // the stabiliser is live on random motion
}

TEST(Stabiliser, ResultsAreBitwiseIdenticalForOneAndTwoThreads) {
  const particles::ParticleSet ps = irregular_block(60, 50, 1.0, 0.2);
  const particles::ParticleSet box = lattice_box(70, 60, 1.0);
  for (const particles::ParticleSet* set : {&ps, &box}) {
    const solver::HpmModel m(*set, {rock()}, params(solver::Stabiliser::dispersion_free));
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
    EXPECT_EQ(0, std::memcmp(&e1.artificial, &e2.artificial, sizeof(double)));
  }
}

TEST(Stabiliser, DispersionFreeLatticeIsFourthOrderInPhaseVelocity) {
  // The project's kernel linearised by probing a 15 x 15 lattice (the centre particle's force
  // depends on particles within 2 r_e = 3.8 h, all interior): P and S phase errors at the same
  // frequency, 18.5 and 37 points per S wavelength, along an axis, at 22.5 and 45 degrees.
  const int side = 15;
  const auto ps = lattice_box(side, side, 1.0);
  const solver::HpmModel df(ps, {rock()}, params(solver::Stabiliser::dispersion_free));
  solver::HpmParameters kp = params(solver::Stabiliser::kondo);
  const solver::HpmModel kondo(ps, {rock()}, kp);
  double worst18 = 0.0, worst37 = 0.0, best_ratio = 1e9, kondo18 = 0.0;
  for (double angle : {0.0, 0.3926990817, 0.7853981634}) {
    const PhaseErrors a = lattice_phase_errors(df, side, 18.5, angle);
    const PhaseErrors b = lattice_phase_errors(df, side, 37.0, angle);
    const PhaseErrors k = lattice_phase_errors(kondo, side, 18.5, angle);
    worst18 = std::max({worst18, std::fabs(a.p), std::fabs(a.s)});
    worst37 = std::max({worst37, std::fabs(b.p), std::fabs(b.s)});
    best_ratio = std::min({best_ratio, std::fabs(a.p / b.p), std::fabs(a.s / b.s)});
    kondo18 = std::max({kondo18, std::fabs(k.p), std::fabs(k.s)});
  }
  // Measured: worst 8.36e-5 at 18.5, 5.35e-6 at 37, smallest ratio 15.63; Kondo (E_hat =
  // 0.5 E) 5.05e-3 (P at 45 degrees), 60 times more.
  EXPECT_LT(worst18, 1.0e-4);
  EXPECT_LT(worst37, 6.5e-6);
  EXPECT_GT(best_ratio, 15.0);  // fourth order: 2^4 = 16
  EXPECT_GT(kondo18, 4.5e-3);   // the paper's stabiliser, for comparison
  EXPECT_LT(kondo18, 5.5e-3);
}
