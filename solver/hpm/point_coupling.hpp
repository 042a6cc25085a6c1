#pragma once
// Coupling of a point (receiver or point source) at an arbitrary position x to the particles:
// a weighted least-squares polynomial fit about x,
//   u(x) ~ p(x) with p of degree d minimising sum_k w_k (p(X_k) - u_k)^2,
//   w_k = exp(-|X_k - x|^2 / (1.4 h)^2),
// over the particles within 6 h of x that are connected to the nearest particle through
// neighbour pairs inside that disc (the fit does not reach across a gap or notch). Then
// u(x) = sum_k N_k u_k and grad u(x) = sum_k grad N_k u_k, and both are exact for every
// polynomial of degree d. d is 3 where the particles determine a cubic (interior, flat and
// curved surfaces), else 2, else 1. Where the nearest particle lies on a natural free surface
// (one the consistent surface does not close: the paper's operator, model sides and corners),
// the nearest particle's linear MLS interpolant is used instead (degree 1), because the top
// particles' second derivatives carry an O(1) error there that a cubic would extrapolate. Exact for cubic fields, the value's error for
// a plane wave exp(i k.x) is O((k h)^4) in amplitude and O((k h)^4) in phase, the gradient's
// O((k h)^3); a linear interpolant has O((k h)^2) (the nearest particle's MLS one is 2.9 % off
// at k h = 0.34 inside a lattice, 7 % at a surface). At a surface, h/2 beyond the outermost
// particles, this is what makes a surface source's and receiver's Rayleigh amplitude right.
// A point force is spread with the same weights (the adjoint): f_k = N_k F, so the spread
// force tested against any polynomial field of degree d equals its point value (total force,
// point of action and second moments exact) and source-receiver reciprocity holds exactly. A
// moment source applies f_k = M grad N_k (point_sources.hpp).
#include <cstddef>
#include <string>
#include <vector>

#include "core/vec2.hpp"
#include "solver/hpm/hpm_model.hpp"

namespace hpmseis::solver {

struct PointCoupling {
  Vec2 position;                       ///< requested position (m)
  std::size_t nearest = 0;             ///< the particle nearest to x (where the fit starts)
  double distance = 0.0;               ///< |x - X_nearest| (m)
  int degree = 0;                      ///< polynomial degree the weights reproduce exactly
  double condition = 0.0;              ///< condition number of the weighted fit (scaled by h)
  std::vector<std::size_t> particles;  ///< k, increasing
  std::vector<double> weights;         ///< N_k
  std::vector<double> grad_x, grad_y;  ///< grad N_k (1/m): the gradient of the interpolant

  /// sum_k N_k f_k for a per-particle field f.
  double interpolate(const double* f) const {
    double s = 0.0;
    for (std::size_t q = 0; q < particles.size(); ++q) s += weights[q] * f[particles[q]];
    return s;
  }
};

/// Width of the Gaussian weight and support radius of the fit, in spacings h. A width of 1.4 h
/// makes it a least-squares fit over about 30 particles rather than nearly an interpolation
/// through the closest ten: at a surface the weights' absolute sum falls from about 25 to 8
/// (how much a point force excites, and a receiver picks up, the odd-even pattern) with the
/// same plane-wave error. At the radius the weight is 1e-8.
inline constexpr double kCouplingWidth = 1.4;
inline constexpr double kCouplingRadius = 6.0;
/// Highest degree tried; a fit whose condition number exceeds kCouplingMaxCondition is
/// refused and the next lower degree tried.
inline constexpr int kCouplingMaxDegree = 3;
inline constexpr double kCouplingMaxCondition = 1.0e5;

/// Builds the coupling; throws InputError naming `what` if x is farther than 1.5 spacings from
/// every particle (outside the solid). With `gradient`, grad_x, grad_y hold grad N_k(x);
/// without, they stay empty. `max_degree` (1 to 3) caps the degree (tests compare degrees).
PointCoupling couple_point(const HpmModel& model, Vec2 x, const std::string& what,
                           bool gradient = false, int max_degree = kCouplingMaxDegree);

}  // namespace hpmseis::solver
