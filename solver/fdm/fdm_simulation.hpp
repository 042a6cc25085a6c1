#pragma once
// The FDM time stepper. Leap-frog on the staggered grid, with the velocities of the half steps
// and the stresses at t^n:
//   sigma^{n+1} = sigma^n + dt C D v^{n+1/2},  v^{n+3/2} = v^{n+1/2} + dt b (D^T sigma^{n+1} + f(t^{n+1}))
// which is the same Stormer-Verlet as HPM and FEM with v^{n+1} = (v^{n+1/2} + v^{n+3/2}) / 2:
// receivers, energies and snapshots report that synchronised v^{n+1}, and u^{n+1} = u^n +
// dt v^{n+1/2}. Point forces and receivers use bilinear weights on the vx and vy grids (the
// adjoint pair, so reciprocity holds); the force on a velocity node is N_k F / m_k with the node
// mass m_k = rho h^2 (h^2 / 2 on a boundary line).
#include <cstddef>
#include <vector>

#include "solver/common/simulation.hpp"
#include "solver/fdm/fdm_model.hpp"

namespace hpmseis::solver::fdm {

/// A point's bilinear coupling to the nodes of one staggered velocity grid.
struct GridCoupling {
  std::size_t nodes[4] = {0, 0, 0, 0};  ///< indices into the vx (or vy) array
  double weights[4] = {0, 0, 0, 0};     ///< sum 1, exact for linear fields
  double interpolate(const double* f) const {
    return weights[0] * f[nodes[0]] + weights[1] * f[nodes[1]] + weights[2] * f[nodes[2]] +
           weights[3] * f[nodes[3]];
  }
};

struct PointGridCoupling {
  GridCoupling vx, vy;
};

class FdmSimulation final : public Simulation {
 public:
  /// Couples sources and receivers (InputError for a point outside the grid), takes the
  /// Courant limit for dt and picks dt with choose_time_step. `sponge` gives the damping
  /// profile of the absorbing sides (ignored when no side is absorbing).
  FdmSimulation(const FdmModel& model, std::vector<PointSource> sources,
                std::vector<Receiver> receivers, const TimeSettings& time,
                AbsorbingSides absorbing = {}, SpongeProfile sponge = {});

  void step() override;
  EnergyRecord energy() override;
  std::vector<ReceiverSample> sample_receivers() const override;
  /// Velocities (and displacements) averaged onto the normal nodes: a grid layout.
  FieldView fields() const override;
  std::size_t memory_bytes() const override;

  const Grid& grid() const { return model_.grid; }
  /// Number of velocity nodes damped by the sponge.
  std::size_t sponge_nodes() const;

 private:
  const FdmModel& model_;
  std::vector<PointSource> sources_;
  std::vector<PointGridCoupling> source_coupling_, receiver_coupling_;
  // ... the helper adds the state here
};

}  // namespace hpmseis::solver::fdm
