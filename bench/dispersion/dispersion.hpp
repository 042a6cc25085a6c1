#pragma once
// Dispersion analysis of the project's own HPM operator (docs/method.md, "Dispersion of the
// operator"). The operator is not re-implemented: particle sets come from the particlizer
// (particles::fill_lattice on a geometry::Domain), the model from solver::HpmModel with the
// given HpmParameters, and the stiffness K = -df/du is probed column by column with
// solver::internal_forces (small strain), so every kernel option is analysed as it runs.
//
//  * Bulk: the centre of a lattice patch; its symbol K(k) = sum_j K[c, j] exp(i k.(x_j - x_c))
//    gives the P and S phase velocities against the propagation angle.
//  * Half space: a strip periodic along its free surface (flat, or tilted y = x p/q with the
//    supercell of q columns and translation T = (q h, p h)), its deep particles clamped; the
//    Bloch matrix K_b(k) of one cell, K_b v = omega^2 M v, gives the Rayleigh mode.
//
// Units: h = 1, rho = 1, vs = 1 (mu = 1); vp from Poisson's ratio. Points per wavelength (ppw)
// are lambda_S / h at the wave's frequency f: ppw = vs / (f h). Phase velocities are given
//  * at fixed wavenumber k: the wavenumber the exact wave of that frequency has (the
//    definition of the independent re-implementation the analysis was checked against), and
//  * at fixed frequency: the wavenumber the discrete wave of that frequency has, found by
//    Newton's method from the fixed-k solution with the group velocity from the eigenvector
//    (Hellmann-Feynman); what a run with a source of frequency f propagates.
// Stormer-Verlet at time step dt (Courant number C = vp dt / h) maps a semi-discrete frequency
// omega to omega_d = (2 / dt) asin(omega dt / 2).
#include <complex>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "particlizer/lattice_fill.hpp"
#include "particlizer/particle_set.hpp"
#include "solver/hpm/hpm_model.hpp"

namespace hpmseis::dispersion {

/// The homogeneous medium in the analysis' units (h = rho = vs = 1).
struct Medium {
  double poisson = 0.25;
  double vp() const;   ///< sqrt(2 (1 - nu) / (1 - 2 nu))
  double vs() const { return 1.0; }
  double rayleigh() const;  ///< c_R (postproc::rayleigh_speed)
  solver::Material material() const;
};

/// Stormer-Verlet's frequency for a semi-discrete omega at dt = courant h / vp (NaN beyond
/// the stability limit omega dt = 2; courant 0: omega itself).
double verlet_frequency(double omega, double courant, double vp);
/// The inverse: the semi-discrete frequency Verlet turns into omega_d.
double verlet_inverse(double omega_d, double courant, double vp);
/// The semi-discrete frequency the fourth-order time scheme (solver::TimeScheme::fourth_order)
/// turns into omega_d: 4 sin^2(omega_d dt / 2) = z - z^2 / 12, z = (omega dt)^2.
double fourth_order_inverse(double omega_d, double courant, double vp);

/// What the probing measured about the operator (relative to the largest entry or norm).
struct OperatorChecks {
  double linearity = 0.0;    ///< |f(a u + b v) - a f(u) - b f(v)| / |f|, random u, v
  double symmetry = 0.0;     ///< |u.K v - v.K u| / (|u||K v|), random u, v over the whole set
  double translation = 0.0;  ///< the cell's rows and columns against their periodic images
  double hermitian = 0.0;    ///< |K_b - K_b^H| / |K_b| at a generic wavenumber
  std::size_t particles = 0, probes = 0;
};

/// The stiffness of a periodic particle structure restricted to one cell: entries
/// K[(i, a), (r', b)] of the probed set with the row particle i mapped to its cell particle r
/// (i = r + shift, shift a period vector), so that
///   K_b(k)[(r, a), (r', b)] = sum over entries value * exp(-i k . shift).
struct BlochOperator {
  struct Entry {
    int row, col;       ///< 2 r + a, 2 r' + b (cell particles r, r'; components a, b)
    double sx, sy;      ///< shift x_i - x_r (h)
    double value;       ///< K[(i, a), (r', b)]
  };
  std::vector<Entry> entries;
  std::vector<double> mass;  ///< rho V of each cell particle (1 / HpmModel::inv_mass)
  std::vector<double> x, y;  ///< reference positions of the cell particles (h)
  std::size_t dofs() const { return 2 * mass.size(); }
  /// K_b(k) (dense).
  Eigen::MatrixXcd matrix(double kx, double ky) const;
};

/// Maps particle i of the probed set to its cell particle r and the period vector
/// x_i - x_r; false when i has no image in the cell (the caller then treats a non-zero
/// response there as an error: the set is too small).
using Classifier = std::function<bool(std::size_t i, int& r, double& sx, double& sy)>;

/// Probes model at the cell particles: unit displacements of cell particles more than
/// 4 r_e + h apart at once (their responses, within 2 r_e of each, do not overlap; checked),
/// K = -f from solver::internal_forces. Throws std::runtime_error on a failed check.
BlochOperator probe_operator(const solver::HpmModel& model, const std::vector<std::size_t>& cell,
                             const Classifier& classify, OperatorChecks* checks);

/// Default Courant number of a run on this model: the project's default safety factor
/// (solver::TimeSettings) times vp dt_limit / h of solver::estimate_stability.
double default_courant(const solver::HpmModel& model, double vp);

/// A phase velocity in every variant (relative errors are c / c_exact - 1).
struct PhaseVelocity {
  double ppw = 0.0;           ///< lambda_S / h at the frequency
  double c_k = 0.0;           ///< semi-discrete, at the exact wave's wavenumber
  /// semi-discrete, at the frequency; NaN when the strip has no Rayleigh mode at the
  /// wavenumber of that frequency (it hybridises with spurious modes) or that wavenumber lies
  /// within 5 % of the Bragg condition k |T| = pi of a slope's cell
  double c_f = 0.0;
  double c_k_verlet = 0.0;    ///< with Verlet's time dispersion, at the exact wavenumber
  double c_f_verlet = 0.0;    ///< with Verlet's time dispersion, at the frequency (NaN as c_f)
  double c_f_fourth = 0.0;    ///< with the fourth-order scheme's, at the frequency (NaN as c_f)
  double group = 0.0;         ///< semi-discrete group velocity d omega / dk at the exact k
};

// ---------------------------------------------------------------------------------------------
// Bulk waves

class BulkAnalysis {
 public:
  /// A (2P + 1)^2 lattice patch, P = ceil(4 r_e) + 2 + extra_margin, probed at its centre.
  BulkAnalysis(const solver::HpmParameters& params, const Medium& medium, int extra_margin = 0);
  /// omega^2 of the S (wave 0) and P (wave 1) branch at wave vector k (1/h).
  double omega2(double kx, double ky, int wave) const;
  /// Phase velocity of wave (0 = S, 1 = P) along angle (rad) at S points per wavelength ppw_s
  /// (P at the same frequency, i.e. vp / vs times as many P points per wavelength).
  PhaseVelocity phase_velocity(int wave, double ppw_s, double angle, double courant) const;
  const OperatorChecks& checks() const { return checks_; }
  double courant() const { return courant_; }  ///< default Courant number (a lattice block)
  int patch_half() const { return half_; }

 private:
  Medium medium_;
  BlochOperator op_;
  OperatorChecks checks_;
  double courant_ = 0.0;
  int half_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Rayleigh waves on a half-space strip

struct StripSpec {
  particles::SurfaceMode surface = particles::SurfaceMode::staircase;
  int slope_p = 0, slope_q = 1;  ///< surface y = y0 + x p / q (q columns per cell)
  /// Fractional part of the strip's vertical thickness (h): at x = 0 the surface lies this far
  /// above a lattice cell edge (0: the box, its top row h/2 below the surface; on a slope a
  /// generic value keeps lattice points off the surface).
  double offset = 0.0;
  double depth = 100.0;          ///< depth of the strip perpendicular to the surface (h)
  int extra_columns = 0;         ///< columns added on each side beyond the margin
};

/// Selection data of a strip mode.
struct ModeInfo {
  double omega2 = 0.0;
  double top_fraction = 0.0;  ///< share of sum |u|^2 within lambda_R / 2 of the surface
  double roughness = 0.0;     ///< sum |u_a - u_b|^2 over vertical neighbours / sum |u|^2
  double group = 0.0;         ///< d omega / dk (Hellmann-Feynman)
  /// smooth (roughness < 1; a mode alternating along the column has about 4) and localised
  /// (top > 0.5)
  bool rayleigh = false;
};

struct RayleighResult {
  PhaseVelocity v;
  ModeInfo mode;
  int mode_index = 0;        ///< position among the strip's modes from the lowest
  std::size_t free_dofs = 0; ///< DOFs of the eigenproblem
  double free_depth = 0.0;   ///< depth of the free particles (h)
  std::string solver;        ///< "dense" or "shift-invert subspace iteration (...)"
};

class RayleighAnalysis {
 public:
  RayleighAnalysis(const solver::HpmParameters& params, const Medium& medium, const StripSpec& spec);
  /// The Rayleigh mode at S points per wavelength ppw (free particles within
  /// depth_wavelengths Rayleigh wavelengths of the surface, the rest clamped). `dense` solves
  /// the whole eigenproblem (a check of the targeted solver); k_scale != 1 solves at k_scale
  /// times the exact wavenumber (c_k is then omega / k there; a check of the Newton step).
  /// `spectrum` (optional; forces the dense solver) receives every mode's selection data,
  /// from the lowest.
  RayleighResult at(double ppw, double courant, double depth_wavelengths = 3.5,
                    bool dense = false, double k_scale = 1.0,
                    std::vector<ModeInfo>* spectrum = nullptr) const;
  /// Deepest free depth the strip supports in Rayleigh wavelengths at ppw.
  double max_depth_wavelengths(double ppw) const;
  const OperatorChecks& checks() const { return checks_; }
  double courant() const { return courant_; }  ///< default Courant number of the strip itself
  int columns() const { return columns_; }
  std::size_t particles() const { return n_particles_; }
  double period() const { return period_; }   ///< |T| (h)

 private:
  /// The mode at wavenumber k (c_k = omega / k, c_k_verlet, group; not c_f).
  RayleighResult solve_at(double ppw, double courant, double depth_wavelengths, bool dense,
                          double k, std::vector<ModeInfo>* spectrum) const;
  Medium medium_;
  BlochOperator op_;
  OperatorChecks checks_;
  std::vector<double> depth_;    ///< perpendicular depth of each cell particle below the surface
  std::vector<int> column_;      ///< column of each cell particle within the cell
  double tx_ = 0.0, ty_ = 0.0, period_ = 1.0;
  double courant_ = 0.0, strip_depth_ = 0.0, clamp_band_ = 0.0;
  int columns_ = 0;
  std::size_t n_particles_ = 0;
};

/// "mps", "quadratic", "uniform" -> the weight; throws std::invalid_argument otherwise.
WeightFunction parse_weight(const std::string& name);

}  // namespace hpmseis::dispersion
