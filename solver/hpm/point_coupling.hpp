#pragma once
// Coupling of a point (receiver or point source) at an arbitrary position x to the particles.
// Receivers interpolate with the MLS gradient of the nearest particle i:
//   v(x) = v_i + sum_j w_ij (v_j - v_i) (A_i^-1 r0_ij) . (x - X_i) = sum_k N_k v_k,
// exact for any linear field (sum N_k = 1, sum N_k X_k = x). A point force is spread with the
// same weights (the adjoint): f_k = N_k F, so total force and its point of action are exact
// and source-receiver reciprocity holds exactly.
#include <cstddef>
#include <vector>

#include "core/vec2.hpp"
#include "solver/hpm/hpm_model.hpp"

namespace hpmseis::solver {

struct PointCoupling {
  Vec2 position;                       ///< requested position (m)
  std::size_t nearest = 0;             ///< particle i the MLS expansion is centred on
  double distance = 0.0;               ///< |x - X_i| (m)
  std::vector<std::size_t> particles;  ///< k
  std::vector<double> weights;         ///< N_k
  std::vector<double> grad_x, grad_y;  ///< grad N_k (1/m): the gradient of the interpolant

  /// sum_k N_k f_k for a per-particle field f.
  double interpolate(const double* f) const {
    double s = 0.0;
    for (std::size_t q = 0; q < particles.size(); ++q) s += weights[q] * f[particles[q]];
    return s;
  }
};

/// Builds the coupling; throws InputError naming `what` if x is farther than one spacing from
/// every particle (outside the solid). With `gradient`, grad_x, grad_y hold the gradient of the
/// interpolant at x built from the particles' own gradient operators (two rings of particles;
/// weights N_k are 0 for the outer ones); without, they stay empty.
PointCoupling couple_point(const HpmModel& model, Vec2 x, const std::string& what,
                           bool gradient = false);

}  // namespace hpmseis::solver
