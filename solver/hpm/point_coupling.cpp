#include "solver/hpm/point_coupling.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::solver {

PointCoupling couple_point(const HpmModel& m, Vec2 x, const std::string& what, bool gradient) {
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
  // A point on a staircase surface can lie up to about 1.12 h from the nearest cell centre (a
  // narrow crest); 1.5 h accepts those and still refuses points well outside the solid.
  if (!(c.distance <= 1.5 * m.spacing()))
    throw InputError(strprintf(
        "%s at (%s, %s) m is %s m from the nearest particle (spacing %s m): it lies outside the "
        "solid; move it inside the domain",
        what.c_str(), num(x.x).c_str(), num(x.y).c_str(), num(c.distance).c_str(),
        num(m.spacing()).c_str()));
  const std::size_t i = c.nearest;
  const double dx = x.x - m.ref_x[i], dy = x.y - m.ref_y[i];
  // N_j(x) = (w_ij A_i^-1 r0_ij) . (x - X_i) for the neighbours j, N_i = 1 - sum_j N_j: the
  // MLS interpolant of particle i, exact for linear fields.
  double self = 1.0;
  m.for_each_neighbour(i, [&](std::size_t j, double wax, double way, double, double, double) {
    const double nj = wax * dx + way * dy;
    if (nj != 0.0) {
      c.particles.push_back(j);
      c.weights.push_back(nj);
      self -= nj;
    }
  });
  c.particles.insert(c.particles.begin(), i);
  c.weights.insert(c.weights.begin(), self);
  if (!gradient) return c;
  // The gradient at x: the particles' own deformation-gradient operators (particle k's
  // grad u = sum_j (u_j - u_k) (w_kj A_k^-1 r0_kj)^T) interpolated with the weights N_k(x).
  // Centred on x (sum_k N_k X_k = x), zero sum, and sum_j X_j grad N_j^T = I exactly.
  std::map<std::size_t, std::pair<double, double>> grad;
  for (std::size_t q = 0; q < c.particles.size(); ++q) {
    const std::size_t k = c.particles[q];
    const double nk = c.weights[q];
    double sx = 0.0, sy = 0.0;
    m.for_each_neighbour(k, [&](std::size_t j, double wax, double way, double, double, double) {
      grad[j].first += nk * wax;
      grad[j].second += nk * way;
      sx += wax;
      sy += way;
    });
    grad[k].first -= nk * sx;
    grad[k].second -= nk * sy;
  }
  std::map<std::size_t, double> weight;
  for (std::size_t q = 0; q < c.particles.size(); ++q) weight[c.particles[q]] = c.weights[q];
  c.particles.clear();
  c.weights.clear();
  for (const auto& [k, g] : grad) {  // by particle index: deterministic
    c.particles.push_back(k);
    const auto w = weight.find(k);
    c.weights.push_back(w == weight.end() ? 0.0 : w->second);
    c.grad_x.push_back(g.first);
    c.grad_y.push_back(g.second);
  }
  return c;
}

}  // namespace hpmseis::solver
