#pragma once
// The HPM time stepper: kick-drift-kick Stormer-Verlet (hpm.md 5.1)
//   v^{n+1/2} = v^n + (dt/2) a^n,  u^{n+1} = u^n + dt v^{n+1/2},  v^{n+1} = v^{n+1/2} + (dt/2) a^{n+1}
// with a = (f^el + f^art + f^ext(t)) / m. Velocities handed to the observer at t^n = n dt are
// v^n, synchronised with u^n. Simulation::run drives it (solver/common/simulation.hpp).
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

  void step() override;  ///< one full kick-drift-kick step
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

 private:
  void save_solver_state(StateWriter& w) const override;
  void load_solver_state(StateReader& r) override;
  void compute_acceleration(double t);  ///< a^{n}, and the closing half kick of v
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
  std::vector<NodalWeights> source_weights_;  ///< views of source_coupling_

  std::vector<double> ux_, uy_, vx_, vy_, ax_, ay_;
  mutable std::vector<double> div_, curl_;  ///< snapshots with the P/S split
  HpmScratch scratch_;
  double source_work_ = 0.0, sponge_loss_ = 0.0;
  std::optional<HpmPml> pml_;              ///< the C-PML, if asked (no sponge then)
  std::optional<ActiveRegion> active_;     ///< null: update every particle every step
  double updated_particle_steps_ = 0.0;
  std::optional<double> all_active_from_;
};

}  // namespace hpmseis::solver
