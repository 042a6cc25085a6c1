// The Q4 finite-element reference: element matrices, patch test, masses, dedupe, the stability
// bound, energy conservation and source work, reciprocity, thread independence, point location
// and input errors. Meshes come from tests/support/quad_grid.hpp.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "solver/fem/fem_model.hpp"
#include "solver/fem/fem_simulation.hpp"
#include "tests/support/quad_grid.hpp"

using namespace hpmseis;
using namespace hpmseis::solver;
using namespace hpmseis::solver::fem;
using hpmseis::testing::quad_grid;
using hpmseis::testing::QuadGridOptions;

namespace {

const Material kRock{"rock", 4000.0, 2310.0, 2700.0};
const Material kSoft{"soft", 1500.0, 600.0, 1900.0};

/// A smooth vertical distortion that keeps the elements convex (up to 0.3 h).
QuadGridOptions distorted(double h, double lx, double ly) {
  QuadGridOptions o;
  o.shift_y = [=](double x, double y) {
    return 0.3 * h * std::sin(2.7 * x / lx + 0.4) * std::cos(1.9 * y / ly + 0.2) +
           0.1 * h * std::sin(17.0 * x / lx) * std::sin(13.0 * y / ly);
  };
  return o;
}

const double* element_k(const FemModel& m, std::size_t e) {
  return m.matrices.data() + 64 * static_cast<std::size_t>(m.element_matrix[e]);
}

/// Assembled f = K u from the model's element matrices (independent of FemSimulation).
void assembled_force(const FemModel& m, const std::vector<double>& u, std::vector<double>& f) {
  f.assign(2 * m.n_nodes(), 0.0);
  for (std::size_t e = 0; e < m.n_elements(); ++e) {
    const double* k = element_k(m, e);
    for (std::size_t a = 0; a < 8; ++a) {
      const auto ia = static_cast<std::size_t>(m.quads[4 * e + a / 2]);
      for (std::size_t b = 0; b < 8; ++b) {
        const auto ib = static_cast<std::size_t>(m.quads[4 * e + b / 2]);
        f[2 * ia + a % 2] += k[8 * a + b] * u[2 * ib + b % 2];
      }
    }
  }
}

class NullObserver : public Observer {
 public:
  void samples(double, const std::vector<ReceiverSample>&) override {}
};

/// Smooth initial velocity on a block: a Gaussian bump moving in x and y.
void smooth_velocity(const FemModel& m, double cx, double cy, double width,
                     std::vector<double>& vx, std::vector<double>& vy) {
  vx.resize(m.n_nodes());
  vy.resize(m.n_nodes());
  for (std::size_t i = 0; i < m.n_nodes(); ++i) {
    const double r2 = ((m.x[i] - cx) * (m.x[i] - cx) + (m.y[i] - cy) * (m.y[i] - cy)) /
                      (width * width);
    vx[i] = 0.01 * std::exp(-r2);
    vy[i] = -0.006 * std::exp(-r2);
  }
}

}  // namespace

TEST(FemElement, StiffnessIsSymmetricWithRigidBodyModesInItsNullSpace) {
  // One distorted convex element.
  mesher::QuadMesh mesh;
  mesh.x = {0.3, 2.1, 2.4, -0.2};
  mesh.y = {-0.1, 0.2, 1.9, 1.4};
  mesh.quads = {0, 1, 2, 3};
  mesh.material = {0};
  const FemModel m(mesh, {kRock});
  ASSERT_EQ(m.matrices.size(), 64u);
  const double* k = m.matrices.data();
  double kmax = 0.0;
  for (int i = 0; i < 64; ++i) kmax = std::max(kmax, std::fabs(k[i]));
  for (int r = 0; r < 8; ++r) {
    EXPECT_GT(k[9 * r], 0.0) << "diagonal " << r;
    for (int c = 0; c < 8; ++c) EXPECT_EQ(k[8 * r + c], k[8 * c + r]) << r << "," << c;
  }
  // Translations and the infinitesimal rotation (-y, x) give no force.
  double modes[3][8];
  for (int a = 0; a < 4; ++a) {
    modes[0][2 * a] = 1.0, modes[0][2 * a + 1] = 0.0;
    modes[1][2 * a] = 0.0, modes[1][2 * a + 1] = 1.0;
    modes[2][2 * a] = -mesh.y[static_cast<std::size_t>(a)];
    modes[2][2 * a + 1] = mesh.x[static_cast<std::size_t>(a)];
  }
  for (int mode = 0; mode < 3; ++mode)
    for (int r = 0; r < 8; ++r) {
      double f = 0.0;
      for (int c = 0; c < 8; ++c) f += k[8 * r + c] * modes[mode][c];
      EXPECT_LT(std::fabs(f), 1e-12 * kmax * 3.0) << "mode " << mode << " row " << r;
    }
  // ... and a stretch does (the element is not singular beyond the rigid modes).
  double f0 = 0.0;
  for (int c = 0; c < 8; ++c) f0 += k[c] * (c % 2 == 0 ? mesh.x[static_cast<std::size_t>(c / 2)] : 0.0);
  EXPECT_GT(std::fabs(f0), 1e-3 * kmax);
}

TEST(FemElement, PatchTestLinearFieldOnADistortedMesh) {
  const int nx = 7, ny = 6;
  const double h = 2.0;
  const FemModel m(quad_grid(nx, ny, h, 10.0, -20.0, distorted(h, nx * h, ny * h)), {kRock});
  // u = (a x + b y, c x + d y): constant strain and stress.
  const double a = 1e-4, b = -3e-5, c = 2e-5, d = -7e-5;
  std::vector<double> u(2 * m.n_nodes());
  for (std::size_t i = 0; i < m.n_nodes(); ++i) {
    u[2 * i] = a * m.x[i] + b * m.y[i];
    u[2 * i + 1] = c * m.x[i] + d * m.y[i];
  }
  const double lam = kRock.lambda(), mu = kRock.mu();
  const double sxx = (lam + 2 * mu) * a + lam * d, syy = lam * a + (lam + 2 * mu) * d,
               sxy = mu * (b + c);
  // Expected nodal forces: the traction sigma n on every element edge, half to each end;
  // interior edges cancel (they appear twice with opposite normals), leaving the boundary.
  std::vector<double> expected(2 * m.n_nodes(), 0.0);
  for (std::size_t e = 0; e < m.n_elements(); ++e)
    for (std::size_t k = 0; k < 4; ++k) {
      const auto i = static_cast<std::size_t>(m.quads[4 * e + k]);
      const auto j = static_cast<std::size_t>(m.quads[4 * e + (k + 1) % 4]);
      const double nx_l = m.y[j] - m.y[i], ny_l = -(m.x[j] - m.x[i]);  // outward normal * L
      const double tx = sxx * nx_l + sxy * ny_l, ty = sxy * nx_l + syy * ny_l;
      for (std::size_t n : {i, j}) {
        expected[2 * n] += 0.5 * tx;
        expected[2 * n + 1] += 0.5 * ty;
      }
    }
  std::vector<double> f;
  assembled_force(m, u, f);
  const double scale = std::max(std::fabs(sxx), std::max(std::fabs(syy), std::fabs(sxy))) * h;
  int interior = 0;
  double worst_interior = 0.0, worst_boundary = 0.0;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const std::size_t n = hpmseis::testing::grid_node(nx, i, j);
      const bool inside = i > 0 && i < nx && j > 0 && j < ny;
      for (int comp = 0; comp < 2; ++comp) {
        const double err = std::fabs(f[2 * n + comp] - expected[2 * n + comp]) / scale;
        if (inside) {
          worst_interior = std::max(worst_interior, std::fabs(f[2 * n + comp]) / scale);
        } else {
          worst_boundary = std::max(worst_boundary, err);
        }
      }
      interior += inside;
    }
  std::printf("patch test: %d interior nodes, max |f| / (sigma h) %.2e; boundary traction "
              "error %.2e\n",
              interior, worst_interior, worst_boundary);
  EXPECT_LT(worst_interior, 1e-10);
  EXPECT_LT(worst_boundary, 1e-10);
  // The mesh is really distorted: not one shared matrix.
  EXPECT_EQ(m.matrices.size(), 64 * m.n_elements());
}

TEST(FemModel, LumpedMassesSumToDensityTimesArea) {
  const int nx = 9, ny = 5;
  const double h = 1.5;
  QuadGridOptions o = distorted(h, nx * h, ny * h);
  o.material = [](double x, double) { return x < 5.0 ? 0 : 1; };
  const FemModel m(quad_grid(nx, ny, h, 0.0, 0.0, o), {kRock, kSoft});
  double expected = 0.0;
  for (std::size_t e = 0; e < m.n_elements(); ++e) {
    double area = 0.0;  // shoelace
    for (std::size_t k = 0; k < 4; ++k) {
      const auto i = static_cast<std::size_t>(m.quads[4 * e + k]);
      const auto j = static_cast<std::size_t>(m.quads[4 * e + (k + 1) % 4]);
      area += 0.5 * (m.x[i] * m.y[j] - m.x[j] * m.y[i]);
    }
    expected += (m.material[e] == 0 ? kRock.rho : kSoft.rho) * area;
  }
  double total = 0.0;
  for (double im : m.inv_mass) {
    EXPECT_GT(im, 0.0);
    total += 1.0 / im;
  }
  EXPECT_NEAR(total / expected, 1.0, 1e-12);
}

TEST(FemModel, StructuredTwoMaterialMeshStoresOneMatrixPerMaterial) {
  // Offsets from a far origin add rounding noise to the corner offsets.
  const int nx = 40, ny = 30;
  QuadGridOptions o;
  o.material = [](double, double y) { return y < -1012.0 ? 1 : 0; };
  const FemModel m(quad_grid(nx, ny, 0.7, 3001.3, -1020.1, o), {kRock, kSoft});
  EXPECT_EQ(m.n_elements(), static_cast<std::size_t>(nx * ny));
  EXPECT_EQ(m.matrices.size(), 2u * 64u);
  EXPECT_NE(m.element_matrix.front(), m.element_matrix.back());
  EXPECT_NEAR(m.min_edge, 0.7, 1e-9);
  EXPECT_EQ(m.vp_max, kRock.vp);
  // Node -> element incidence: 4 slots per element, each slot pointing back at its node.
  ASSERT_EQ(m.node_begin.size(), m.n_nodes() + 1);
  EXPECT_EQ(m.node_begin.back(), static_cast<std::int64_t>(4 * m.n_elements()));
  for (std::size_t i = 0; i < m.n_nodes(); ++i) {
    const auto n = m.node_begin[i + 1] - m.node_begin[i];
    EXPECT_TRUE(n >= 1 && n <= 4);
    for (auto k = m.node_begin[i]; k < m.node_begin[i + 1]; ++k)
      EXPECT_EQ(m.quads[static_cast<std::size_t>(m.node_slot[static_cast<std::size_t>(k)])],
                static_cast<std::int32_t>(i));
  }
  EXPECT_GT(m.memory_bytes(), m.n_nodes() * 3 * sizeof(double));
}

namespace {

/// omega_max of the assembled M^-1 K: the largest eigenvalue of the dense symmetric
/// M^-1/2 K M^-1/2 by cyclic Jacobi rotations (small meshes only).
double global_omega_max(const FemModel& m) {
  const std::size_t n = 2 * m.n_nodes();
  std::vector<double> a(n * n, 0.0), u(n, 0.0), f;
  for (std::size_t c = 0; c < n; ++c) {  // column c of K times the scaling
    std::fill(u.begin(), u.end(), 0.0);
    u[c] = std::sqrt(m.inv_mass[c / 2]);
    assembled_force(m, u, f);
    for (std::size_t r = 0; r < n; ++r) a[r * n + c] = f[r] * std::sqrt(m.inv_mass[r / 2]);
  }
  for (int sweep = 0; sweep < 30; ++sweep) {
    double off = 0.0, diag = 0.0;
    for (std::size_t p = 0; p < n; ++p) {
      diag += a[p * n + p] * a[p * n + p];
      for (std::size_t q = p + 1; q < n; ++q) off += a[p * n + q] * a[p * n + q];
    }
    if (off < 1e-24 * diag) break;
    for (std::size_t p = 0; p < n; ++p)
      for (std::size_t q = p + 1; q < n; ++q) {
        const double apq = a[p * n + q];
        if (std::fabs(apq) < 1e-300) continue;
        const double theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
        const double t = (theta >= 0 ? 1.0 : -1.0) /
                         (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (std::size_t k = 0; k < n; ++k) {  // columns p, q
          const double akp = a[k * n + p], akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (std::size_t k = 0; k < n; ++k) {  // rows p, q
          const double apk = a[p * n + k], aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
      }
  }
  double lambda = 0.0;
  for (std::size_t p = 0; p < n; ++p) lambda = std::max(lambda, a[p * n + p]);
  return std::sqrt(lambda);
}

}  // namespace

TEST(FemModel, ElementOmegaBoundIsAboveTheGlobalOmegaMax) {
  // The element bound is safe (>= the global omega_max) but pessimistic: for square elements
  // (this rock) the bound gives dt <= 0.866 h / vp while the assembled block is stable up to
  // about h / vp (measured ratio 1.149; the brief's hope of ~10 % does not hold for Q4 with
  // 2 x 2 Gauss and lumped mass). The 16 % ceiling catches a bound that got looser.
  {
    const FemModel m(quad_grid(12, 9, 1.0, 0.0, 0.0), {kRock});
    const double w = global_omega_max(m);
    std::printf("structured: omega bound %.6g, global omega_max %.6g (ratio %.4f)\n",
                m.omega_max_bound, w, m.omega_max_bound / w);
    EXPECT_GE(m.omega_max_bound, w);
    EXPECT_LE(m.omega_max_bound, 1.16 * w);
  }
  {
    QuadGridOptions o = distorted(1.0, 12.0, 9.0);
    o.material = [](double x, double) { return x < 6.0 ? 0 : 1; };
    const FemModel m(quad_grid(12, 9, 1.0, 0.0, 0.0, o), {kRock, kSoft});
    const double w = global_omega_max(m);
    std::printf("distorted, 2 materials: omega bound %.6g, global omega_max %.6g (ratio %.4f)\n",
                m.omega_max_bound, w, m.omega_max_bound / w);
    EXPECT_GE(m.omega_max_bound, w);
  }
}

namespace {

/// Max of H / H0 over `steps` steps from a random initial velocity with time step dt.
double energy_growth(const FemModel& m, double dt, int steps) {
  TimeSettings ts;
  ts.dt = dt;
  ts.duration = steps * dt;
  ts.allow_unstable = true;
  FemSimulation sim(m, {}, {}, ts);
  std::vector<double> vx(m.n_nodes()), vy(m.n_nodes());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> r(-1.0, 1.0);
  for (std::size_t i = 0; i < m.n_nodes(); ++i) vx[i] = r(rng), vy[i] = r(rng);
  sim.set_initial_velocity(vx, vy);
  const double h0 = sim.energy().total();
  double worst = 1.0;
  for (int k = 0; k < steps; ++k) {
    sim.step();
    if (k % 10 == 9) {
      const double h = sim.energy().total();
      worst = std::isfinite(h) ? std::max(worst, h / h0) : 1e300;
    }
  }
  return worst;
}

}  // namespace

TEST(FemSimulation, StableJustBelowTheLimitAndUnstableJustAbove) {
  // Central differences are stable for dt < 2 / omega_max of the assembled M^-1 K; the
  // element bound gives a dt limit at or below that.
  QuadGridOptions o = distorted(1.0, 12.0, 9.0);
  o.material = [](double x, double) { return x < 6.0 ? 0 : 1; };
  const FemModel m(quad_grid(12, 9, 1.0, 0.0, 0.0, o), {kRock, kSoft});
  const double limit_bound = 2.0 / m.omega_max_bound, limit_global = 2.0 / global_omega_max(m);
  const double at_bound = energy_growth(m, 0.99 * limit_bound, 3000);
  const double below = energy_growth(m, 0.99 * limit_global, 3000);
  const double above = energy_growth(m, 1.05 * limit_global, 3000);
  std::printf("dt limit %.5g s (element bound), %.5g s (global omega_max); max H / H0 over 3000 "
              "steps: %.4g at 0.99 x bound limit, %.4g at 0.99 x global, %.4g at 1.05 x global\n",
              limit_bound, limit_global, at_bound, below, above);
  EXPECT_LE(limit_bound, limit_global);
  // Bounded: the energy with synchronised velocities oscillates (by up to 1 / (1 - (w dt / 2)^2)
  // for a mode near the limit, which holds a small share of H here) but does not grow.
  EXPECT_LT(at_bound, 10.0);
  EXPECT_LT(below, 10.0);
  EXPECT_GT(above, 1e6);     // the top mode grows ~1.9x per step
}

TEST(FemSimulation, DtLimitAndCourantFromTheMesh) {
  const FemModel m(quad_grid(10, 10, 2.0, 0.0, 0.0), {kRock});
  TimeSettings ts;
  ts.duration = 0.01;
  FemSimulation sim(m, {}, {}, ts);
  const TimeStepInfo& info = sim.time_step();
  EXPECT_DOUBLE_EQ(info.stability.dt_limit, 2.0 / m.omega_max_bound);
  EXPECT_LE(info.dt, 0.8 * info.stability.dt_limit * (1 + 1e-12));
  EXPECT_NEAR(info.dt * static_cast<double>(info.n_steps), 0.01, 1e-12);
  EXPECT_EQ(info.spacing, 2.0);
  std::printf("square Q4 (lumped): dt limit %.5g s = %.4f h / vp; %s\n", info.stability.dt_limit,
              info.courant_limit(), info.stability.method.c_str());
  // A user dt above the limit is refused, naming the mesh.
  ts.dt = 1.01 * info.stability.dt_limit;
  try {
    FemSimulation bad(m, {}, {}, ts);
    FAIL() << "dt above the limit accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stability limit"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mesh"), std::string::npos) << e.what();
  }
}

namespace {

double max_energy_error(const FemModel& m, double dt, int steps) {
  TimeSettings ts;
  ts.dt = dt;
  ts.duration = steps * dt;
  FemSimulation sim(m, {}, {}, ts);
  std::vector<double> vx, vy;
  smooth_velocity(m, 12.0, 9.0, 4.0, vx, vy);
  sim.set_initial_velocity(vx, vy);
  const double h0 = sim.energy().total();
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    sim.step();
    const EnergyRecord e = sim.energy();
    worst = std::max(worst, std::fabs(e.total() - h0) / h0);
    EXPECT_EQ(e.source_work, 0.0);
  }
  return worst;
}

}  // namespace

TEST(FemSimulation, ClosedFreeBlockConservesEnergySecondOrderInDt) {
  const FemModel m(quad_grid(24, 18, 1.0, 0.0, 0.0, distorted(1.0, 24.0, 18.0)), {kRock});
  const double dt = 0.5 * 2.0 / m.omega_max_bound;
  const double e1 = max_energy_error(m, dt, 10000), e2 = max_energy_error(m, 0.5 * dt, 10000);
  std::printf("closed block, 1e4 steps: max |H - H0| / H0 = %.3e (dt), %.3e (dt/2), ratio %.2f\n",
              e1, e2, e1 / e2);
  EXPECT_LT(e1, 1e-2);
  EXPECT_GT(e1, 1e-8);  // a real integrator error, not a frozen field
  EXPECT_NEAR(e1 / e2, 4.0, 0.6);
}

TEST(FemSimulation, SourceWorkBalancesTheEnergyOfARickerForce) {
  const FemModel m(quad_grid(60, 60, 2.0, 0.0, -120.0, distorted(2.0, 120.0, 120.0)), {kRock});
  PointSource src;
  src.position = {61.3, -58.7};
  src.direction = {0.6, 0.8};
  src.amplitude = 1e6;
  src.wavelet = {WaveletType::ricker, 50.0, 0.024};
  double errors[2];
  for (int pass = 0; pass < 2; ++pass) {
    TimeSettings ts;
    ts.duration = 0.05;  // the pulse is over at 0.048 s; waves stay inside the block
    ts.safety = pass == 0 ? 0.8 : 0.4;
    ts.energy_every = 1;
    FemSimulation sim(m, {src}, {}, ts);
    NullObserver obs;
    const RunResult r = sim.run(obs);
    const EnergyRecord e = sim.energy();
    errors[pass] = r.energy_balance_error;
    std::printf("Ricker force, dt = %.3g s: H = %.5g J/m, W = %.5g J/m, max |H - W| / max = %.3e\n",
                sim.time_step().dt, e.total(), e.source_work, r.energy_balance_error);
    EXPECT_GT(e.source_work, 0.0);
    EXPECT_NEAR(e.total() / e.source_work, 1.0, 1e-2);
  }
  EXPECT_LT(errors[0], 5e-3);
  EXPECT_LT(errors[1], 0.5 * errors[0]);  // the balance error is the integrator's O(dt^2)
}

namespace {

std::vector<ReceiverSample> trace(const FemModel& m, Vec2 source, Vec2 direction, Vec2 receiver,
                                  const TimeSettings& ts) {
  PointSource src;
  src.position = source;
  src.direction = direction;
  src.amplitude = 1e6;
  src.wavelet = {WaveletType::ricker, 60.0, 0.02};
  FemSimulation sim(m, {src}, {{"R", receiver}}, ts);
  std::vector<ReceiverSample> out;
  for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
    sim.step();
    out.push_back(sim.sample_receivers()[0]);
  }
  return out;
}

}  // namespace

TEST(FemSimulation, ReciprocityOfTheDiscreteGreensFunction) {
  QuadGridOptions o = distorted(2.0, 100.0, 80.0);
  o.material = [](double x, double y) { return x + 0.5 * y < 40.0 ? 1 : 0; };
  const FemModel m(quad_grid(50, 40, 2.0, 0.0, -80.0, o), {kRock, kSoft});
  TimeSettings ts;
  ts.duration = 0.04;
  const Vec2 a{23.7, -31.1}, b{71.2, -52.9};
  const auto ab = trace(m, a, {1.0, 0.0}, b, ts);  // G_yx(B, A): x force at A, vy at B
  const auto ba = trace(m, b, {0.0, 1.0}, a, ts);  // G_xy(A, B): y force at B, vx at A
  double peak = 0.0, diff = 0.0;
  for (std::size_t k = 0; k < ab.size(); ++k) {
    peak = std::max(peak, std::fabs(ab[k].vy));
    diff = std::max(diff, std::fabs(ab[k].vy - ba[k].vx));
  }
  std::printf("reciprocity: peak %.4g m/s, max |G_yx(B,A) - G_xy(A,B)| / peak %.2e\n", peak,
              diff / peak);
  EXPECT_GT(peak, 1e-6);
  EXPECT_LT(diff / peak, 1e-9);
}

class FemThreads : public ::testing::TestWithParam<ForceStorage> {};

TEST_P(FemThreads, OneAndTwoThreadsGiveBitwiseIdenticalResults) {
  // 18700 elements: two chunks of the fused step; both ways of applying K.
  const FemModel m(quad_grid(170, 110, 1.0, 0.0, -60.0, distorted(1.0, 170.0, 110.0)), {kRock},
                   GetParam());
  EXPECT_EQ(m.assembled(), GetParam() == ForceStorage::assembled);
  auto run = [&](int threads, std::vector<double>& ux, std::vector<ReceiverSample>& s,
                 EnergyRecord& e) {
    omp_set_num_threads(threads);
    PointSource src;
    src.position = {140.3, -30.2};
    src.amplitude = 1e6;
    src.wavelet = {WaveletType::ricker, 100.0, 0.012};
    Sponge sponge;
    for (std::size_t i = 0; i < m.n_nodes(); ++i)
      if (m.x[i] > 160.0) {
        sponge.node.push_back(static_cast<std::int32_t>(i));
        sponge.gamma.push_back(50.0 * (m.x[i] - 160.0));
      }
    TimeSettings ts;
    ts.duration = 0.02;
    FemSimulation sim(m, {src}, {{"R", {152.0, -22.0}}}, ts, sponge);
    for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
      sim.step();
      s.push_back(sim.sample_receivers()[0]);
    }
    e = sim.energy();
    const FieldView f = sim.fields();
    ux.assign(f.ux, f.ux + f.n);
  };
  std::vector<double> u1, u2;
  std::vector<ReceiverSample> s1, s2;
  EnergyRecord e1, e2;
  const int threads_before = omp_get_max_threads();
  run(1, u1, s1, e1);
  run(2, u2, s2, e2);
  omp_set_num_threads(threads_before);
  ASSERT_EQ(u1.size(), u2.size());
  EXPECT_EQ(std::memcmp(u1.data(), u2.data(), u1.size() * sizeof(double)), 0);
  ASSERT_EQ(s1.size(), s2.size());
  EXPECT_EQ(std::memcmp(s1.data(), s2.data(), s1.size() * sizeof(ReceiverSample)), 0);
  EXPECT_EQ(e1.kinetic, e2.kinetic);
  EXPECT_EQ(e1.elastic, e2.elastic);
  EXPECT_EQ(e1.sponge_loss, e2.sponge_loss);
  EXPECT_GT(e1.sponge_loss, 0.0);
  EXPECT_GT(std::fabs(s1.back().vx) + std::fabs(s1.back().vy), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Fem, FemThreads,
                         ::testing::Values(ForceStorage::element, ForceStorage::assembled));

TEST(FemModel, AutomaticStorageAssemblesOnlyMostlyDistinctMeshes) {
  QuadGridOptions o;
  o.material = [](double x, double) { return x < 5.0 ? 0 : 1; };
  EXPECT_FALSE(FemModel(quad_grid(10, 8, 1.0, 0.0, 0.0, o), {kRock, kSoft}).assembled());
  const FemModel d(quad_grid(10, 8, 1.0, 0.0, 0.0, distorted(1.0, 10.0, 8.0)), {kRock});
  EXPECT_TRUE(d.assembled());
  EXPECT_GT(d.memory_bytes(),
            FemModel(quad_grid(10, 8, 1.0, 0.0, 0.0, distorted(1.0, 10.0, 8.0)), {kRock},
                     ForceStorage::element)
                .memory_bytes());
}

TEST(FemModel, AssembledStiffnessIsTheSumOfTheElementMatrices) {
  // Row i of the symmetric block storage (lower blocks as transposes of stored upper ones)
  // against the element-by-element K u of the same model, on a distorted two-material mesh.
  QuadGridOptions o = distorted(1.0, 9.0, 7.0);
  o.material = [](double x, double) { return x < 4.0 ? 0 : 1; };
  const FemModel m(quad_grid(9, 7, 1.0, 0.0, 0.0, o), {kRock, kSoft}, ForceStorage::assembled);
  ASSERT_TRUE(m.assembled());
  ASSERT_EQ(m.k_begin.size(), m.n_nodes() + 1);
  ASSERT_EQ(m.k_lower_begin.size(), m.n_nodes() + 1);
  // Interior nodes couple to 9 nodes: 5 stored (j >= i, the diagonal first), 4 referenced.
  const std::size_t interior = hpmseis::testing::grid_node(9, 4, 3);
  EXPECT_EQ(m.k_begin[interior + 1] - m.k_begin[interior], 5);
  EXPECT_EQ(m.k_lower_begin[interior + 1] - m.k_lower_begin[interior], 4);
  EXPECT_EQ(m.k_col[static_cast<std::size_t>(m.k_begin[interior])],
            static_cast<std::int32_t>(interior));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> r(-1.0, 1.0);
  std::vector<double> u(2 * m.n_nodes()), f;
  for (double& v : u) v = r(rng);
  assembled_force(m, u, f);
  double worst = 0.0, fmax = 0.0;
  for (std::size_t i = 0; i < m.n_nodes(); ++i) {
    double fx = 0.0, fy = 0.0;
    for (auto p = m.k_lower_begin[i]; p < m.k_lower_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(m.k_lower_col[static_cast<std::size_t>(p)]);
      EXPECT_LT(j, i);
      const auto ref = static_cast<std::size_t>(m.k_lower_ref[static_cast<std::size_t>(p)]);
      EXPECT_EQ(static_cast<std::size_t>(m.k_col[ref]), i);  // block (j, i) of row j
      const double* b = m.k_block.data() + 4 * ref;
      fx += b[0] * u[2 * j] + b[2] * u[2 * j + 1];
      fy += b[1] * u[2 * j] + b[3] * u[2 * j + 1];
    }
    for (auto p = m.k_begin[i]; p < m.k_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(m.k_col[static_cast<std::size_t>(p)]);
      EXPECT_GE(j, i);
      const double* b = m.k_block.data() + 4 * static_cast<std::size_t>(p);
      fx += b[0] * u[2 * j] + b[1] * u[2 * j + 1];
      fy += b[2] * u[2 * j] + b[3] * u[2 * j + 1];
    }
    worst = std::max({worst, std::fabs(fx - f[2 * i]), std::fabs(fy - f[2 * i + 1])});
    fmax = std::max({fmax, std::fabs(f[2 * i]), std::fabs(f[2 * i + 1])});
  }
  EXPECT_GT(fmax, 0.0);
  EXPECT_LT(worst, 1e-13 * fmax);
}

TEST(FemSimulation, AssembledAndElementStorageAgreeToRoundOff) {
  QuadGridOptions o = distorted(1.0, 40.0, 30.0);
  o.material = [](double x, double) { return x < 20.0 ? 0 : 1; };
  const auto mesh = quad_grid(40, 30, 1.0, 0.0, -30.0, o);
  const FemModel me(mesh, {kRock, kSoft}, ForceStorage::element);
  const FemModel ma(mesh, {kRock, kSoft}, ForceStorage::assembled);
  auto run = [](const FemModel& m, std::vector<double>& ux, std::vector<ReceiverSample>& s,
                EnergyRecord& e) {
    PointSource src;
    src.position = {12.3, -14.2};
    src.amplitude = 1e6;
    src.wavelet = {WaveletType::ricker, 300.0, 0.005};
    TimeSettings ts;
    ts.duration = 0.012;
    FemSimulation sim(m, {src}, {{"R", {30.0, -10.0}}}, ts);
    for (std::size_t k = 0; k < sim.time_step().n_steps; ++k) {
      sim.step();
      s.push_back(sim.sample_receivers()[0]);
    }
    e = sim.energy();
    const FieldView f = sim.fields();
    ux.assign(f.ux, f.ux + f.n);
  };
  std::vector<double> ue, ua;
  std::vector<ReceiverSample> se, sa;
  EnergyRecord ee, ea;
  run(me, ue, se, ee);
  run(ma, ua, sa, ea);
  ASSERT_EQ(ue.size(), ua.size());
  double umax = 0.0, du = 0.0;
  for (std::size_t i = 0; i < ue.size(); ++i) {
    umax = std::max(umax, std::fabs(ue[i]));
    du = std::max(du, std::fabs(ue[i] - ua[i]));
  }
  double vmax = 0.0, dv = 0.0;
  ASSERT_EQ(se.size(), sa.size());
  for (std::size_t k = 0; k < se.size(); ++k) {
    vmax = std::max({vmax, std::fabs(se[k].vx), std::fabs(se[k].vy)});
    dv = std::max({dv, std::fabs(se[k].vx - sa[k].vx), std::fabs(se[k].vy - sa[k].vy)});
  }
  std::printf("element vs assembled K: max |du| / max |u| %.2e, receiver %.2e\n", du / umax,
              dv / vmax);
  EXPECT_GT(umax, 0.0);
  EXPECT_GT(vmax, 0.0);
  EXPECT_LT(du, 1e-10 * umax);
  EXPECT_LT(dv, 1e-10 * vmax);
  EXPECT_NEAR(ea.elastic, ee.elastic, 1e-10 * ee.total());
  EXPECT_NEAR(ea.kinetic, ee.kinetic, 1e-10 * ee.total());
}

TEST(FemSimulation, FieldsAreTheMeshNodesAndQuads) {
  const FemModel m(quad_grid(5, 4, 1.0, 0.0, 0.0), {kRock});
  TimeSettings ts;
  ts.duration = 0.001;
  FemSimulation sim(m, {}, {}, ts);
  const FieldView f = sim.fields();
  EXPECT_EQ(f.layout, FieldView::Layout::quads);
  EXPECT_EQ(f.n, m.n_nodes());
  EXPECT_EQ(f.n_cells, m.n_elements());
  EXPECT_EQ(f.cells, m.quads.data());
  EXPECT_EQ(f.ref_x, m.x.data());
  EXPECT_GT(sim.memory_bytes(), 6 * m.n_nodes() * sizeof(double));
  EXPECT_EQ(f.div, nullptr);  // not asked
}

// Element gradients reproduce a linear velocity exactly (isoparametric Q4, distorted mesh),
// so the node averages give div v = a + d and curl v = c - b everywhere.
TEST(FemSimulation, DivergenceAndCurlAreExactForALinearVelocity) {
  QuadGridOptions distort;
  distort.shift_y = [](double x, double y) { return 0.3 * std::sin(0.9 * x) * std::sin(0.6 * y); };
  const FemModel m(quad_grid(6, 5, 2.0, 0.0, 0.0, distort), {kRock});
  TimeSettings ts;
  ts.duration = 0.001;
  FemSimulation sim(m, {}, {}, ts);
  sim.set_output_intervals(1, 1, true, true);
  const double a = 0.3, b = -0.7, c = 1.1, d = 0.4;
  std::vector<double> vx(m.n_nodes()), vy(m.n_nodes());
  for (std::size_t k = 0; k < m.n_nodes(); ++k) {
    vx[k] = a * m.x[k] + b * m.y[k];
    vy[k] = c * m.x[k] + d * m.y[k];
  }
  sim.set_initial_velocity(vx, vy);
  const FieldView f = sim.fields();
  ASSERT_NE(f.div, nullptr);
  for (std::size_t k = 0; k < f.n; ++k) {
    EXPECT_NEAR(f.div[k], a + d, 1e-12) << k;
    EXPECT_NEAR(f.curl[k], c - b, 1e-12) << k;
  }
}

TEST(FemLocate, InsideOnTheBoundarySlightlyOutsideAndFarOutside) {
  const int nx = 10, ny = 8;
  const double h = 2.0;
  const FemModel m(quad_grid(nx, ny, h, 0.0, -16.0, distorted(h, 20.0, 16.0)), {kRock});
  ElementPoint p;
  // Inside: the located natural coordinates map back onto the point.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> r(-0.95, 0.95);
  for (int trial = 0; trial < 50; ++trial) {
    const std::size_t e = static_cast<std::size_t>(trial * 7 % static_cast<int>(m.n_elements()));
    const double xi = r(rng), eta = r(rng);
    double n[4], px = 0, py = 0;
    shape_functions(xi, eta, n);
    for (std::size_t a = 0; a < 4; ++a) {
      px += n[a] * m.x[static_cast<std::size_t>(m.quads[4 * e + a])];
      py += n[a] * m.y[static_cast<std::size_t>(m.quads[4 * e + a])];
    }
    ASSERT_TRUE(locate(m, px, py, 0.1, p));
    EXPECT_EQ(p.element, e);
    EXPECT_NEAR(p.xi, xi, 1e-10);
    EXPECT_NEAR(p.eta, eta, 1e-10);
    EXPECT_EQ(p.distance, 0.0);
  }
  // On the (distorted) top boundary, halfway along the edge of element (3, ny - 1).
  const std::size_t top = 3 + static_cast<std::size_t>(nx * (ny - 1));
  const auto c2 = static_cast<std::size_t>(m.quads[4 * top + 2]);
  const auto c3 = static_cast<std::size_t>(m.quads[4 * top + 3]);
  const double mx = 0.5 * (m.x[c2] + m.x[c3]), my = 0.5 * (m.y[c2] + m.y[c3]);
  ASSERT_TRUE(locate(m, mx, my, 0.1, p));
  EXPECT_EQ(p.element, top);
  EXPECT_NEAR(p.eta, 1.0, 1e-9);
  EXPECT_NEAR(p.xi, 0.0, 1e-9);
  EXPECT_LT(p.distance, 1e-9);
  // Slightly above it: projected onto the edge.
  const double ex = m.x[c2] - m.x[c3], ey = m.y[c2] - m.y[c3], len = std::hypot(ex, ey);
  const double nxo = -ey / len, nyo = ex / len;  // outward normal of the edge 2 -> 3 (ccw)
  ASSERT_TRUE(locate(m, mx + 0.05 * nxo, my + 0.05 * nyo, 0.1, p));
  EXPECT_EQ(p.element, top);
  EXPECT_NEAR(p.eta, 1.0, 1e-9);
  EXPECT_NEAR(p.xi, 0.0, 1e-9);
  EXPECT_NEAR(p.distance, 0.05, 1e-9);
  // Beyond the tolerance, and far away: not located.
  EXPECT_FALSE(locate(m, mx + 0.2 * nxo, my + 0.2 * nyo, 0.1, p));
  EXPECT_NEAR(p.distance, 0.2, 1e-9);
  EXPECT_FALSE(locate(m, 500.0, 500.0, 0.1, p));
  // Shape functions: partition of unity, nodal at the corners.
  double n[4];
  shape_functions(0.3, -0.7, n);
  EXPECT_NEAR(n[0] + n[1] + n[2] + n[3], 1.0, 1e-15);
  shape_functions(1.0, 1.0, n);
  EXPECT_EQ(n[2], 1.0);
  EXPECT_EQ(n[0] + n[1] + n[3], 0.0);
}

TEST(FemInputErrors, InvertedElementAndPointsOutsideTheMesh) {
  mesher::QuadMesh mesh = quad_grid(3, 2, 1.0, 0.0, 0.0);
  std::swap(mesh.quads[4 * 4 + 1], mesh.quads[4 * 4 + 3]);  // element 4 clockwise
  try {
    const FemModel m(mesh, {kRock});
    FAIL() << "inverted element accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("element 4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(1, 1)"), std::string::npos) << msg;  // a corner of element 4
    EXPECT_NE(msg.find("Jacobian"), std::string::npos) << msg;
  }
  // A reflex corner: node 5 (1, 1) pulled into the neighbouring element.
  mesher::QuadMesh reflex = quad_grid(2, 2, 1.0, 0.0, 0.0);
  reflex.x[4] = 1.9;
  reflex.y[4] = 1.9;
  EXPECT_THROW(FemModel(reflex, {kRock}), InputError);
  // A material index without a material.
  mesher::QuadMesh bad_mat = quad_grid(2, 2, 1.0, 0.0, 0.0);
  bad_mat.material[3] = 1;
  EXPECT_THROW(FemModel(bad_mat, {kRock}), InputError);

  const FemModel m(quad_grid(10, 10, 1.0, 0.0, -10.0), {kRock});
  TimeSettings ts;
  ts.duration = 0.01;
  PointSource src;
  src.position = {5.0, 3.0};
  try {
    FemSimulation sim(m, {src}, {}, ts);
    FAIL() << "source outside the mesh accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("[[source]] 0 at (5, 3)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("outside the mesh"), std::string::npos) << msg;
    EXPECT_NE(msg.find("3 m away"), std::string::npos) << msg;
  }
  EXPECT_THROW(FemSimulation(m, {}, {{"R", {-4.0, -5.0}}}, ts), InputError);
  // A receiver exactly on the free surface is fine.
  FemSimulation ok(m, {}, {{"R", {5.5, 0.0}}}, ts);
  EXPECT_EQ(ok.receiver_couplings()[0].distance, 0.0);
}

// Receiver strain and pressure: the gradient of the shape functions of the receiver's element
// (exact for a linear field, distorted elements included: after one step from a linear
// velocity and u = 0, u = dt v0); the acceleration is the nodal a = M^-1 f interpolated, whose
// trapezoidal rule gives the kick-drift-kick velocities exactly.
TEST(FemSimulation, StrainPressureAndAccelerationAtReceivers) {
  const FemModel m(quad_grid(30, 24, 2.0, 0.0, -48.0, distorted(2.0, 60.0, 48.0)), {kRock});
  const double K = kRock.lambda() + 2.0 * kRock.mu() / 3.0;
  const unsigned all = kReceiverAcceleration | kReceiverStrain | kReceiverPressure;
  const std::vector<Receiver> rec = {{"A", {21.3, -17.7}, all, K}, {"top", {40.1, 0.0}, all, K},
                                     {"plain", {30.0, -20.0}}};
  TimeSettings ts;
  ts.duration = 0.002;
  FemSimulation sim(m, {}, rec, ts);
  const double a = 1e-3, b = -3e-4, c = 2e-4, d = -7e-4;
  std::vector<double> vx(m.n_nodes()), vy(m.n_nodes());
  for (std::size_t i = 0; i < m.n_nodes(); ++i) {
    vx[i] = 0.1 + a * m.x[i] + b * m.y[i];
    vy[i] = -0.2 + c * m.x[i] + d * m.y[i];
  }
  sim.set_initial_velocity(vx, vy);
  sim.step();
  const double dt = sim.time_step().dt;
  const auto s = sim.sample_receivers();
  for (std::size_t r = 0; r < 2; ++r) {
    EXPECT_NEAR(s[r].exx, dt * a, 1e-12 * dt * std::fabs(a)) << rec[r].name;
    EXPECT_NEAR(s[r].eyy, dt * d, 1e-12 * dt * std::fabs(d)) << rec[r].name;
    EXPECT_NEAR(s[r].exy, dt * 0.5 * (b + c), 1e-12 * dt * std::fabs(d)) << rec[r].name;
    EXPECT_NEAR(s[r].pressure, -K * dt * (a + d), 1e-12 * K * dt * std::fabs(a + d)) << rec[r].name;
  }
  EXPECT_EQ(s[2].exx, 0.0);
  EXPECT_EQ(s[2].ax, 0.0);

  PointSource src;
  src.position = {29.0, -23.0};
  src.direction = {0.6, 0.8};
  src.amplitude = 1e6;
  src.wavelet = {WaveletType::ricker, 150.0, 0.008};
  ts.duration = 0.012;
  FemSimulation run(m, {src}, rec, ts);
  const double step = run.time_step().dt;
  auto s0 = run.sample_receivers();
  double worst = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < run.time_step().n_steps; ++k) {
    run.step();
    const auto s1 = run.sample_receivers();
    for (std::size_t r = 0; r < 2; ++r) {
      worst = std::max({worst, std::fabs(s1[r].vx - s0[r].vx - 0.5 * step * (s0[r].ax + s1[r].ax)),
                        std::fabs(s1[r].vy - s0[r].vy - 0.5 * step * (s0[r].ay + s1[r].ay))});
      peak = std::max({peak, std::fabs(s1[r].vx - s0[r].vx), std::fabs(s1[r].vy - s0[r].vy)});
    }
    s0 = s1;
  }
  EXPECT_GT(peak, 0.0);
  EXPECT_LT(worst, 1e-9 * peak);
}
