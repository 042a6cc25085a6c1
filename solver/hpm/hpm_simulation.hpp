#pragma once
// The HPM time stepper: kick-drift-kick Stormer-Verlet
//   v^{n+1/2} = v^n + (dt/2) a^n,  u^{n+1} = u^n + dt v^{n+1/2},  v^{n+1} = v^{n+1/2} + (dt/2) a^{n+1}
// with a = (f^el + f^art + f^ext(t)) / m. Velocities handed to the observer at t^n = n dt are
// v^n, synchronised with u^n. Simulation::run drives it (solver/common/simulation.hpp).
// With TimeScheme::fourth_order the kicks use the modified-equation acceleration
//   a* = a + (dt^2 / 12) (L a + g''),   L: the linearised internal force per mass, g = f^ext / m,
// which makes u^{n+1} - 2 u^n + u^{n-1} = dt^2 a*^n fourth order (Dablain 1986). The kick's
// v^n = (u^{n+1} - u^{n-1}) / (2 dt) is then still second order, u' + (dt^2 / 6) u''': the
// receivers get v^n - (dt^2 / 6) da/dt (da/dt from the receiver's last four accelerations),
// fourth order too; snapshots and the kinetic energy use v^n as it is.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/vec2.hpp"
#include "solver/hpm/active_region.hpp"
#include "solver/hpm/hpm_kernel.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "solver/hpm/hpm_pml.hpp"
#include "solver/hpm/point_coupling.hpp"
#include "solver/hpm/stability.hpp"
#include "solver/common/point_sources.hpp"
#include "solver/common/simulation.hpp"

namespace hpmseis::solver {

class HpmSimulation final : public Simulation {
 public:
  /// Couples sources and receivers, estimates the stable time step and picks dt.
  /// Throws InputError for a user dt above the stability limit or points outside the solid.
  HpmSimulation(const HpmModel& model, std::vector<PointSource> sources,
                std::vector<Receiver> receivers, const TimeSettings& time,
                Sponge sponge = Sponge{}, HpmPmlProfile pml = {});
  /// Particles inside the C-PML (0 without it).
  std::size_t pml_particles() const { return pml_ ? pml_->n_layer() : 0; }

  const std::vector<PointCoupling>& receiver_couplings() const { return receiver_coupling_; }
  const std::vector<PointCoupling>& source_couplings() const { return source_coupling_; }
  const Sponge& sponge() const { return sponge_; }

  void step() override;  ///< one full kick-drift-kick step (either scheme)
  EnergyRecord energy() override;
  std::vector<ReceiverSample> sample_receivers() const override;
  FieldView fields() const override;
  std::size_t memory_bytes() const override;

  /// Sets u = 0 and v = given velocities (for free-vibration tests); t = 0.
  void set_initial_velocity(const std::vector<double>& vx, const std::vector<double>& vy);
  /// Sets u and v (one value per particle, model order) at t = 0: an initial wavefield.
  void set_initial_state(const std::vector<double>& ux, const std::vector<double>& uy,
                         const std::vector<double>& vx, const std::vector<double>& vy);

  /// Share of the particle-steps so far that were computed (1 without the active region).
  std::optional<double> updated_fraction() const override;
  /// Time (s) from which every particle is updated (the active region covers the model), if so.
  std::optional<double> all_active_from() const { return all_active_from_; }

  /// Where the fastest mode of the start-up stability estimate lives (docs/stability.md, Guards).
  struct LimitingMode {
    std::vector<std::size_t> particles;  ///< the largest-amplitude particles, largest first
    double share = 0.0;            ///< share of the mode's energy on `particles`
    double lattice_dt_limit = 0.0; ///< 2 / omega_max of the infinite lattice of that material (NaN: none)
    double block_dt_limit = 0.0;   ///< the same for a free block (flat surfaces, right-angle corners)
  };
  const LimitingMode& limiting_mode() const { return limiting_mode_; }
  /// Neighbours of particle i, and a phrase for the place ("a corner, peak or thin feature
  /// with 3 neighbours", ...).
  std::size_t neighbour_count(std::size_t i) const;
  std::string describe_place(std::size_t i) const;

  /// The non-affine guard (docs/stability.md, Guards): E_na / max H (H: kinetic + elastic +
  /// artificial energy, its largest value over the checks so far) at the last energy check and
  /// the largest so far. E_na = sum_i g_i q_i, g_i = V_i (lambda + 2 mu)_i / (2 tr A_i), q_i
  /// the MLS residual: the energy an artificial force of modulus lambda + 2 mu would store.
  double nonaffine_fraction() const { return last_fraction_; }
  double max_nonaffine_fraction() const { return max_fraction_; }
  double max_nonaffine_time() const { return max_fraction_time_; }
  bool nonaffine_warned() const { return warned_; }
  /// Fractions at which the guard warns (once) and fails (when it has grown over the last
  /// kNonaffineGrowingChecks energy checks; never with time.allow_unstable).
  static constexpr double kNonaffineWarn = 0.3, kNonaffineFail = 1.0;
  static constexpr int kNonaffineGrowingChecks = 5;
  /// Particles closer than this many spacings to a point source are left out of E_na.
  static constexpr double kNonaffineSourceMask = 5.0;

  InstabilityLocation locate_instability() const override;
  std::string check_guards(const EnergyRecord& e) override;

 private:
  void save_solver_state(StateWriter& w) const override;
  void load_solver_state(StateReader& r) override;
  std::uint64_t medium_fingerprint() const;  ///< the particles' moduli and artificial force
  std::uint64_t particles_fingerprint() const;  ///< positions and masses
  /// The non-affine guard's records (so a resumed run neither repeats its warning nor forgets
  /// the growth), for save (StateWriter, const) and load (StateReader) alike.
  template <class Io, class Self>
  static void guard_records(Io& io, Self& s) {
    io.value("hpm.guard.last_nonaffine", s.last_nonaffine_);
    io.value("hpm.guard.last_fraction", s.last_fraction_);
    io.value("hpm.guard.max_fraction", s.max_fraction_);
    io.value("hpm.guard.max_fraction_time", s.max_fraction_time_);
    io.value("hpm.guard.max_energy", s.max_energy_);
    io.value("hpm.guard.fraction_at_warning", s.fraction_at_warning_);
    io.value("hpm.guard.warned", s.warned_);
    io.value("hpm.guard.growing_checks", s.growing_checks_);
  }
  void compute_acceleration(double t);  ///< a*^n of every particle (set-up)
  /// The fourth-order scheme's term: a += (dt^2 / 12) (L a + g''(t)), L a + g'' into lax_, lay_,
  /// over the active particles (null: all).
  void add_fourth_order_term(double t, const ActiveWork* active);
  /// Kicks v += (dt / 2) a* over the active particles (null: all).
  void half_kick(const ActiveWork* active);
  /// Fourth order: the receivers' accelerations a = a* - (dt^2 / 12)(L a + g'') at this step
  /// shift into receiver_accel_ (the newest four per receiver).
  void record_receiver_accelerations();
  void apply_sources(double t, bool kick);
  double source_power(double t) const;  ///< sum over force sources of F(t) . v(x_src)
  void apply_sponge();
  /// Starts the active region with the sources' particles and every particle not at rest.
  void reset_active_region();
  /// div v and curl v (1/s) of every particle into div_, curl_, from the MLS gradient.
  void velocity_div_curl() const;

  const HpmModel& model_;
  std::vector<PointSource> sources_;
  Sponge sponge_;
  std::vector<double> sponge_factor_;  ///< exp(-gamma dt)
  std::vector<PointCoupling> source_coupling_, receiver_coupling_;
  std::vector<PointCoupling> receiver_gradient_;  ///< with grad N_k; empty unless strain is asked
  std::vector<NodalWeights> source_weights_;  ///< views of source_coupling_

  std::vector<double> ux_, uy_, vx_, vy_, ax_, ay_;  ///< ax_, ay_: a*, the kicks' acceleration
  TimeScheme scheme_ = TimeScheme::verlet;
  std::vector<double> lax_, lay_;  ///< fourth order: L a + g'' (m/s^4); else empty
  /// Fourth order: per receiver (ax, ay) at steps n, n-1, n-2, n-3; else empty.
  static constexpr std::size_t kAccelHistory = 8;
  std::vector<double> receiver_accel_;
  mutable std::vector<double> div_, curl_;  ///< snapshots with the P/S split
  HpmScratch scratch_;
  double source_work_ = 0.0, sponge_loss_ = 0.0;
  std::optional<HpmPml> pml_;              ///< the C-PML, if asked (no sponge then)
  std::optional<ActiveRegion> active_;     ///< null: update every particle every step
  double updated_particle_steps_ = 0.0;
  std::optional<double> all_active_from_;

  // Guards.
  /// The `count` particles with the largest score (non-finite first), largest first.
  std::vector<std::size_t> top_particles(const std::vector<double>& score, std::size_t count) const;
  /// "particles 12, 13, 40 near (x, y) m, <place>" for the top particles.
  std::string describe_particles(const std::vector<std::size_t>& top) const;
  std::vector<double> nonaffine_weight_;  ///< g_i (Pa m^2 / m^2 = N/m per m)
  std::vector<char> in_absorber_;         ///< 1: inside the sponge or C-PML
  LimitingMode limiting_mode_;
  double last_nonaffine_ = 0.0, last_fraction_ = 0.0, max_fraction_ = 0.0, max_fraction_time_ = 0.0;
  double fraction_at_warning_ = 0.0, max_energy_ = 0.0;
  bool warned_ = false;
  int growing_checks_ = 0;  ///< consecutive checks with a larger fraction than the one before
};

}  // namespace hpmseis::solver
