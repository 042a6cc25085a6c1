#pragma once
// Point sources on nodal unknowns (particles of HPM, mesh nodes of FEM): a source couples to
// nodes k with weights N_k (sum 1; the receivers' interpolation weights, so the pair is
// adjoint). A force F(t) = amplitude s(t) direction adds the acceleration N_k F / m_k; a
// velocity source (the paper's injection) adds N_k amplitude s(t) direction to v_k after the
// closing half kick, and its kinetic energy counts as source work. A moment source M s(t)
// applies the nodal forces f_k = s(t) M grad N_k(x_s): their virtual work is M : grad u(x_s)
// (the equivalent body force -M . grad delta), they add up to zero force and their first moment
// sum_k f_k X_k^T is M exactly wherever the interpolation reproduces linear fields.
#include <cstddef>
#include <vector>

#include "solver/common/simulation.hpp"

namespace hpmseis::solver {

/// A point's nodes and weights (views into the solver's own coupling).
struct NodalWeights {
  const std::size_t* nodes = nullptr;
  const double* weights = nullptr;
  std::size_t n = 0;
  const double* grad_x = nullptr;  ///< dN_k/dx at the point (1/m); moment sources need them
  const double* grad_y = nullptr;  ///< dN_k/dy (1/m)
  double interpolate(const double* f) const {
    double s = 0.0;
    for (std::size_t q = 0; q < n; ++q) s += weights[q] * f[nodes[q]];
    return s;
  }
};

/// The nodal fields a source acts on (m/s, m/s^2).
struct NodalState {
  double *vx, *vy, *ax, *ay;
  const double* inv_mass;  ///< 1 / m_k
};

/// Adds the force sources' accelerations at time t to a, and with `kick` their share of the
/// closing half kick (dt/2) to v; with `kick`, applies the velocity sources and adds their
/// kinetic energy m (v . dv + |dv|^2 / 2) to `source_work`.
void apply_point_sources(const std::vector<PointSource>& sources,
                         const std::vector<NodalWeights>& coupling, double t, double half_dt,
                         bool kick, NodalState state, double& source_work);

/// Adds `scale` x the force and moment sources' accelerations at time t to (ax, ay) (the
/// building block of the fourth-order scheme's source term; velocity sources add nothing).
void add_source_accelerations(const std::vector<PointSource>& sources,
                              const std::vector<NodalWeights>& coupling, double t, double scale,
                              double* ax, double* ay, const double* inv_mass);

/// Applies the velocity sources at time t (as apply_point_sources with `kick` does) and adds
/// their kinetic energy to `source_work`; force and moment sources are left out.
void inject_velocity_sources(const std::vector<PointSource>& sources,
                             const std::vector<NodalWeights>& coupling, double t, NodalState state,
                             double& source_work);

/// The nodal force of moment source `src` on its q-th node at time t (N/m).
inline Vec2 moment_nodal_force(const PointSource& src, const NodalWeights& c, std::size_t q,
                               double t) {
  const double s = src.wavelet.value(t);
  const MomentTensor& m = src.moment;
  return {s * (m.xx * c.grad_x[q] + m.xy * c.grad_y[q]),
          s * (m.xy * c.grad_x[q] + m.yy * c.grad_y[q])};
}

/// sum over the force and moment sources of the nodal forces f_k . v_k: the power they
/// deliver (W/m).
double point_source_power(const std::vector<PointSource>& sources,
                          const std::vector<NodalWeights>& coupling, double t, const double* vx,
                          const double* vy);

}  // namespace hpmseis::solver
