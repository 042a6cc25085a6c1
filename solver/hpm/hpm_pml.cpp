#include "solver/hpm/hpm_pml.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace hpmseis::solver {

HpmPml::HpmPml(const HpmModel& m, const HpmPmlProfile& p, double dt) : model_(m) {
  if (m.parameters().nonlinear)
    throw InputError("hpm.absorber = \"cpml\" needs small strain (hpm.nonlinear = false)");
  const std::size_t n = m.size();
  const double inf = std::numeric_limits<double>::infinity();
  const double h = m.spacing();
  auto dist_x = [&](double x) {
    return std::min(p.left ? x - p.xmin : inf, p.right ? p.xmax - x : inf);
  };
  auto dist_y = [&](double y) {
    return std::min(p.bottom ? y - p.ymin : inf, p.top ? p.ymax - y : inf);
  };
  auto coefficients = [&](double dist, double& a, double& b) {
    a = 0.0;
    b = 1.0;
    if (!(dist < p.width)) return;
    const double depth = (p.width - std::max(dist, 0.0)) / p.width;
    const double d = p.d0 * depth * depth, alpha = p.alpha_max * (1.0 - depth);
    b = std::exp(-(d + alpha) * dt);
    a = d + alpha > 0.0 ? d * (b - 1.0) / (d + alpha) : 0.0;
  };
  // L: the layer; P = L and its neighbours (forces change); Q = P and every particle that has
  // a neighbour in P (stresses needed).
  std::vector<std::uint8_t> in_l(n, 0), in_p(n, 0), in_q(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = dist_x(m.ref_x[i]), dy = dist_y(m.ref_y[i]);
    if (dx < p.width || dy < p.width) {
      in_l[i] = 1;
      ++n_layer_;
    }
    if (dx < 0.75 * h || dy < 0.75 * h) edge_.push_back(static_cast<std::int32_t>(i));
  }
  for (std::size_t i = 0; i < n; ++i)
    if (in_l[i]) {
      in_p[i] = 1;
      m.for_each_neighbour(i, [&](std::size_t j, double, double, double, double, double) { in_p[j] = 1; });
    }
  for (std::size_t i = 0; i < n; ++i) {
    if (in_p[i]) in_q[i] = 1;
    m.for_each_neighbour(i, [&](std::size_t j, double, double, double, double, double) {
      if (in_p[j]) in_q[i] = 1;
    });
  }
  local_.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    if (in_q[i]) {
      local_[i] = static_cast<std::int32_t>(q_.size());
      q_.push_back(static_cast<std::int32_t>(i));
      in_p_.push_back(in_p[i]);
    }
  const std::size_t nq = q_.size();
  ax_.resize(nq);
  bx_.resize(nq);
  ay_.resize(nq);
  by_.resize(nq);
  for (std::size_t k = 0; k < nq; ++k) {
    const auto i = static_cast<std::size_t>(q_[k]);
    coefficients(dist_x(m.ref_x[i]), ax_[k], bx_[k]);
    coefficients(dist_y(m.ref_y[i]), ay_[k], by_[k]);
  }
  // The pairs, once: the nested neighbour searches stay out of the time loop.
  grad_begin_.assign(nq + 1, 0);
  force_begin_.assign(nq + 1, 0);
  for (std::size_t k = 0; k < nq; ++k) {
    const auto i = static_cast<std::size_t>(q_[k]);
    m.for_each_neighbour(i, [&](std::size_t j, double wax, double way, double, double, double) {
      grad_j_.push_back(static_cast<std::int32_t>(j));
      grad_wx_.push_back(wax);
      grad_wy_.push_back(way);
      if (!in_p_[k]) return;
      // j's own stress with its weights toward i (i in P gathers from itself) ...
      force_k_.push_back(static_cast<std::int32_t>(k));
      force_wx_.push_back(wax);
      force_wy_.push_back(way);
      // ... and neighbour j's stress with -g_ji (j's weights toward i).
      double gx = 0.0, gy = 0.0;
      m.for_each_neighbour(j, [&](std::size_t ii, double wx2, double wy2, double, double, double) {
        if (ii == i) {
          gx = wx2;
          gy = wy2;
        }
      });
      force_k_.push_back(local_[j]);
      force_wx_.push_back(-gx);
      force_wy_.push_back(-gy);
    });
    grad_begin_[k + 1] = static_cast<std::int64_t>(grad_j_.size());
    force_begin_[k + 1] = static_cast<std::int64_t>(force_k_.size());
  }
  for (auto* v : {&psi_h_[0], &psi_h_[1], &psi_h_[2], &psi_h_[3], &psi_f_[0], &psi_f_[1],
                  &psi_f_[2], &psi_f_[3], &s_plain_[0], &s_plain_[1], &s_plain_[2], &s_pml_[0],
                  &s_pml_[1], &s_pml_[2]})
    v->assign(nq, 0.0);
}

void HpmPml::reset() {
  for (auto* v : {&psi_h_[0], &psi_h_[1], &psi_h_[2], &psi_h_[3], &psi_f_[0], &psi_f_[1],
                  &psi_f_[2], &psi_f_[3]})
    std::fill(v->begin(), v->end(), 0.0);
}

void HpmPml::save(StateWriter& w) const {
  for (int c = 0; c < 4; ++c) {
    w.array("pml.psi_h" + std::to_string(c), psi_h_[c]);
    w.array("pml.psi_f" + std::to_string(c), psi_f_[c]);
  }
}

void HpmPml::load(StateReader& r) {
  for (int c = 0; c < 4; ++c) {
    r.array("pml.psi_h" + std::to_string(c), psi_h_[c]);
    r.array("pml.psi_f" + std::to_string(c), psi_f_[c]);
  }
}

std::size_t HpmPml::memory_bytes() const {
  // Per q: index, flag, 4 coefficients, 8 memory variables, 6 stresses, 2 CSR offsets.
  return q_.size() * (sizeof(std::int32_t) + 1 + 18 * sizeof(double) + 2 * sizeof(std::int64_t)) +
         (grad_j_.size() + force_k_.size()) * (sizeof(std::int32_t) + 2 * sizeof(double)) +
         local_.size() * sizeof(std::int32_t) + edge_.size() * sizeof(std::int32_t);
}

void HpmPml::clamp_edge(double* ux, double* uy, double* vx, double* vy) const {
  for (std::int32_t i : edge_) ux[i] = uy[i] = vx[i] = vy[i] = 0.0;
}

void HpmPml::correct(const double* ux, const double* uy, double* ax, double* ay, double* vx,
                     double* vy, double half_dt) {
  const HpmModel& m = model_;
  const std::size_t nq = q_.size();
  // Stresses V sigma from the plain and the stretched gradient (small strain).
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < nq; ++k) {
    const auto i = static_cast<std::size_t>(q_[k]);
    double h[4] = {0, 0, 0, 0};  // H_xx, H_xy, H_yx, H_yy
    for (std::int64_t e = grad_begin_[k]; e < grad_begin_[k + 1]; ++e) {
      const auto j = static_cast<std::size_t>(grad_j_[static_cast<std::size_t>(e)]);
      const double wax = grad_wx_[static_cast<std::size_t>(e)], way = grad_wy_[static_cast<std::size_t>(e)];
      const double dx = ux[j] - ux[i], dy = uy[j] - uy[i];
      h[0] += dx * wax;
      h[1] += dx * way;
      h[2] += dy * wax;
      h[3] += dy * way;
    }
    double ht[4];
    const double a_c[4] = {ax_[k], ay_[k], ax_[k], ay_[k]}, b_c[4] = {bx_[k], by_[k], bx_[k], by_[k]};
    for (int c = 0; c < 4; ++c) {
      psi_h_[c][k] = b_c[c] * psi_h_[c][k] + a_c[c] * h[c];
      ht[c] = h[c] + psi_h_[c][k];
    }
    const double vl = m.vol_lambda[i], vm = m.vol_mu[i];
    auto stress = [&](const double* g, double& sxx, double& syy, double& sxy) {
      const double tr = g[0] + g[3];
      sxx = vl * tr + 2.0 * vm * g[0];
      syy = vl * tr + 2.0 * vm * g[3];
      sxy = vm * (g[1] + g[2]);
    };
    stress(h, s_plain_[0][k], s_plain_[1][k], s_plain_[2][k]);
    stress(ht, s_pml_[0][k], s_pml_[1][k], s_pml_[2][k]);
  }
  // Force parts f_j,a^(c) = sum_i V sigma_i,ac (delta_ij sum_k g_ik,c - g_ij,c) over the
  // stresses of Q, gathered per receiving particle j of P from the precomputed pairs
  // (neighbourhoods are symmetric: the i with j in N(i) are the neighbours of j).
#pragma omp parallel for schedule(static)
  for (std::size_t kj = 0; kj < nq; ++kj) {
    if (!in_p_[kj]) continue;
    const auto j = static_cast<std::size_t>(q_[kj]);
    double fp[4] = {0, 0, 0, 0}, ft[4] = {0, 0, 0, 0};  // fx^(x), fx^(y), fy^(x), fy^(y)
    auto add = [&](std::size_t kq, double gx, double gy, double sign) {
      fp[0] += sign * s_plain_[0][kq] * gx;
      fp[1] += sign * s_plain_[2][kq] * gy;
      fp[2] += sign * s_plain_[2][kq] * gx;
      fp[3] += sign * s_plain_[1][kq] * gy;
      ft[0] += sign * s_pml_[0][kq] * gx;
      ft[1] += sign * s_pml_[2][kq] * gy;
      ft[2] += sign * s_pml_[2][kq] * gx;
      ft[3] += sign * s_pml_[1][kq] * gy;
    };
    for (std::int64_t e = force_begin_[kj]; e < force_begin_[kj + 1]; ++e) {
      const auto q = static_cast<std::size_t>(e);
      add(static_cast<std::size_t>(force_k_[q]), force_wx_[q], force_wy_[q], 1.0);
    }
    const double a_c[4] = {ax_[kj], ay_[kj], ax_[kj], ay_[kj]}, b_c[4] = {bx_[kj], by_[kj], bx_[kj], by_[kj]};
    for (int c = 0; c < 4; ++c) {
      psi_f_[c][kj] = b_c[c] * psi_f_[c][kj] + a_c[c] * ft[c];
      ft[c] += psi_f_[c][kj];
    }
    const double dfx = (ft[0] + ft[1]) - (fp[0] + fp[1]), dfy = (ft[2] + ft[3]) - (fp[2] + fp[3]);
    const double im = m.inv_mass[j];
    ax[j] += dfx * im;
    ay[j] += dfy * im;
    if (vx) {
      vx[j] += half_dt * dfx * im;
      vy[j] += half_dt * dfy * im;
    }
  }
}

}  // namespace hpmseis::solver
