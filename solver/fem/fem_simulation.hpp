#pragma once
// Explicit central differences for M a = f_ext - K u with lumped M, written as kick-drift-kick
// (the same Stormer-Verlet as HPM, so velocities are synchronised with displacements at t^n):
//   v^{n+1/2} = v^n + (dt/2) a^n,  u^{n+1} = u^n + dt v^{n+1/2},  v^{n+1} = v^{n+1/2} + (dt/2) a^{n+1}.
// The internal force is computed element by element (f_e = K_e u_e, shared matrices) and gathered
// per node in a fixed order, or, when most element matrices are distinct, row by row from the
// assembled symmetric block K (FemModel::assembled(), see fem_model.hpp: no element force
// buffer, about half the memory traffic). Either way each node's force is summed in a fixed
// order, so results are bitwise identical for any thread count. Point forces and
// receivers use the shape functions of the element that contains the point (the adjoint pair).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "solver/common/point_sources.hpp"
#include "solver/common/simulation.hpp"
#include "solver/fem/fem_model.hpp"

namespace hpmseis::solver::fem {

/// A point's coupling to mesh nodes: value(x) = sum_k N_k value_k.
struct NodeCoupling {
  std::size_t element = 0;
  double distance = 0.0;          ///< m outside the mesh (0 inside)
  std::size_t nodes[4] = {0, 0, 0, 0};
  double weights[4] = {0, 0, 0, 0};
  double grad_x[4] = {0, 0, 0, 0}, grad_y[4] = {0, 0, 0, 0};  ///< grad N_a at the point (1/m)
  double interpolate(const double* f) const {
    return weights[0] * f[nodes[0]] + weights[1] * f[nodes[1]] + weights[2] * f[nodes[2]] +
           weights[3] * f[nodes[3]];
  }
};

class FemSimulation final : public Simulation {
 public:
  /// Couples sources and receivers (InputError for a point outside the mesh), takes the
  /// stability limit dt <= 2 / omega_max_bound and picks dt with choose_time_step.
  /// `sponge` lists mesh nodes.
  FemSimulation(const FemModel& model, std::vector<PointSource> sources,
                std::vector<Receiver> receivers, const TimeSettings& time,
                Sponge sponge = Sponge{});

  const std::vector<NodeCoupling>& receiver_couplings() const { return receiver_coupling_; }
  const std::vector<NodeCoupling>& source_couplings() const { return source_coupling_; }
  /// The mesh node with the largest |v| (the default), and whether it lies in the sponge.
  InstabilityLocation locate_instability() const override;
  const Sponge& sponge() const { return sponge_; }

  void step() override;
  EnergyRecord energy() override;
  std::vector<ReceiverSample> sample_receivers() const override;
  FieldView fields() const override;
  std::size_t memory_bytes() const override;

  /// Sets u = 0 and v = given nodal velocities (free-vibration tests); t = 0.
  void set_initial_velocity(const std::vector<double>& vx, const std::vector<double>& vy);

 private:
  void save_solver_state(StateWriter& w) const override;
  void load_solver_state(StateReader& r) override;
  const FemModel& model_;
  std::vector<PointSource> sources_;
  Sponge sponge_;
  std::vector<NodeCoupling> source_coupling_, receiver_coupling_;
  std::vector<NodalWeights> source_weights_;  ///< views of source_coupling_ (or moment_)
  /// Moment sources: nodal force directions grad N_a (1/m) of the elements around the point,
  /// blended so that the force system is centred on it (empty for other sources).
  struct MomentCoupling {
    std::vector<std::size_t> nodes;
    std::vector<double> zero, grad_x, grad_y;
  };
  std::vector<MomentCoupling> moment_;
  MomentCoupling couple_moment(const NodeCoupling& c, double px, double py) const;

  NodeCoupling couple(double px, double py, const std::string& what) const;
  void element_forces();  ///< fe_ = K_e u_e for every element (set-up; no-op when assembled)
  /// a = -f / m from the element forces (per-node gather in CSR order) or the assembled K
  /// (set-up).
  void gather_acceleration();
  /// One step's opening half kick and drift, element forces, and the gather with the closing
  /// half kick of the internal force, in one parallel region.
  void internal_step(double dt);
  /// sum over force sources of F(t) . v(x_src), with v^{n+1/2} = v^n + (dt/2) a^n predicted
  /// at the source nodes (rounded exactly as the kick rounds it).
  double source_power_half(double t, double half_dt) const;
  void apply_sources(double t, bool kick);
  double source_power(double t) const;  ///< sum over force sources of F(t) . v(x_src)
  void apply_sponge();
  /// div v and curl v at the nodes (1/s) into div_, curl_.
  void velocity_div_curl() const;

  std::vector<double> sponge_factor_;             ///< exp(-gamma dt)
  std::vector<double> ux_, uy_, vx_, vy_, ax_, ay_;  ///< per node
  /// Per element: K_e u_e (8 values, dofs ux0 uy0 ux1 uy1 ...); empty with the assembled K.
  std::vector<double> fe_;
  mutable std::vector<double> div_, curl_, node_area_;  ///< snapshots with the P/S split
  double source_work_ = 0.0, sponge_loss_ = 0.0;
};

}  // namespace hpmseis::solver::fem
