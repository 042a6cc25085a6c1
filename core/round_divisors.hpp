#pragma once
// Round spacings that divide given lengths exactly, for "choose a spacing that divides it"
// messages (a 200 m box and h = 3 m: 2.5 m or 4 m, rather than 200 / 67 = 2.98507 m).
#include <cmath>
#include <string>
#include <vector>

#include "core/format.hpp"

namespace hpmseis {

struct RoundDivisors {
  double below = 0.0;  ///< the largest round divisor below h (0: none within a factor 10)
  double above = 0.0;  ///< the smallest round divisor above h (0: none within a factor 10)
};

/// Round numbers (two significant digits at most: 2.5, 4, 0.8, 12) that divide every length
/// into a whole number of cells (to 1e-9 of a cell), nearest to h on either side.
inline RoundDivisors round_divisors(const std::vector<double>& lengths, double h) {
  RoundDivisors r;
  if (!(h > 0.0) || !std::isfinite(h)) return r;
  auto divides = [&](double c) {
    for (const double l : lengths) {
      const double n = l / c;
      if (n < 1.0 || n > 1e9 || std::fabs(n - std::round(n)) > 1e-9 * std::max(1.0, n)) return false;
    }
    return true;
  };
  const int e0 = static_cast<int>(std::floor(std::log10(h)));
  for (int e = e0 - 2; e <= e0 + 1; ++e)
    for (int m = 10; m <= 99; ++m) {
      const double c = m * std::pow(10.0, e - 1);
      if (c < h / 10.0 || c > 10.0 * h || !divides(c)) continue;
      if (c < h * (1.0 - 1e-12) && c > r.below) r.below = c;
      if (c > h * (1.0 + 1e-12) && (r.above == 0.0 || c < r.above)) r.above = c;
    }
  return r;
}

/// "2.5 m or 4 m" (or one of them; "" when there is none).
inline std::string round_divisor_text(const std::vector<double>& lengths, double h) {
  const RoundDivisors r = round_divisors(lengths, h);
  if (r.below > 0.0 && r.above > 0.0) return num(r.below) + " m or " + num(r.above) + " m";
  if (r.below > 0.0) return num(r.below) + " m";
  if (r.above > 0.0) return num(r.above) + " m";
  return "";
}

}  // namespace hpmseis
