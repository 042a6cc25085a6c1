#include "bench/dispersion/dispersion.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <tuple>

#include "core/format.hpp"
#include "geometry/domain.hpp"
#include "geometry/validate.hpp"
#include "particlizer/conforming.hpp"
#include "postproc/lamb2d.hpp"
#include "solver/common/simulation.hpp"
#include "solver/hpm/hpm_kernel.hpp"
#include "solver/hpm/stability.hpp"

namespace hpmseis::dispersion {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Complex = std::complex<double>;
using SparseMatrix = Eigen::SparseMatrix<Complex>;

/// Separation of particles probed together (in units of h beyond 4 r_e): each one's response
/// reaches 2 r_e, so two responses never meet.
constexpr double kProbeGap = 1.0;

/// How far a particle's force reaches (m): 2 r_e for the kernel (its neighbours' moment
/// matrices), farther with the consistent surface (ghosts extrapolate the top three particles
/// of a column; the boundary terms use the neighbours' gradients).
double operator_reach(const solver::HpmParameters& p, double h) {
  const double re = p.influence_radius * h;
  return p.consistent_surface ? 3.0 * re + 3.0 * h : 2.0 * re;
}

long floor_div(long a, long b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

/// -f(u) of the model, small strain.
void stiffness_times(const solver::HpmModel& m, const std::vector<double>& ux,
                     const std::vector<double>& uy, std::vector<double>& kx,
                     std::vector<double>& ky) {
  solver::internal_forces(m, ux, uy, kx, ky, solver::Strain::linearised);
  for (double& v : kx) v = -v;
  for (double& v : ky) v = -v;
}

/// Linearity and symmetry of the whole probed operator with random displacements.
void global_checks(const solver::HpmModel& m, OperatorChecks& c) {
  const std::size_t n = m.size();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> ax(n), ay(n), bx(n), by(n), cx(n), cy(n);
  for (std::size_t i = 0; i < n; ++i) {
    ax[i] = u(rng);
    ay[i] = u(rng);
    bx[i] = u(rng);
    by[i] = u(rng);
    cx[i] = 0.7 * ax[i] - 1.3 * bx[i];
    cy[i] = 0.7 * ay[i] - 1.3 * by[i];
  }
  std::vector<double> kax, kay, kbx, kby, kcx, kcy;
  stiffness_times(m, ax, ay, kax, kay);
  stiffness_times(m, bx, by, kbx, kby);
  stiffness_times(m, cx, cy, kcx, kcy);
  double diff = 0.0, scale = 0.0, uKv = 0.0, vKu = 0.0, norm_u = 0.0, norm_kv = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ex = kcx[i] - (0.7 * kax[i] - 1.3 * kbx[i]);
    const double ey = kcy[i] - (0.7 * kay[i] - 1.3 * kby[i]);
    diff += ex * ex + ey * ey;
    scale += kcx[i] * kcx[i] + kcy[i] * kcy[i];
    uKv += ax[i] * kbx[i] + ay[i] * kby[i];
    vKu += bx[i] * kax[i] + by[i] * kay[i];
    norm_u += ax[i] * ax[i] + ay[i] * ay[i];
    norm_kv += kbx[i] * kbx[i] + kby[i] * kby[i];
  }
  c.linearity = std::sqrt(diff / scale);
  c.symmetry = std::fabs(uKv - vKu) / std::sqrt(norm_u * norm_kv);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

double Medium::vp() const { return std::sqrt(2.0 * (1.0 - poisson) / (1.0 - 2.0 * poisson)); }
double Medium::rayleigh() const { return postproc::rayleigh_speed(vp(), vs()); }
solver::Material Medium::material() const { return {"medium", vp(), vs(), 1.0}; }

double verlet_frequency(double omega, double courant, double vp) {
  if (courant == 0.0) return omega;
  const double dt = courant / vp, s = 0.5 * omega * dt;
  return s <= 1.0 ? 2.0 / dt * std::asin(s) : NAN;
}

double verlet_inverse(double omega_d, double courant, double vp) {
  if (courant == 0.0) return omega_d;
  const double dt = courant / vp;
  return 2.0 / dt * std::sin(0.5 * omega_d * dt);
}

double fourth_order_inverse(double omega_d, double courant, double vp) {
  if (courant == 0.0) return omega_d;
  const double dt = courant / vp, s = std::sin(0.5 * omega_d * dt);
  const double z = 6.0 * (1.0 - std::sqrt(1.0 - 4.0 * s * s / 3.0));  // the root below 6
  return std::sqrt(z) / dt;
}

WeightFunction parse_weight(const std::string& name) {
  if (name == "mps") return WeightFunction::mps;
  if (name == "quadratic") return WeightFunction::quadratic;
  if (name == "uniform") return WeightFunction::uniform;
  throw std::invalid_argument("unknown weight '" + name + "' (mps, quadratic, uniform)");
}

Eigen::MatrixXcd BlochOperator::matrix(double kx, double ky) const {
  const auto n = static_cast<Eigen::Index>(dofs());
  Eigen::MatrixXcd k = Eigen::MatrixXcd::Zero(n, n);
  for (const Entry& e : entries)
    k(e.row, e.col) += e.value * std::exp(Complex(0.0, -(kx * e.sx + ky * e.sy)));
  return k;
}

BlochOperator probe_operator(const solver::HpmModel& m, const std::vector<std::size_t>& cell,
                             const Classifier& classify, OperatorChecks* checks) {
  const double h = m.spacing(), re = m.parameters().influence_radius * h;
  (void)re;
  const double reach = operator_reach(m.parameters(), h) * (1.0 + 1e-9),
               gap = 2.0 * reach + kProbeGap * h;
  const std::size_t n = m.size();
  auto dist2 = [&](std::size_t a, std::size_t b) {
    const double dx = m.ref_x[a] - m.ref_x[b], dy = m.ref_y[a] - m.ref_y[b];
    return dx * dx + dy * dy;
  };
  // Groups of cell particles probed together (greedy: first group far enough from all).
  std::vector<std::vector<std::size_t>> groups;  // positions in `cell`
  for (std::size_t c = 0; c < cell.size(); ++c) {
    bool placed = false;
    for (auto& g : groups) {
      bool far = true;
      for (std::size_t o : g)
        if (dist2(cell[o], cell[c]) <= gap * gap) {
          far = false;
          break;
        }
      if (far) {
        g.push_back(c);
        placed = true;
        break;
      }
    }
    if (!placed) groups.push_back({c});
  }

  BlochOperator op;
  op.mass.resize(cell.size());
  op.x.resize(cell.size());
  op.y.resize(cell.size());
  for (std::size_t c = 0; c < cell.size(); ++c) {
    op.mass[c] = 1.0 / m.inv_mass[cell[c]];
    op.x[c] = m.ref_x[cell[c]] / h;
    op.y[c] = m.ref_y[cell[c]] / h;
  }
  std::vector<double> ux(n, 0.0), uy(n, 0.0), fx, fy;
  std::size_t probes = 0;
  for (const auto& g : groups) {
    // The group's particles by height, to find the one a response belongs to.
    std::vector<std::pair<double, std::size_t>> by_y;
    for (std::size_t c : g) by_y.push_back({m.ref_y[cell[c]], c});
    std::sort(by_y.begin(), by_y.end());
    for (int a = 0; a < 2; ++a) {
      std::vector<double>& u = a == 0 ? ux : uy;
      for (std::size_t c : g) u[cell[c]] = 1.0;
      stiffness_times(m, ux, uy, fx, fy);
      ++probes;
      for (std::size_t c : g) u[cell[c]] = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        if (fx[i] == 0.0 && fy[i] == 0.0) continue;
        // The probed particle this response belongs to: the one within 2 r_e (unique).
        long owner = -1;
        for (auto it = std::lower_bound(by_y.begin(), by_y.end(),
                                        std::make_pair(m.ref_y[i] - reach, std::size_t{0}));
             it != by_y.end() && it->first <= m.ref_y[i] + reach; ++it)
          if (dist2(i, cell[it->second]) <= reach * reach) {
            if (owner >= 0) throw std::runtime_error("probe responses overlap");
            owner = static_cast<long>(it->second);
          }
        if (owner < 0)
          throw std::runtime_error(strprintf(
              "particle %zu at (%g, %g) responds to a probe farther than the reach away: the "
              "operator is not local as assumed", i, m.ref_x[i], m.ref_y[i]));
        int r = 0;
        double sx = 0.0, sy = 0.0;
        if (!classify(i, r, sx, sy))
          throw std::runtime_error(strprintf(
              "particle %zu at (%g, %g) responds to a cell particle but has no periodic image "
              "in the cell: the probed set is too small", i, m.ref_x[i], m.ref_y[i]));
        const int col = 2 * static_cast<int>(owner) + a;
        if (fx[i] != 0.0) op.entries.push_back({2 * r, col, sx / h, sy / h, fx[i]});
        if (fy[i] != 0.0) op.entries.push_back({2 * r + 1, col, sx / h, sy / h, fy[i]});
      }
    }
  }

  if (checks) {
    checks->particles = n;
    checks->probes = probes;
    global_checks(m, *checks);
    // Every entry K[r + s, r'] must equal its mirror K[r' - s, r] (symmetry with periodicity).
    using Key = std::tuple<int, int, long, long>;
    std::vector<std::pair<Key, double>> merged;
    double largest = 0.0;
    for (const auto& e : op.entries) {
      merged.push_back({Key(e.row, e.col, std::lround(e.sx * 1e6), std::lround(e.sy * 1e6)), e.value});
      largest = std::max(largest, std::fabs(e.value));
    }
    std::sort(merged.begin(), merged.end());
    std::size_t out = 0;
    for (std::size_t k = 0; k < merged.size(); ++k) {
      if (out > 0 && merged[out - 1].first == merged[k].first) merged[out - 1].second += merged[k].second;
      else merged[out++] = merged[k];
    }
    merged.resize(out);
    auto value_at = [&](const Key& k) {
      const auto it = std::lower_bound(merged.begin(), merged.end(), k,
                                       [](const auto& x, const Key& y) { return x.first < y; });
      return it != merged.end() && it->first == k ? it->second : 0.0;
    };
    double worst = 0.0;
    for (const auto& [k, v] : merged) {
      const Key mirror(std::get<1>(k), std::get<0>(k), -std::get<2>(k), -std::get<3>(k));
      worst = std::max(worst, std::fabs(v - value_at(mirror)));
    }
    checks->translation = worst / largest;
    // K_b Hermitian at a generic wave vector.
    std::vector<std::pair<std::pair<int, int>, Complex>> kb;
    for (const auto& [k, v] : merged) {
      const Complex term = v * std::exp(Complex(0.0, -(0.37 * std::get<2>(k) + 0.21 * std::get<3>(k)) * 1e-6));
      const std::pair<int, int> rc(std::get<0>(k), std::get<1>(k));
      if (!kb.empty() && kb.back().first == rc) kb.back().second += term;
      else kb.push_back({rc, term});
    }
    double off = 0.0, total = 0.0;
    for (const auto& [rc, v] : kb) {
      const auto t = std::lower_bound(
          kb.begin(), kb.end(), std::make_pair(std::make_pair(rc.second, rc.first), Complex(0.0)),
          [](const auto& x, const auto& y) { return x.first < y.first; });
      const Complex mirror = t != kb.end() && t->first == std::make_pair(rc.second, rc.first) ? t->second : Complex(0.0);
      off += std::norm(v - std::conj(mirror));
      total += std::norm(v);
    }
    checks->hermitian = std::sqrt(off / total);
  }
  return op;
}

double default_courant(const solver::HpmModel& model, double vp) {
  const solver::StabilityEstimate est = solver::estimate_stability(model);
  return solver::TimeSettings{}.safety * vp * est.dt_limit / model.spacing();
}

// ---------------------------------------------------------------------------------------------
// Bulk

namespace {

solver::HpmParameters small_strain(solver::HpmParameters p) {
  p.nonlinear = false;
  p.active_region = false;
  return p;
}

/// A side x side box of lattice particles from the particlizer (all sides free).
particles::ParticleSet lattice_patch(int side) {
  const geometry::Domain d = geometry::make_box({0.0, double(side), 0.0, double(side), {}});
  return particles::fill_lattice(d, particles::LatticeSpec(1.0, 0));
}

std::size_t nearest_particle(const particles::ParticleSet& ps, double x, double y) {
  std::size_t best = 0;
  double bd = INFINITY;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const double d = std::hypot(ps.x[i] - x, ps.y[i] - y);
    if (d < bd) {
      bd = d;
      best = i;
    }
  }
  return best;
}

}  // namespace

BulkAnalysis::BulkAnalysis(const solver::HpmParameters& params, const Medium& medium,
                           int extra_margin)
    : medium_(medium) {
  const solver::HpmParameters p = small_strain(params);
  half_ = static_cast<int>(std::ceil(4.0 * p.influence_radius)) + 2 + extra_margin;
  const int side = 2 * half_ + 1;
  const particles::ParticleSet ps = lattice_patch(side);
  const solver::HpmModel model(ps, {medium.material()}, p);
  const std::size_t centre = nearest_particle(ps, half_ + 0.5, half_ + 0.5);
  const Classifier all_to_centre = [&](std::size_t i, int& r, double& sx, double& sy) {
    r = 0;
    sx = ps.x[i] - ps.x[centre];
    sy = ps.y[i] - ps.y[centre];
    return true;
  };
  op_ = probe_operator(model, {centre}, all_to_centre, &checks_);
  // The default time step of a box: a 40 x 40 lattice block (flat sides, right-angle corners).
  const particles::ParticleSet block = lattice_patch(40);
  courant_ = default_courant(solver::HpmModel(block, {medium.material()}, p), medium.vp());
}

double BulkAnalysis::omega2(double kx, double ky, int wave) const {
  const Eigen::MatrixXcd k = op_.matrix(kx, ky);
  const Eigen::Matrix2cd herm = 0.5 * (k + k.adjoint()) / op_.mass[0];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2cd> es(herm, Eigen::EigenvaluesOnly);
  return es.eigenvalues()(wave == 0 ? 0 : 1);
}

PhaseVelocity BulkAnalysis::phase_velocity(int wave, double ppw_s, double angle,
                                           double courant) const {
  const double c_exact = wave == 0 ? medium_.vs() : medium_.vp(), vp = medium_.vp();
  const double dx = std::cos(angle), dy = std::sin(angle);
  const double omega0 = 2.0 * kPi * medium_.vs() / ppw_s;
  const double k_exact = omega0 / c_exact;
  auto omega = [&](double k) { return std::sqrt(std::max(0.0, omega2(k * dx, k * dy, wave))); };
  // The wavenumber whose semi-discrete frequency is `target` (fixed point k <- k target / omega).
  auto wavenumber_of = [&](double target) {
    double k = target / c_exact;
    for (int it = 0; it < 100; ++it) {
      const double w = omega(k);
      const double next = k * target / w;
      if (std::fabs(next - k) <= 1e-15 * k) return next;
      k = next;
    }
    return k;
  };
  PhaseVelocity v;
  v.ppw = ppw_s;
  const double w = omega(k_exact);
  v.c_k = w / k_exact;
  v.c_k_verlet = verlet_frequency(w, courant, vp) / k_exact;
  v.c_f = omega0 / wavenumber_of(omega0);
  const double semi = verlet_inverse(omega0, courant, vp);  // Verlet turns semi into omega0
  v.c_f_verlet = omega0 / wavenumber_of(semi);
  v.c_f_fourth = omega0 / wavenumber_of(fourth_order_inverse(omega0, courant, vp));
  const double dk = 1e-4 * k_exact;
  v.group = (omega(k_exact + dk) - omega(k_exact - dk)) / (2.0 * dk);
  return v;
}

// ---------------------------------------------------------------------------------------------
// Half-space strip

namespace {

/// Cell particles of one column, sorted by height, for looking up periodic images.
struct CellColumn {
  std::vector<std::pair<double, int>> by_y;  ///< (y, cell index)
  int find(double y) const {
    auto it = std::lower_bound(by_y.begin(), by_y.end(), std::make_pair(y - 1e-6, -1));
    if (it != by_y.end() && std::fabs(it->first - y) <= 1e-6) return it->second;
    return -1;
  }
};

/// Column of a particle (x in h from the domain's left edge): lattice particles at i + 1/2
/// belong to column i, conforming surface particles at the cell edge m to column m - 1.
long column_of(double x) { return static_cast<long>(std::floor(x - 0.25 + 1e-9)); }

struct Eigenpairs {
  Eigen::VectorXd values;    ///< ascending
  Eigen::MatrixXcd vectors;  ///< orthonormal columns
  int iterations = 0;
  int below = 0;             ///< eigenvalues below the shift (not among the pairs)
  std::string how;
};

/// Eigenpairs of the Hermitian A nearest sigma by shift-invert subspace iteration:
/// X <- (A - sigma I)^-1 X with Rayleigh-Ritz. A - sigma I is factorised once: sparse LDL^T,
/// whose inertia counts the eigenvalues below sigma (`below`); when there are none it is
/// positive definite and the pairs found are the lowest of A, else (spurious low modes, e.g.
/// without the artificial force) a sparse LU with 16 vectors gives the pairs around sigma.
/// `wanted(pairs)` returns the Ritz pair that must have converged (-1: none yet), and with
/// it every pair nearer sigma.
/// Relative residual |A x - lambda x| / lambda of a converged Ritz pair: its eigenvalue is then
/// accurate to about kResidual^2 lambda / gap (1e-16 relative).
constexpr double kResidual = 1e-8;

Eigenpairs modes_near(const SparseMatrix& a, double sigma,
                      const std::function<int(const Eigenpairs&)>& wanted) {
  const Eigen::Index n = a.rows();
  SparseMatrix shifted = a;
  for (Eigen::Index i = 0; i < n; ++i) shifted.coeffRef(i, i) -= sigma;
  shifted.makeCompressed();
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower> ldlt(shifted);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("sparse LDL^T failed");
  int below = 0;
  for (Eigen::Index i = 0; i < n; ++i) below += ldlt.vectorD()(i).real() < 0.0;
  Eigen::SparseLU<SparseMatrix> lu;
  if (below > 0) {
    lu.compute(shifted);
    if (lu.info() != Eigen::Success) throw std::runtime_error("sparse LU failed");
  }
  const Eigen::Index m = std::min<Eigen::Index>(n, below > 0 ? 16 : 8);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXcd x(n, m);
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = 0; i < n; ++i) x(i, j) = Complex(u(rng), u(rng));
  Eigenpairs e;
  e.below = below;
  for (int it = 1; it <= 2000; ++it) {
    const Eigen::MatrixXcd y = below > 0 ? Eigen::MatrixXcd(lu.solve(x)) : Eigen::MatrixXcd(ldlt.solve(x));
    const Eigen::HouseholderQR<Eigen::MatrixXcd> qr(y);
    const Eigen::MatrixXcd q = qr.householderQ() * Eigen::MatrixXcd::Identity(n, m);
    const Eigen::MatrixXcd aq = a * q;
    Eigen::MatrixXcd hm = q.adjoint() * aq;
    hm = 0.5 * (hm + hm.adjoint()).eval();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(hm);
    x = q * es.eigenvectors();
    const Eigen::MatrixXcd ax = aq * es.eigenvectors();
    e.values = es.eigenvalues();
    e.vectors = x;
    e.iterations = it;
    const int w = wanted(e);
    if (w < 0 || w == m - 1) {  // none yet, or the outermost pair (it converges last)
      bool settled = true;
      for (Eigen::Index j = 0; j + 1 < m && settled; ++j)
        settled = (ax.col(j) - e.values(j) * x.col(j)).norm() <= kResidual * std::fabs(e.values(j));
      if (settled && w < 0)
        throw std::runtime_error(strprintf("no smooth surface-localised mode among the %d "
                                           "modes nearest the shift", static_cast<int>(m) - 1));
      continue;
    }
    bool done = true;
    const double reach = std::fabs(e.values(w) - sigma);
    for (Eigen::Index j = 0; j < m && done; ++j) {
      if (std::fabs(e.values(j) - sigma) > reach) continue;
      done = (ax.col(j) - e.values(j) * x.col(j)).norm() <= kResidual * std::fabs(e.values(j));
    }
    if (done) {
      e.how = strprintf("shift-invert subspace iteration (%s, %d vectors, %d iterations, %d "
                        "eigenvalues below the shift)", below > 0 ? "LU" : "LDL^T",
                        static_cast<int>(m), it, below);
      return e;
    }
  }
  throw std::runtime_error("subspace iteration did not converge");
}

/// The strip's shape: `columns` lattice columns, the cell `margin` columns from the left edge.
struct StripShape {
  int margin = 0, columns = 0;
  double slope = 0.0, cos_t = 1.0;
  double vertical = 0.0;  ///< vertical thickness (h); the surface is y = vertical + slope x
};

/// Particles of a half-space strip from the particlizer: a box (flat, offset 0) or a polygon
/// with the surface y = vertical + x p / q free and its other sides absorbing (so only the
/// surface is fitted or gets conforming particles), `depth` thick perpendicular to the surface.
particles::ParticleSet strip_particles(const StripSpec& spec, const solver::HpmParameters& p,
                                       double depth, StripShape& g) {
  const int q = spec.slope_q, pp = spec.slope_p;
  const double re = p.influence_radius;
  g.slope = static_cast<double>(pp) / q;
  g.cos_t = 1.0 / std::hypot(1.0, g.slope);
  // Rows of the central cell see particles within 4 r_e (their own 2 r_e reach, and the
  // moment matrices of the particles they interact with): a margin of columns on each side.
  g.margin = static_cast<int>(std::ceil(2.0 * operator_reach(p, 1.0))) + 2 + spec.extra_columns;
  g.columns = 2 * g.margin + q;
  const double width = g.columns;
  // Vertical thickness: the depth perpendicular to the surface, its fractional part the offset.
  g.vertical = std::ceil(depth / g.cos_t) + spec.offset;
  geometry::Domain d;
  if (pp == 0 && spec.offset == 0.0) {
    d = geometry::make_box({0.0, width, 0.0, g.vertical, {"left", "right", "bottom"}});
  } else {
    d.type = "polygon";
    d.description = "half-space strip";
    d.outer = {{0.0, 0.0}, {width, width * g.slope}, {width, width * g.slope + g.vertical},
               {0.0, g.vertical}};
    d.update_bounds();
    geometry::tag_boundary(d, [](std::size_t k, std::size_t) {
      geometry::BoundarySegment s;
      const char* names[4] = {"bottom", "right", "surface", "left"};
      s.name = names[k];
      s.kind = k == 2 ? geometry::BoundaryKind::free : geometry::BoundaryKind::absorbing;
      s.origin = "dispersion strip";
      return s;
    });
    geometry::validate(d);
  }
  particles::LatticeSpec ls(1.0, 0);
  ls.surface = spec.surface;
  ls.influence_radius = re;
  ls.weight = p.weight;
  ls.max_condition_number = p.max_condition_number;
  particles::ParticleSet ps = particles::fill_lattice(d, ls);
  // A slope meets the strip's vertical sides at acute corners (bottom left, top right), where
  // a particle may have too few neighbours for HpmModel: trim those, far from the cell.
  const long reach = static_cast<long>(std::ceil(2.0 * operator_reach(p, 1.0))) + 1;
  for (;;) {
    std::vector<int> count;
    std::vector<double> cond;
    particles::neighbourhood_quality(ps, re, p.weight, count, cond);
    std::vector<char> keep(ps.size(), 1);
    bool trimmed = false;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (count[i] >= 3 && cond[i] <= p.max_condition_number) continue;
      const long c = column_of(ps.x[i]);
      if (c >= g.margin - reach && c < g.margin + q + reach)
        throw std::runtime_error(strprintf("particle at (%g, %g) next to the cell has an "
                                           "ill-conditioned neighbourhood", ps.x[i], ps.y[i]));
      keep[i] = 0;
      trimmed = true;
    }
    if (!trimmed) break;
    ps.filter(keep);
  }
  return ps;
}

}  // namespace

RayleighAnalysis::RayleighAnalysis(const solver::HpmParameters& params, const Medium& medium,
                                   const StripSpec& spec)
    : medium_(medium) {
  const solver::HpmParameters p = small_strain(params);
  const int q = spec.slope_q, pp = spec.slope_p;
  if (q < 1 || pp < 0 || pp > q)
    throw std::invalid_argument("slope p/q needs q >= 1 and 0 <= p <= q (at most 45 degrees)");
  if (pp != 0 && spec.surface == particles::SurfaceMode::conforming)
    throw std::invalid_argument(
        "the conforming surface is analysed on flat surfaces only (its surface particles are "
        "not periodic with the lattice on a slope)");
  StripShape g;
  const particles::ParticleSet ps = strip_particles(spec, p, spec.depth, g);
  columns_ = g.columns;
  strip_depth_ = g.vertical * g.cos_t;
  clamp_band_ = 2.0 * p.influence_radius + 1.0;
  n_particles_ = ps.size();
  const solver::HpmModel model(ps, {medium.material()}, p);

  tx_ = q;
  ty_ = pp;
  period_ = std::hypot(tx_, ty_);
  // The cell: columns [margin, margin + q), every particle of each.
  const int margin = g.margin;
  std::vector<std::size_t> cell;
  std::vector<CellColumn> cols(static_cast<std::size_t>(q));
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const long c = column_of(ps.x[i]) - margin;
    if (c < 0 || c >= q) continue;
    cols[static_cast<std::size_t>(c)].by_y.push_back({ps.y[i], static_cast<int>(cell.size())});
    cell.push_back(i);
    column_.push_back(static_cast<int>(c));
    depth_.push_back((g.vertical + g.slope * ps.x[i] - ps.y[i]) * g.cos_t);
  }
  for (auto& c : cols) std::sort(c.by_y.begin(), c.by_y.end());
  const Classifier classify = [&](std::size_t i, int& r, double& sx, double& sy) {
    const long c = column_of(ps.x[i]) - margin;
    const long shift = floor_div(c, q);
    const auto local = static_cast<std::size_t>(c - shift * q);
    sx = static_cast<double>(shift) * tx_;
    sy = static_cast<double>(shift) * ty_;
    r = cols[local].find(ps.y[i] - sy);
    return r >= 0 && std::fabs(ps.x[cell[static_cast<std::size_t>(r)]] - (ps.x[i] - sx)) <= 1e-6;
  };
  op_ = probe_operator(model, cell, classify, &checks_);
  // The default time step: the stability estimate of a shallower strip of the same surface
  // (the limit is set by the surface and the corners, not by the depth).
  StripShape gs;
  const particles::ParticleSet shallow = strip_particles(spec, p, std::min(spec.depth, 40.0), gs);
  courant_ = default_courant(solver::HpmModel(shallow, {medium.material()}, p), medium.vp());
}

double RayleighAnalysis::max_depth_wavelengths(double ppw) const {
  return (strip_depth_ - clamp_band_) / (ppw * medium_.rayleigh() / medium_.vs());
}

RayleighResult RayleighAnalysis::at(double ppw, double courant, double depth_wavelengths,
                                    bool dense, double k_scale,
                                    std::vector<ModeInfo>* spectrum) const {
  dense = dense || spectrum;
  const double cr = medium_.rayleigh(), vp = medium_.vp();
  const double omega0 = 2.0 * kPi * medium_.vs() / ppw;
  const double k0 = k_scale * omega0 / cr;
  RayleighResult res = solve_at(ppw, courant, depth_wavelengths, dense, k0, spectrum);
  // Newton's method for the wavenumber of the frequency omega0, d omega / dk the group
  // velocity. A step dk leaves an error (omega''/2) dk^2, about 3 (c/c_R - 1) (dk/k)^2 of
  // omega for a second-order dispersion: below 1e-7 once dk < 3e-3 k, so stop there.
  double k = k0, omega = res.v.c_k * k0, group = res.v.group;
  for (int it = 0; it < 20; ++it) {
    const double next = k + (omega0 - omega) / group;
    if (std::fabs(next / k - 1.0) <= 3e-3) break;
    if (next * period_ > 0.95 * kPi) {
      // Within 5 % of the cell's Bragg condition k |T| = pi (a wave 2 |T| long, |T| the
      // period along the slope): the surface's periodicity reflects it, the branch folds and
      // the wave of that frequency has no phase velocity of its own.
      res.v.c_f = res.v.c_f_verlet = res.v.c_f_fourth = NAN;
      return res;
    }
    try {
      const RayleighResult r = solve_at(ppw, courant, depth_wavelengths, dense, next, nullptr);
      k = next;
      omega = r.v.c_k * next;
      group = r.v.group;
    } catch (const std::runtime_error&) {
      // No Rayleigh mode at the wavenumber of that frequency (it hybridises with spurious
      // modes where the wave is far too slow, e.g. without the artificial force): no value.
      res.v.c_f = res.v.c_f_verlet = res.v.c_f_fourth = NAN;
      return res;
    }
  }
  res.v.c_f = omega0 / (k + (omega0 - omega) / group);
  // Verlet: the semi-discrete frequency that Verlet turns into omega0 (a step of ~1e-3).
  res.v.c_f_verlet = omega0 / (k + (verlet_inverse(omega0, courant, vp) - omega) / group);
  res.v.c_f_fourth = omega0 / (k + (fourth_order_inverse(omega0, courant, vp) - omega) / group);
  return res;
}

RayleighResult RayleighAnalysis::solve_at(double ppw, double courant, double depth_wavelengths,
                                          bool dense, double k_exact,
                                          std::vector<ModeInfo>* spectrum) const {
  const double cr = medium_.rayleigh(), vp = medium_.vp();
  const double lambda_r = ppw * cr / medium_.vs();
  const double free_depth = depth_wavelengths * lambda_r;
  if (free_depth > strip_depth_ - clamp_band_ + 1e-9)
    throw std::invalid_argument(strprintf(
        "the strip is %g h deep: %g Rayleigh wavelengths at %g ppw need a deeper strip",
        strip_depth_, depth_wavelengths, ppw));
  // Free DOFs: cell particles above the free depth (the rest are clamped).
  const std::size_t nc = op_.mass.size();
  std::vector<int> index(2 * nc, -1);
  int nfree = 0;
  for (std::size_t r = 0; r < nc; ++r)
    if (depth_[r] < free_depth) {
      index[2 * r] = nfree++;
      index[2 * r + 1] = nfree++;
    }
  const double dx = tx_ / period_, dy = ty_ / period_;
  const double kx = k_exact * dx, ky = k_exact * dy;
  // A = M^-1/2 K_b M^-1/2 and dA/dk on the free DOFs.
  auto scale = [&](int dof) { return 1.0 / std::sqrt(op_.mass[static_cast<std::size_t>(dof / 2)]); };
  std::vector<Eigen::Triplet<Complex>> ta, td;
  for (const auto& e : op_.entries) {
    const int i = index[static_cast<std::size_t>(e.row)], j = index[static_cast<std::size_t>(e.col)];
    if (i < 0 || j < 0) continue;
    const double s = e.value * scale(e.row) * scale(e.col);
    const Complex ph = std::exp(Complex(0.0, -(kx * e.sx + ky * e.sy)));
    ta.emplace_back(i, j, s * ph);
    td.emplace_back(i, j, s * ph * Complex(0.0, -(dx * e.sx + dy * e.sy)));
  }
  SparseMatrix a(nfree, nfree), da(nfree, nfree);
  a.setFromTriplets(ta.begin(), ta.end());
  da.setFromTriplets(td.begin(), td.end());
  // The strip's vertical neighbour pairs (free) for the roughness, per column.
  std::vector<std::pair<int, int>> pairs;
  {
    std::map<int, std::vector<std::pair<double, std::size_t>>> by_col;
    for (std::size_t r = 0; r < nc; ++r)
      if (index[2 * r] >= 0) by_col[column_[r]].push_back({op_.y[r], r});
    for (auto& [c, v] : by_col) {
      std::sort(v.begin(), v.end());
      for (std::size_t t = 1; t < v.size(); ++t)
        pairs.push_back({static_cast<int>(v[t - 1].second), static_cast<int>(v[t].second)});
    }
  }
  auto info_of = [&](const Eigen::VectorXcd& vec, double lambda) {
    ModeInfo mi;
    mi.omega2 = lambda;
    double total = 0.0, top = 0.0, rough = 0.0;
    auto disp = [&](std::size_t r, int comp) {
      const int dof = static_cast<int>(2 * r) + comp;
      return vec(index[static_cast<std::size_t>(dof)]) * scale(dof);
    };
    for (std::size_t r = 0; r < nc; ++r) {
      if (index[2 * r] < 0) continue;
      const double a2 = std::norm(disp(r, 0)) + std::norm(disp(r, 1));
      total += a2;
      if (depth_[r] < 0.5 * lambda_r) top += a2;
    }
    for (const auto& [r1, r2] : pairs)
      for (int comp = 0; comp < 2; ++comp)
        rough += std::norm(disp(static_cast<std::size_t>(r1), comp) -
                           disp(static_cast<std::size_t>(r2), comp));
    mi.top_fraction = top / total;
    mi.roughness = rough / total;
    mi.rayleigh = mi.top_fraction > 0.5 && mi.roughness < 1.0;
    return mi;
  };
  auto select = [&](const Eigenpairs& e) {
    for (Eigen::Index j = 0; j < e.values.size(); ++j)
      if (info_of(e.vectors.col(j), e.values(j)).rayleigh) return static_cast<int>(j);
    return -1;
  };

  // Shift below the exact Rayleigh eigenvalue at this k: positive definite unless spurious
  // modes lie below.
  const double shift = 0.8 * (cr * k_exact) * (cr * k_exact);
  Eigenpairs e;
  if (!dense) {
    try {
      e = modes_near(a, shift, select);
    } catch (const std::runtime_error&) {
      // Spurious modes crowd the shift (no artificial force, a coarse wave): solve it all.
      if (nfree > 600) throw;
      dense = true;
    }
  }
  if (dense) {
    const Eigen::MatrixXcd full = Eigen::MatrixXcd(a);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(0.5 * (full + full.adjoint()));
    e.values = es.eigenvalues();
    e.vectors = es.eigenvectors();
    e.how = "dense";
  }
  if (spectrum) {
    spectrum->clear();
    for (Eigen::Index j = 0; j < e.values.size(); ++j)
      spectrum->push_back(info_of(e.vectors.col(j), e.values(j)));
  }
  const int chosen = select(e);
  if (chosen < 0)
    throw std::runtime_error(strprintf("no smooth surface-localised mode among the %d lowest at "
                                       "%g ppw", static_cast<int>(e.values.size()), ppw));
  RayleighResult res;
  // Position among all modes: the pairs below the shift were not computed.
  res.mode_index = chosen;
  if (e.below > 0) {
    res.mode_index = e.below;
    for (int j = 0; j < chosen; ++j) res.mode_index += e.values(j) >= shift;
  }
  res.free_dofs = static_cast<std::size_t>(nfree);
  res.free_depth = free_depth;
  res.solver = e.how;
  const Eigen::VectorXcd vec = e.vectors.col(chosen);
  res.mode = info_of(vec, e.values(chosen));
  const double omega = std::sqrt(e.values(chosen));
  // Hellmann-Feynman: d omega^2 / dk = v^H (dA/dk) v for |v| = 1.
  const double dlambda = (vec.adjoint() * (da * vec))(0).real() / vec.squaredNorm();
  const double group = dlambda / (2.0 * omega);
  res.mode.group = group;
  PhaseVelocity& v = res.v;
  v.ppw = ppw;
  v.group = group;
  v.c_k = omega / k_exact;
  v.c_k_verlet = verlet_frequency(omega, courant, vp) / k_exact;
  return res;
}

}  // namespace hpmseis::dispersion
