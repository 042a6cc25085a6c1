#pragma once
// What the three solvers (HPM, FDM, FEM) share: point sources and receivers, time settings and
// the rule that picks dt from a stability limit, energy records, the Observer that receives
// results, and the time-loop driver Simulation::run (sampling, energy balance, blow-up guard).
// A solver implements step(), energy(), sample_receivers() and fields(); the solver libraries
// write no files.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/state_io.hpp"
#include "core/vec2.hpp"
#include "solver/common/wavelet.hpp"

namespace hpmseis::solver {

enum class SourceType {
  force,     ///< point line force amplitude * s(t) * direction (N/m)
  velocity,  ///< the paper's injection: v += amplitude * s(t) * direction (m/s) each step
  moment     ///< point moment tensor M s(t) (N m/m = N): equivalent body force -M . grad delta
};

/// Symmetric 2D moment tensor (N m per metre of thickness, i.e. N).
struct MomentTensor {
  double xx = 0.0, yy = 0.0, xy = 0.0;
};

struct PointSource {
  Vec2 position;                ///< m
  SourceType type = SourceType::force;
  Vec2 direction{1.0, 0.0};     ///< unit vector
  double amplitude = 1.0;       ///< N/m (force) or m/s (velocity); 1 for a moment source
  MomentTensor moment;          ///< moment sources only (N)
  Wavelet wavelet;
};

/// What a receiver records besides v and u (bit flags, Receiver::quantities); a solver computes
/// only what is asked.
enum ReceiverQuantity : unsigned {
  kReceiverAcceleration = 1u,  ///< ax, ay: the method's own a = dv/dt at t^n
  kReceiverStrain = 2u,        ///< exx, eyy, exy of the displacement
  kReceiverPressure = 4u,      ///< -(sxx + syy + szz) / 3 = -K (exx + eyy) (plane strain)
};

struct Receiver {
  std::string name;
  Vec2 position;  ///< m
  unsigned quantities = 0;     ///< ReceiverQuantity flags
  double bulk_modulus = 0.0;   ///< K = lambda + 2 mu / 3 at the receiver (Pa), for pressure
};

/// The time integrator. Both are explicit, two-level in (u, v) and symplectic for a linear
/// force; HPM offers both, FDM and FEM Verlet only.
enum class TimeScheme {
  /// Kick-drift-kick Stormer-Verlet: second order, stable for omega_max dt <= 2; waves run
  /// fast by (omega dt)^2 / 24 in phase velocity.
  verlet,
  /// The same step with the modified-equation acceleration a + (dt^2 / 12) (L a + g''), L the
  /// linearised force per mass and g the sources' acceleration (Dablain 1986): the two-step
  /// form u^{n+1} - 2 u^n + u^{n-1} = dt^2 (a + dt^2 (L a + g'') / 12) is fourth order,
  /// stable for omega_max dt <= sqrt(12), and costs a second (linearised) force evaluation.
  fourth_order
};

/// omega_max dt at the stability limit of `scheme` (2 for Verlet, sqrt(12) for fourth_order).
inline double stable_omega_dt(TimeScheme scheme) {
  return scheme == TimeScheme::fourth_order ? 3.4641016151377544 : 2.0;
}

struct TimeSettings {
  double duration = 0.0;          ///< s
  TimeScheme scheme = TimeScheme::verlet;
  std::optional<double> dt;       ///< user time step (s); default: safety * stability limit
  double safety = 0.8;            ///< default dt = safety * limit
  int sample_every = 1;           ///< receiver samples every this many steps
  int snapshot_every = 0;         ///< 0 = no snapshots
  bool snapshot_displacement = true;  ///< snapshots carry u (FDM tracks u on the grid only then)
  bool snapshot_div_curl = false;     ///< snapshots carry div v and curl v (the P/S split)
  int energy_every = 10;          ///< energy balance / blow-up check interval (steps)
  bool allow_unstable = false;    ///< stability studies: accept dt above the estimated limit
};

/// The largest stable time step of a discretisation and how it was found.
struct StabilityEstimate {
  double omega_max = 0.0;  ///< rad/s (0 when the limit comes from a Courant rule)
  double dt_limit = 0.0;   ///< s
  int iterations = 0;      ///< power iterations (0 for a closed-form limit)
  bool converged = true;   ///< false: an iteration did not settle (the limit keeps a margin)
  std::string method;      ///< one line for banners, e.g. "power iteration on M^-1 K (57 iterations)"
};

/// The time step chosen at set-up.
struct TimeStepInfo {
  double dt = 0.0;              ///< s
  std::size_t n_steps = 0;
  TimeScheme scheme = TimeScheme::verlet;
  StabilityEstimate stability;
  double vp_max = 0.0;          ///< m/s
  double spacing = 0.0;         ///< m: the h of the Courant number
  double courant = 0.0;         ///< vp_max dt / h
  bool user_dt = false;
  double courant_limit() const { return vp_max * stability.dt_limit / spacing; }
};

/// Picks dt for `settings` given the stability limit, with the rules every method shares: the
/// default is safety x limit shortened so that the run ends exactly at `duration`; a user dt
/// above the limit is refused unless allow_unstable; at most 1e9 steps. `what` names the
/// discretisation in messages ("particle set", "grid", "mesh"). Throws InputError with messages
/// that start "dt = " or "duration = ".
TimeStepInfo choose_time_step(const TimeSettings& settings, const StabilityEstimate& stability,
                              double vp_max, double spacing, const std::string& what);

struct ReceiverSample {
  double vx, vy, ux, uy;  ///< m/s, m/s, m, m at the receiver position
  // Only when the receiver asks for them (Receiver::quantities), else 0:
  double ax = 0.0, ay = 0.0;               ///< acceleration (m/s^2)
  double exx = 0.0, eyy = 0.0, exy = 0.0;  ///< strain (1): exy = (dux/dy + duy/dx) / 2
  double pressure = 0.0;                   ///< Pa: -K (exx + eyy)
};

/// Strain and pressure of a sample from the displacement gradient at the receiver.
inline void set_strain(ReceiverSample& s, const Receiver& r, double dux_dx, double dux_dy,
                       double duy_dx, double duy_dy) {
  s.exx = dux_dx;
  s.eyy = duy_dy;
  s.exy = 0.5 * (dux_dy + duy_dx);
  if (r.quantities & kReceiverPressure) s.pressure = -r.bulk_modulus * (dux_dx + duy_dy);
}

struct EnergyRecord {
  double time = 0.0;
  double kinetic = 0.0, elastic = 0.0, artificial = 0.0;  ///< J per m thickness
  double source_work = 0.0;  ///< work done by the sources since t = 0
  double sponge_loss = 0.0;  ///< energy taken out by the absorbing layer since t = 0
  /// false when an absorber takes energy that is not counted (the FDM C-PML): balance() is
  /// then not a conservation check.
  bool balance_exact = true;
  double total() const { return kinetic + elastic + artificial; }
  /// H - W + D: constant (H0) up to the integrator's O(dt^2) error.
  double balance() const { return total() - source_work + sponge_loss; }
};

/// A graded absorbing layer (Cerjan et al. 1985) on the velocity unknowns (particles,
/// grid or mesh nodes): after every step v_i <- v_i exp(-gamma_i dt), an exact integration of
/// the viscous force -gamma m v. The energy it removes is counted in EnergyRecord::sponge_loss.
struct Sponge {
  std::vector<std::int32_t> node;  ///< unknown (particle / node) indices
  std::vector<double> gamma;       ///< 1/s
  double width = 0.0;              ///< m (for reports)
  double gamma_max = 0.0;          ///< 1/s (for reports)
};

/// gamma(d) = gamma_max (1 - d / W)^2 for a distance d < W (m) from an absorbing boundary, 0
/// beyond; gamma_max = 3 vp ln(1/R) / (2 W) with R = 1e-3 (the amplitude reflected at normal
/// incidence by a layer of this profile).
struct SpongeProfile {
  double width = 0.0;      ///< W (m)
  double gamma_max = 0.0;  ///< 1/s
  static SpongeProfile for_velocity(double width, double vp);
  double gamma(double distance) const {
    if (!(distance < width)) return 0.0;
    const double s = 1.0 - distance / width;
    return gamma_max * s * s;
  }
};

/// Read-only view of the fields at one time, for snapshots. The unknowns are points: particles,
/// grid nodes (x fastest) or mesh nodes.
struct FieldView {
  enum class Layout { points, grid, quads };
  Layout layout = Layout::points;
  std::size_t n = 0;
  double time = 0.0;
  const double *ref_x = nullptr, *ref_y = nullptr;  ///< points and quads: positions (m)
  const double *ux = nullptr, *uy = nullptr, *vx = nullptr, *vy = nullptr;
  /// div v = dvx/dx + dvy/dy and curl v = dvy/dx - dvx/dy (1/s) from the method's own spatial
  /// derivative; only when snapshot_div_curl is set (nullptr otherwise). P waves carry the
  /// divergence, S waves the curl.
  const double *div = nullptr, *curl = nullptr;
  // grid: nx x ny nodes at (x0 + i h, y0 + j h), index i + nx j
  int nx = 0, ny = 0;
  double x0 = 0.0, y0 = 0.0, h = 0.0;
  // quads: n_cells x 4 node indices, counter-clockwise
  const std::int32_t* cells = nullptr;
  std::size_t n_cells = 0;
};

struct ProgressInfo {
  std::size_t step = 0, n_steps = 0;
  double time = 0.0;
};

class Simulation;

class Observer {
 public:
  virtual ~Observer() = default;
  /// Receiver values at time t (one per receiver, in scene order); first call at t = 0.
  virtual void samples(double t, const std::vector<ReceiverSample>& values) = 0;
  virtual void snapshot(std::size_t /*index*/, const FieldView& /*fields*/) {}
  virtual void energy(const EnergyRecord& /*e*/) {}
  virtual void progress(const ProgressInfo& /*p*/) {}
  /// Asked after each step's outputs: true makes run() write a checkpoint (checkpoint()) and
  /// return with RunResult::interrupted (a signal arrived).
  virtual bool stop_requested() { return false; }
  /// Asked after each step's outputs: true makes run() call checkpoint() now.
  virtual bool checkpoint_due(std::size_t /*step*/) { return false; }
  /// Saves the state at the current step (sim.save_state) with the observer's own.
  virtual void checkpoint(const Simulation& /*sim*/) {}
  /// At the last step, after its regular outputs and before the energy check that only the
  /// end of the run forces: the state a longer run would have at this step, so a completed run
  /// can be continued to a longer duration (load_state with more steps) bitwise.
  virtual void final_state(const Simulation& /*sim*/) {}
  /// A guard's warning during the run (Simulation::check_guards), once per kind.
  virtual void warning(double /*t*/, const std::string& /*text*/) {}
};

/// Where a blow-up sits (Simulation::locate_instability), for its message.
struct InstabilityLocation {
  std::string where;      ///< e.g. "the largest velocities are at particles 12, 13 near (3, -1) m"
  std::string advice;     ///< advice that fits the place; empty: the time-step advice alone
  bool feature = false;   ///< at a corner or thin feature (few neighbours): smoothing it helps
  bool absorber = false;  ///< inside the absorbing layer
  std::ptrdiff_t point = -1;  ///< the point (particle, grid or mesh node) named, if one
};

struct RunResult {
  std::size_t steps_done = 0;
  double end_time = 0.0;
  double energy_balance_error = 0.0;  ///< max |H - H0 - W + D| / max(H, |W|) over the checks; NaN when not exact (C-PML)
  double max_energy = 0.0;
  double seconds_compute = 0.0, seconds_observer = 0.0;
  bool interrupted = false;  ///< stopped early at the observer's request (checkpoint written)
};

/// What the time loop carries from step to step besides the solver's fields: the energy
/// balance check's extremes and the snapshot count. Part of a checkpoint.
struct LoopState {
  bool started = false;  ///< the t = 0 outputs are done
  double h0 = 0.0, max_error = 0.0, max_scale = 0.0, max_work = 0.0, max_energy = 0.0;
  bool balance_exact = true;
  std::uint64_t n_snapshot = 0;
};

/// A time-stepping solver. Derived classes set up the time step (info_) in their constructor
/// and implement one step; run() is the same loop for every method.
class Simulation {
 public:
  virtual ~Simulation() = default;
  Simulation(const Simulation&) = delete;  // solvers hold views into their own arrays
  Simulation& operator=(const Simulation&) = delete;

  const TimeStepInfo& time_step() const { return info_; }
  /// Output cadence in steps (the time step is not affected): receivers every sample_every
  /// steps (>= 1), snapshots every snapshot_every steps (0 = none), and what snapshots carry.
  /// Call it before the run; snapshot-only arrays are allocated (or freed) here.
  void set_output_intervals(int sample_every, int snapshot_every, bool snapshot_displacement = true,
                            bool snapshot_div_curl = false);
  /// Energy balance and blow-up check every `every` steps (>= 1; default 10) and at the end.
  void set_energy_interval(int every) { settings_.energy_every = every < 1 ? 1 : every; }

  /// Runs the remaining steps (all of them, or those after a restored checkpoint). Throws
  /// RuntimeFailure on blow-up (a non-finite sample, or energy that the sources cannot explain)
  /// after the observer has seen every completed sample.
  RunResult run(Observer& observer);

  /// The evolving state at t^n (step, loop state, every field the next steps read) with a
  /// fingerprint of the set-up (dt, steps, output cadence, model geometry).
  void save_state(StateWriter& w) const;
  /// Restores a state written by save_state of an identically set-up run; throws InputError
  /// naming the first difference otherwise. run() then continues from that step, and the
  /// results are bitwise those of an uninterrupted run. `extend`: the run may have another
  /// number of steps than the one that wrote the state (a run continued to another end with
  /// the same dt), as long as it ends after the state's step.
  void load_state(StateReader& r, bool extend = false);

  /// One full time step t^n -> t^{n+1}.
  virtual void step() = 0;
  /// Energies at t^n (kinetic with the velocities synchronised to t^n).
  virtual EnergyRecord energy() = 0;
  /// Receiver values at t^n, in receiver order.
  virtual std::vector<ReceiverSample> sample_receivers() const = 0;
  /// The fields at t^n, for snapshots.
  virtual FieldView fields() const = 0;
  /// Bytes held by the solver's arrays.
  virtual std::size_t memory_bytes() const = 0;
  /// Share of the point-steps so far that the solver computed, when it skips points at rest
  /// (HPM's active region); empty when it updates every point every step.
  virtual std::optional<double> updated_fraction() const { return std::nullopt; }

  /// Where the largest motion is now, for blow-up messages. The default finds the point with
  /// the largest |v| in fields(); a solver may say more (neighbours, surfaces, absorbers).
  virtual InstabilityLocation locate_instability() const;
  /// Called after every energy check with its record: a solver's own guards (HPM: growth of
  /// non-affine, particle-scale motion). Returns a warning to log (empty: none) or throws
  /// RuntimeFailure.
  virtual std::string check_guards(const EnergyRecord& /*e*/) { return {}; }

  std::size_t steps_done() const { return step_; }
  double time() const { return static_cast<double>(step_) * info_.dt; }

 protected:
  /// `what` names the discretisation in messages ("particle set", "grid", "mesh").
  Simulation(const TimeSettings& settings, std::vector<Receiver> receivers, std::string what);
  /// Called by set_output_intervals: a solver with snapshot-only arrays sizes them here.
  virtual void output_settings_changed() {}
  /// The end of a blow-up message: where (locate_instability) and what to do about it, which
  /// depends on who chose dt and on the place.
  std::string blow_up_advice() const;
  /// The solver's part of save_state / load_state: every array and accumulator that step()
  /// changes, and a fingerprint of its model (load checks it with StateReader::same).
  virtual void save_solver_state(StateWriter& w) const = 0;
  virtual void load_solver_state(StateReader& r) = 0;

  TimeSettings settings_;
  TimeStepInfo info_;
  std::vector<Receiver> receivers_;
  std::string what_;
  std::size_t step_ = 0;
  LoopState loop_;
};

}  // namespace hpmseis::solver
