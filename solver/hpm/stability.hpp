#pragma once
// Largest stable time step of kick-drift-kick Stormer-Verlet, dt <= 2 / omega_max, with
// omega_max^2 the largest eigenvalue of M^-1 K (K: the linearised HPM stiffness including the
// artificial force) on the actual particle set. Corners, thin features
// and the artificial force set omega_max, so it is measured, not taken from a Courant rule.
#include <cstddef>
#include <vector>

#include "solver/common/simulation.hpp"
#include "solver/hpm/hpm_model.hpp"

namespace hpmseis::solver {


/// Power iteration on M^-1 K (M-inner product, Rayleigh quotient), deterministic start
/// vector; stops when the quotient changes by less than `tolerance` (relative) over 5
/// consecutive iterations, or after max_iterations (then dt_limit keeps a 5 % margin).
/// Throws InputError when the operator is not finite or has no stiffness.
/// `mode` (optional) receives m_i |x_i|^2 of the final iterate x (M-normalised), i.e. how the
/// fastest mode's energy is distributed over the particles: it is localised at the feature
/// that limits dt (a corner, peak or thin ridge), spread out when the bulk does.
StabilityEstimate estimate_stability(const HpmModel& model, int max_iterations = 400,
                                     double tolerance = 1e-5, std::vector<double>* mode = nullptr);

/// omega_max (rad/s) of the infinite regular lattice (spacing h of the model, its influence
/// radius, weight and artificial-force factor) of the material of particle i (its lambda/rho,
/// mu/rho and E_hat/E): the bulk value the particle set would have without surfaces and
/// features. Bloch analysis: the response of the centre of a small lattice patch to unit
/// displacements gives the dynamical matrix D(k), maximised over a grid of wave vectors.
double lattice_omega_max(const HpmModel& model, std::size_t i);

/// Side (particles) of the reference block of block_omega_max.
constexpr int kBlockSide = 16;
/// omega_max (rad/s) of a free kBlockSide x kBlockSide block of lattice particles of the
/// material of particle i (as lattice_omega_max): flat surfaces and right-angle corners, which
/// every box or staircase model has, so a model below it has a feature that costs dt.
double block_omega_max(const HpmModel& model, std::size_t i);

/// max_i vp_i from the model's moduli: vp^2 = (lambda + 2 mu) / rho.
double max_p_velocity(const HpmModel& model);

}  // namespace hpmseis::solver
