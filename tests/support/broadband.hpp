#pragma once
// A broadband initial velocity for free-vibration tests: smooth modes plus 10 % white noise,
// so that every mode of the particle set is excited, the fastest (which sets dt) included.
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include "solver/hpm/hpm_model.hpp"

namespace hpmseis::testing {

inline void broadband_velocity(const solver::HpmModel& m, std::vector<double>& vx,
                               std::vector<double>& vy, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  vx.resize(m.size());
  vy.resize(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    vx[i] = std::sin(0.2 * m.ref_x[i]) * std::cos(0.13 * m.ref_y[i]) + 0.1 * u(rng);
    vy[i] = std::cos(0.17 * m.ref_x[i] + 0.3) * std::sin(0.11 * m.ref_y[i]) + 0.1 * u(rng);
  }
}

}  // namespace hpmseis::testing
