#pragma once
// The MLS weight w(r) of HPM (docs/method.md), shared by the solver and by the particlizer's check
// of each particle's moment matrix A_i = sum_j w_ij r0_ij r0_ij^T.
#include <cmath>
#include <cstddef>
#include <vector>

namespace hpmseis {

/// w(r) on 0 < r < r_e. Symmetric (radial) and positive inside r_e.
enum class WeightFunction {
  mps,        ///< r_e / r - 1  (Koshizuka's MPS kernel; the default)
  uniform,    ///< 1
  quadratic,  ///< (1 - r / r_e)^2
};

inline double weight(WeightFunction f, double r, double re) {
  switch (f) {
    case WeightFunction::mps: return re / r - 1.0;
    case WeightFunction::uniform: return 1.0;
    case WeightFunction::quadratic: return (1.0 - r / re) * (1.0 - r / re);
  }
  return 0.0;
}

inline const char* weight_name(WeightFunction f) {
  switch (f) {
    case WeightFunction::mps: return "mps (re/r - 1)";
    case WeightFunction::uniform: return "uniform (1)";
    case WeightFunction::quadratic: return "quadratic ((1 - r/re)^2)";
  }
  return "?";
}

/// Condition number of the symmetric 2x2 matrix [[xx, xy], [xy, yy]] (infinity when singular
/// or indefinite).
inline double condition_number_2x2(double xx, double xy, double yy) {
  const double m = 0.5 * (xx + yy);
  const double d = std::hypot(0.5 * (xx - yy), xy);
  const double lmax = m + d, lmin = m - d;
  if (!(lmin > 1e-14 * lmax)) return INFINITY;
  return lmax / lmin;
}

}  // namespace hpmseis
