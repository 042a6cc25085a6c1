#include "solver/hpm/point_coupling.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::solver {

PointCoupling couple_point(const HpmModel& m, Vec2 x, const std::string& what) {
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
  return c;
}

}  // namespace hpmseis::solver
