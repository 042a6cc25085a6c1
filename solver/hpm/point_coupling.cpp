#include "solver/hpm/point_coupling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::solver {
namespace {

/// Number of monomials xi^a eta^b with a + b <= degree.
int n_monomials(int degree) { return (degree + 1) * (degree + 2) / 2; }

/// The monomials at (xi, eta), degree by degree: 1, xi, eta, xi^2, xi eta, eta^2, xi^3, ...
void monomials(double xi, double eta, int degree, double* out) {
  int q = 0;
  for (int t = 0; t <= degree; ++t)
    for (int b = 0; b <= t; ++b) out[q++] = std::pow(xi, t - b) * std::pow(eta, b);
}

struct PolynomialFit {
  double condition = std::numeric_limits<double>::infinity();
  // Rows of the weighted pseudo-inverse for the value and the two first derivatives at the
  // centre (in units of h^0, h^-1 before scaling): coefficient c_r = sum_k row_r[k] u_k.
  std::vector<double> value, dxi, deta;
};

/// Weighted least squares of degree `degree` over the scaled offsets (xi_k, eta_k) = (X_k - x)/h
/// with weights w_k: the rows of diag(s) pinv(diag(s) B) with s_k = sqrt(w_k), B_kj the
/// monomials. One-sided Jacobi SVD of diag(s) B (accurate to round-off also when the
/// weights span many decades); the condition number is sigma_max / sigma_min.
PolynomialFit fit_polynomial(const std::vector<double>& xi, const std::vector<double>& eta,
                             const std::vector<double>& w, int degree) {
  PolynomialFit fit;
  const std::size_t n = xi.size();
  const int m = n_monomials(degree);
  if (n < static_cast<std::size_t>(m)) return fit;
  // Columns of A = diag(s) B, stored column by column.
  std::vector<double> a(n * static_cast<std::size_t>(m)), v(static_cast<std::size_t>(m * m), 0.0);
  std::vector<double> row(static_cast<std::size_t>(m));
  for (std::size_t k = 0; k < n; ++k) {
    monomials(xi[k], eta[k], degree, row.data());
    const double s = std::sqrt(w[k]);
    for (int j = 0; j < m; ++j) a[static_cast<std::size_t>(j) * n + k] = s * row[static_cast<std::size_t>(j)];
  }
  for (int j = 0; j < m; ++j) v[static_cast<std::size_t>(j * m + j)] = 1.0;
  auto col = [&](int j) { return a.data() + static_cast<std::size_t>(j) * n; };
  for (int sweep = 0; sweep < 60; ++sweep) {
    bool rotated = false;
    for (int p = 0; p < m - 1; ++p)
      for (int q = p + 1; q < m; ++q) {
        double alpha = 0.0, beta = 0.0, gamma = 0.0;
        const double* ap = col(p);
        const double* aq = col(q);
        for (std::size_t k = 0; k < n; ++k) {
          alpha += ap[k] * ap[k];
          beta += aq[k] * aq[k];
          gamma += ap[k] * aq[k];
        }
        if (!(std::fabs(gamma) > 1e-15 * std::sqrt(alpha * beta))) continue;
        rotated = true;
        const double zeta = (beta - alpha) / (2.0 * gamma);
        const double t = (zeta >= 0.0 ? 1.0 : -1.0) / (std::fabs(zeta) + std::sqrt(1.0 + zeta * zeta));
        const double c = 1.0 / std::sqrt(1.0 + t * t), s = c * t;
        double* xp = col(p);
        double* xq = col(q);
        for (std::size_t k = 0; k < n; ++k) {
          const double up = xp[k], uq = xq[k];
          xp[k] = c * up - s * uq;
          xq[k] = s * up + c * uq;
        }
        for (int r = 0; r < m; ++r) {
          double& vp = v[static_cast<std::size_t>(r * m + p)];
          double& vq = v[static_cast<std::size_t>(r * m + q)];
          const double up = vp, uq = vq;
          vp = c * up - s * uq;
          vq = s * up + c * uq;
        }
      }
    if (!rotated) break;
  }
  // Now A V = U Sigma column by column: sigma_l = |column l|, and
  // pinv(A) = V Sigma^-2 (A V)^T.
  std::vector<double> sigma2(static_cast<std::size_t>(m));
  double smax = 0.0, smin = std::numeric_limits<double>::infinity();
  for (int l = 0; l < m; ++l) {
    double s2 = 0.0;
    const double* al = col(l);
    for (std::size_t k = 0; k < n; ++k) s2 += al[k] * al[k];
    sigma2[static_cast<std::size_t>(l)] = s2;
    smax = std::max(smax, std::sqrt(s2));
    smin = std::min(smin, std::sqrt(s2));
  }
  if (!(smin > 0.0)) return fit;
  fit.condition = smax / smin;
  auto pinv_row = [&](int r, std::vector<double>& out) {
    out.assign(n, 0.0);
    for (int l = 0; l < m; ++l) {
      const double f = v[static_cast<std::size_t>(r * m + l)] / sigma2[static_cast<std::size_t>(l)];
      const double* al = col(l);
      for (std::size_t k = 0; k < n; ++k) out[k] += f * al[k];
    }
    for (std::size_t k = 0; k < n; ++k) out[k] *= std::sqrt(w[k]);
  };
  pinv_row(0, fit.value);
  pinv_row(1, fit.dxi);
  pinv_row(2, fit.deta);
  return fit;
}

/// Whether particle i lies on a free boundary the consistent surface does not close: its
/// neighbourhood is one-sided (the weighted mean offset of its neighbours exceeds a quarter of
/// their weighted mean distance; 0 inside a lattice, about 0.5 on a side) and the closure
/// does not hold its energy.
bool on_natural_surface(const HpmModel& m, std::size_t i) {
  if (m.closure && m.closure_owned[i]) return false;
  double sx = 0.0, sy = 0.0, sd = 0.0;
  m.for_each_neighbour(i, [&](std::size_t j, double, double, double, double, double w) {
    const double dx = m.ref_x[j] - m.ref_x[i], dy = m.ref_y[j] - m.ref_y[i];
    sx += w * dx;
    sy += w * dy;
    sd += w * std::hypot(dx, dy);
  });
  return std::hypot(sx, sy) > 0.25 * sd;
}

/// The nearest particle's linear MLS interpolant (exact for linear fields):
/// N_j(x) = (w_ij A_i^-1 r0_ij) . (x - X_i) for the neighbours j, N_i = 1 - sum_j N_j, and with
/// `gradient` the particles' own deformation-gradient operators combined with these weights.
void couple_linear(const HpmModel& m, PointCoupling& c, bool gradient) {
  const std::size_t i = c.nearest;
  const double dx = c.position.x - m.ref_x[i], dy = c.position.y - m.ref_y[i];
  std::vector<std::pair<std::size_t, double>> weight{{i, 1.0}};
  m.for_each_neighbour(i, [&](std::size_t j, double wax, double way, double, double, double) {
    weight.push_back({j, wax * dx + way * dy});
    weight.front().second -= weight.back().second;
  });
  // grad u at particle k = sum_j (u_j - u_k) (w_kj A_k^-1 r0_kj)^T, weighted by N_k.
  std::vector<std::pair<std::size_t, Vec2>> grad;
  if (gradient)
    for (const auto& [k, nk] : weight) {
      Vec2 self{0.0, 0.0};
      m.for_each_neighbour(k, [&](std::size_t j, double wax, double way, double, double, double) {
        grad.push_back({j, {nk * wax, nk * way}});
        self.x -= nk * wax;
        self.y -= nk * way;
      });
      grad.push_back({k, self});
    }
  // Merged by particle index: deterministic.
  std::vector<std::size_t> ks;
  for (const auto& [k, nk] : weight) ks.push_back(k);
  for (const auto& [k, g] : grad) ks.push_back(k);
  std::sort(ks.begin(), ks.end());
  ks.erase(std::unique(ks.begin(), ks.end()), ks.end());
  c.particles = ks;
  c.weights.assign(ks.size(), 0.0);
  auto slot = [&](std::size_t k) {
    return static_cast<std::size_t>(std::lower_bound(ks.begin(), ks.end(), k) - ks.begin());
  };
  for (const auto& [k, nk] : weight) c.weights[slot(k)] += nk;
  if (!gradient) return;
  c.grad_x.assign(ks.size(), 0.0);
  c.grad_y.assign(ks.size(), 0.0);
  for (const auto& [k, g] : grad) {
    c.grad_x[slot(k)] += g.x;
    c.grad_y[slot(k)] += g.y;
  }
}

}  // namespace

PointCoupling couple_point(const HpmModel& m, Vec2 x, const std::string& what, bool gradient,
                           int max_degree) {
  PointCoupling c;
  c.position = x;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double d2 = (m.ref_x[i] - x.x) * (m.ref_x[i] - x.x) + (m.ref_y[i] - x.y) * (m.ref_y[i] - x.y);
    if (d2 < best) {  // first of equally near particles wins: deterministic
      best = d2;
      c.nearest = i;
    }
  }
  c.distance = std::sqrt(best);
  const double h = m.spacing();
  // A point on a staircase surface can lie up to about 1.12 h from the nearest cell centre (a
  // narrow crest); 1.5 h accepts those and still refuses points well outside the solid.
  if (!(c.distance <= 1.5 * h))
    throw InputError(strprintf(
        "%s at (%s, %s) m is %s m from the nearest particle (spacing %s m): it lies outside the "
        "solid; move it inside the domain",
        what.c_str(), num(x.x).c_str(), num(x.y).c_str(), num(c.distance).c_str(),
        num(h).c_str()));

  // On a natural free surface (the paper's operator, and model corners and steep tops with the
  // consistent surface) the top particles' second derivatives carry an O(1) error; a cubic fit
  // extrapolating from them to the surface h/2 above amplifies it (Lamb's problem, staircase:
  // H/V +5.0 % at h = 1 m against +1.5 % linear), so such points keep the linear interpolant.
  if (on_natural_surface(m, c.nearest)) {
    c.degree = 1;
    couple_linear(m, c, gradient);
    return c;
  }

  // The support: particles within kCouplingRadius h of x reached from the nearest particle
  // through neighbour pairs whose both ends lie in that disc (breadth first).
  const double r2_max = kCouplingRadius * kCouplingRadius * h * h;
  auto inside = [&](std::size_t j) {
    const double dx = m.ref_x[j] - x.x, dy = m.ref_y[j] - x.y;
    return dx * dx + dy * dy <= r2_max;
  };
  std::vector<std::size_t> support{c.nearest};
  for (std::size_t head = 0; head < support.size(); ++head)
    m.for_each_neighbour(support[head], [&](std::size_t j, double, double, double, double, double) {
      if (inside(j) && std::find(support.begin(), support.end(), j) == support.end())
        support.push_back(j);
    });
  std::sort(support.begin(), support.end());  // by particle index: deterministic sums

  std::vector<double> xi(support.size()), eta(support.size()), w(support.size());
  for (std::size_t q = 0; q < support.size(); ++q) {
    xi[q] = (m.ref_x[support[q]] - x.x) / h;
    eta[q] = (m.ref_y[support[q]] - x.y) / h;
    w[q] = std::exp(-(xi[q] * xi[q] + eta[q] * eta[q]) / (kCouplingWidth * kCouplingWidth));
  }
  // The highest degree the particles determine well: cubic inside the solid and along flat or
  // curved surfaces; a thin feature (a ridge a few particles wide) falls back to lower ones.
  PolynomialFit fit;
  int degree = std::max(1, std::min(max_degree, kCouplingMaxDegree));
  for (; degree >= 1; --degree) {
    fit = fit_polynomial(xi, eta, w, degree);
    if (fit.condition <= kCouplingMaxCondition) break;
  }
  if (degree < 1)
    throw InputError(strprintf("%s at (%s, %s) m: the particles about it do not determine a "
                               "linear field (fewer than 3 or collinear); move it inside the solid",
                               what.c_str(), num(x.x).c_str(), num(x.y).c_str()));
  c.degree = degree;
  c.condition = fit.condition;
  c.particles = support;
  c.weights = fit.value;
  if (gradient) {
    c.grad_x.resize(support.size());
    c.grad_y.resize(support.size());
    for (std::size_t q = 0; q < support.size(); ++q) {
      c.grad_x[q] = fit.dxi[q] / h;
      c.grad_y[q] = fit.deta[q] / h;
    }
  }
  return c;
}

}  // namespace hpmseis::solver
