#pragma once
// The FDM time stepper. Leap-frog on the staggered grid, with the velocities of the half steps
// and the stresses at t^n:
//   sigma^{n+1} = sigma^n + dt C D v^{n+1/2},  v^{n+3/2} = v^{n+1/2} + dt b (D^T sigma^{n+1} + f(t^{n+1}))
// which is the same Stormer-Verlet as HPM and FEM with v^{n+1} = (v^{n+1/2} + v^{n+3/2}) / 2:
// receivers, energies and snapshots report that synchronised v^{n+1}, and u^{n+1} = u^n +
// dt v^{n+1/2}. The start is v^{1/2} = v^0 + (dt/2) a^0.
//
// Each velocity update is the closing half kick of one Stormer-Verlet step and the opening
// half kick of the next, with HPM's sponge and velocity injection between them:
//   v^{n+1}   = v^{n+1/2} + (dt/2) a^{n+1} (+ injected velocity), then v^{n+1} *= exp(-gamma dt),
//   v^{n+3/2} = v^{n+1} + (dt/2) a^{n+1};
// away from the sponge and the sources this is the plain leap-frog above.
//
// Free surfaces (all four sides, Levander 1988 stress imaging). The boundary lines x = x0,
// x = xmax, y = y0, y = ymax are lines of normal nodes. On them the normal stress (sxx on the
// left and right lines, syy on the bottom and top lines) is zero, and the stresses are odd
// across them: sxx(-i) = -sxx(i), syy(-j) = -syy(j), sxy(-1/2 - k) = -sxy(1/2 + k) (images
// held in two ghost layers). The velocity update uses these images with the full stencil,
// which is the same as giving the velocity nodes on a boundary line (vx on the top and bottom
// lines, vy on the left and right ones) half the mass, rho h^2 / 2, with the force of their
// half cell. The tangential normal stress on a boundary line obeys the traction-free relation,
// e.g. on the top line syy = 0 and sxx' = (lambda + 2 mu - lambda^2 / (lambda + 2 mu)) dvx/dx;
// a corner node has sxx = syy = 0. The stress update uses the O4 stencil wherever it stays
// inside the grid of velocity nodes and the O2 one where it would reach beyond it (one row of
// normal nodes and one row of sxy nodes next to each boundary line; implemented with ghost
// velocities extrapolated quadratically, with which the O4 stencil equals the O2 one). For O2
// the pair of operators is exactly adjoint in the energy inner product (cell weights h^2,
// h^2 / 2 on a boundary line, h^2 / 4 at a corner; the same masses), so the discrete energy is
// conserved up to the leap-frog's O(dt^2) oscillation and sources and receivers are exactly
// reciprocal. For O4 the O2 closure of the stress update is not the exact adjoint of the
// imaged velocity update: the energy carries an extra bounded defect that does not depend on
// dt and converges with h (0.5 % for a Gaussian pulse of width 4 h, 0.1 % for 8 h, over
// 1e4-4e4 steps in a closed box), and reciprocity is exact only until the waves meet a
// boundary (after that it converges with h: 7 % at 2.3 points per shortest S wavelength,
// 0.3 % at 11.5, over 0.4 s of reverberation in a closed box).
// The Rayleigh wave converges at about 2nd order (the O2 rows at the surface): 8 % misfit at
// 300 m with 17 points per shortest Rayleigh wavelength, 2 % with 34.
//
// Synchronised velocities are not stored: v^n = v^{n+1/2} - (dt/2) a^n is evaluated on demand
// from sigma^n (at the receivers' and sources' nodes every step, on the whole grid for
// energy() and fields()).
//
// Point forces and receivers use order-consistent weights on the vx and vy grids (the adjoint
// pair, the same weights for both): bilinear (2 x 2 nodes) for O2, the tensor product of 4-point
// cubic Lagrange weights (4 x 4 nodes) for O4, falling back to linear in a direction where the
// 4-point stencil would leave the grid. A point beyond the outermost line of velocity nodes
// (e.g. on the free surface y = ymax, where the last vy row is h/2 below) is extrapolated
// linearly from the two nearest lines (weights 1.5 and -0.5 at h/2). The force on a velocity
// node is N_k F / m_k with the node mass m_k = rho h^2 (rho h^2 / 2 on a boundary line); a
// force on the free surface y = ymax thus acts on the vy rows h/2 and 3h/2 below it with
// weights 1.5 and -0.5 (resultant F, point of action on the surface). A moment source is a
// stress glut sigma -> sigma - M s(t) delta_h, delta_h spread bilinearly onto the normal and
// shear stress nodes, which the velocity update's 2nd-order divergence turns into fixed nodal
// forces (for both orders; the source must lie 2 h inside the grid). Source work
// W += (dt/4) F(t) . (v_before + v_after) at the source for each half kick, as HPM counts it.
// Sponge: after the closing half kick, v <- v exp(-gamma(d) dt) on the velocity nodes within
// the profile width of an absorbing side (d = distance to the nearest absorbing side), the
// kinetic energy removed counted in sponge_loss. Loops run over rows (OpenMP, static
// schedule); sums go through per-row partial sums, so results do not depend on the number of
// threads.
#include <algorithm>
#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/vec2.hpp"
#include "solver/common/simulation.hpp"
#include "solver/fdm/fdm_model.hpp"

namespace hpmseis::solver::fdm {

/// Convolutional PML (Komatitsch & Martin 2007, Geophysics 72(5) SM155; kappa = 1) on the
/// absorbing sides, in place of the sponge. Within the layer every spatial derivative d/dx_k
/// of the velocity-stress system becomes d/dx_k + psi_k, with the memory variable
///   psi^n = b psi^{n-1} + a (d/dx_k)^n,  b = exp(-(d + alpha) dt),  a = d (b - 1) / (d + alpha),
/// d(s) = d0 (s/L)^2 at depth s into a layer of width L, d0 = 3 vp ln(1/R) / (2 L) (R = 1e-6),
/// and the frequency shift alpha = alpha_max (1 - s/L), alpha_max = pi f0 (the CFS term that
/// absorbs grazing and low-frequency waves). Eight memory arrays, non-zero only in the layer.
/// At the layer's outer edge the velocity nodes on the boundary lines (the tangential component)
/// are held at 0, while the normal stress stays imaged to 0: a free edge there was unstable.
/// The energy it takes is not counted: EnergyRecord::balance_exact is false.
struct CpmlProfile {
  double width = 0.0;      ///< L (m); 0 = no C-PML
  double d0 = 0.0;         ///< 1/s
  double alpha_max = 0.0;  ///< 1/s
  bool enabled() const { return width > 0.0; }
  static CpmlProfile for_layer(double width, double vp, double f0);
};

/// A point's coupling to the nodes of one staggered velocity grid (up to 4 x 4 nodes).
struct GridCoupling {
  static constexpr int kMaxNodes = 16;
  int n = 0;                                 ///< nodes used
  std::size_t nodes[kMaxNodes] = {};         ///< indices into the (padded) vx or vy array
  double weights[kMaxNodes] = {};            ///< sum 1, exact for linear fields (cubic for O4)
  double grad_x[kMaxNodes] = {}, grad_y[kMaxNodes] = {};  ///< grad of the interpolant's weights (1/m)
  double interpolate(const double* f) const {
    double s = 0.0;
    for (int k = 0; k < n; ++k) s += weights[k] * f[nodes[k]];
    return s;
  }
};

struct PointGridCoupling {
  GridCoupling vx, vy;
};

class FdmSimulation final : public Simulation {
 public:
  /// Couples sources and receivers (InputError for a point outside the grid), takes the
  /// Courant limit for dt and picks dt with choose_time_step. `sponge` gives the damping
  /// profile of the absorbing sides (ignored when no side is absorbing). The model must
  /// outlive the simulation.
  FdmSimulation(const FdmModel& model, std::vector<PointSource> sources,
                std::vector<Receiver> receivers, const TimeSettings& time,
                AbsorbingSides absorbing = {}, SpongeProfile sponge = {},
                CpmlProfile cpml = {});

  void step() override;
  EnergyRecord energy() override;
  std::vector<ReceiverSample> sample_receivers() const override;
  /// Velocities (and displacements) averaged onto the normal nodes: a grid layout of
  /// (nx + 1) x (ny + 1) nodes. Displacements are tracked on the whole grid only while
  /// snapshots with displacement are asked (at construction or by set_output_intervals before
  /// the run); otherwise fields().ux is null.
  FieldView fields() const override;
  std::size_t memory_bytes() const override;

  const Grid& grid() const { return model_.grid; }
  /// Number of velocity nodes damped by the sponge.
  /// The grid node with the largest |v| (the default), and whether it lies in the sponge.
  InstabilityLocation locate_instability() const override;
  std::size_t sponge_nodes() const;
  /// Number of velocity nodes inside the C-PML (0 without it).
  std::size_t cpml_nodes() const { return cpml_nodes_; }

  /// Restarts at t = 0 from rest (u = 0, sigma = 0) with the velocity field v(x, y) sampled at
  /// the velocity nodes (free-vibration tests); the work and sponge counters restart at 0.
  void set_initial_velocity(const std::function<Vec2(Vec2)>& v);

  const std::vector<PointGridCoupling>& source_couplings() const { return source_coupling_; }
  const std::vector<PointGridCoupling>& receiver_couplings() const { return receiver_coupling_; }

 private:
  /// Allocates the grid displacement when snapshots carry it (frees it when not).
  void output_settings_changed() override;
  void save_solver_state(StateWriter& w) const override;
  void load_solver_state(StateReader& r) override;
  std::uint64_t medium_fingerprint() const;  ///< moduli and buoyancies on the grid
  std::uint64_t grid_fingerprint() const;    ///< size, origin, spacing, materials per node
  /// The grids a checkpoint holds (name, array), for save (const) and load alike.
  template <class Self>
  static auto state_fields(Self& s) {
    using A = std::conditional_t<std::is_const_v<Self>, const Array2*, Array2*>;
    return std::array<std::pair<const char*, A>, 15>{{
        {"fdm.sxx", &s.sxx_}, {"fdm.syy", &s.syy_}, {"fdm.sxy", &s.sxy_}, {"fdm.vx", &s.vx_},
        {"fdm.vy", &s.vy_}, {"fdm.ux", &s.ux_}, {"fdm.uy", &s.uy_},
        {"fdm.psi_vx_x", &s.psi_vx_x_}, {"fdm.psi_vy_y", &s.psi_vy_y_},
        {"fdm.psi_vx_y", &s.psi_vx_y_}, {"fdm.psi_vy_x", &s.psi_vy_x_},
        {"fdm.psi_sxx_x", &s.psi_sxx_x_}, {"fdm.psi_sxy_y", &s.psi_sxy_y_},
        {"fdm.psi_sxy_x", &s.psi_sxy_x_}, {"fdm.psi_syy_y", &s.psi_syy_y_}}};
  }
  /// A 2D array with two ghost layers on every side; (i, j) for i in [-2, n + 2).
  struct Array2 {
    int nx = 0, ny = 0;  ///< interior sizes
    std::size_t stride = 0;
    std::vector<double> data;
    void resize(int nx_, int ny_);
    std::size_t index(int i, int j) const {
      return static_cast<std::size_t>(i + 2) +
             stride * static_cast<std::size_t>(j + 2);
    }
    double& operator()(int i, int j) { return data[index(i, j)]; }
    double operator()(int i, int j) const { return data[index(i, j)]; }
    double* row(int j) { return data.data() + index(0, j); }
    const double* row(int j) const { return data.data() + index(0, j); }
  };
  /// One node of a source coupling, for the velocity update of its row.
  struct SourceEntry {
    int i = 0, j = 0;
    double weight = 0.0;  ///< N_k
    double inv_mass = 0.0;
    std::size_t source = 0;
    double acc = 0.0, inject = 0.0;  ///< per step: N_k F / m_k and N_k amplitude s(t)
  };
  struct GridSources {
    std::vector<SourceEntry> entries;  ///< sorted by row
    std::vector<std::size_t> row_begin;  ///< entries of row j: [row_begin[j], row_begin[j + 1])
  };

  PointGridCoupling couple(Vec2 p, const std::string& name) const;
  /// The vx (or vy) array's padded shape without data, for index() before allocation.
  Array2 index_layout(bool vx_grid) const;
  /// A moment source's nodal force coefficients (N per unit s(t)) in the weights.
  PointGridCoupling couple_moment(Vec2 p, const MomentTensor& m, const std::string& name) const;
  void set_source_values(double t);
  /// sum over force sources of F(t) . v(x_src) with the given vx, vy arrays.
  double source_power(double t, const double* vx, const double* vy) const;
  template <int O, bool kPml>
  void update_stress();
  template <int O>
  void update_velocity(double* loss_rows_x, double* loss_rows_y, double* work_rows_x,
                       double* work_rows_y);
  /// C-PML use of the accelerations: none, update the memory variables (once per step, in the
  /// velocity update), or read them (synchronised velocities for outputs).
  enum class Pml { none, update, read };
  template <int O, Pml P>
  void accel_row_vx(int j, double* acc) const;  ///< b D^T sigma on row j of the vx grid
  template <int O, Pml P>
  void accel_row_vy(int j, double* acc) const;
  template <int O>
  void accel_rows(bool vx_grid, int j, double* acc, bool update_psi) const;
  double source_acc(const GridSources& gs, int i, int j) const;
  template <int O>
  double sync_node(bool x, int i, int j) const;
  /// a^n at velocity node (i, j) of the vx (x) or vy grid: (stress divergence, source) parts.
  template <int O>
  std::pair<double, double> node_acceleration(bool x, int i, int j) const;
  /// sum_k N_k a^n_k: the acceleration at a receiver (m/s^2).
  double interpolate_acceleration(bool x, const GridCoupling& c) const;
  /// The synchronised velocity v^n = v^{n+1/2} - (dt/2) a^n at one node (padded index).
  double synchronised(bool x, std::size_t idx) const;
  double interpolate_synchronised(bool x, const GridCoupling& c) const;
  /// Fills vsx_, vsy_ with v^n on the whole grid (once per step, on demand).
  void update_synchronised() const;
  void ensure_sync_buffers() const;
  void fill_stress_images();
  void fill_velocity_ghosts();
  void ensure_thread_buffers();
  double sponge_factor_vx(int i, int j) const { return std::min(fx_vx_[i], fy_vx_[j]); }
  double sponge_factor_vy(int i, int j) const { return std::min(fx_vy_[i], fy_vy_[j]); }
  double mass_vx(int i, int j) const;
  double mass_vy(int i, int j) const;

  const FdmModel& model_;
  std::vector<PointSource> sources_;
  std::vector<PointGridCoupling> source_coupling_, receiver_coupling_;
  AbsorbingSides absorbing_;
  SpongeProfile sponge_;
  CpmlProfile cpml_;
  // C-PML coefficients per grid position (a = 0, b = 1 outside the layer): x at integer
  // (normal-node) and half-integer (vx-node) positions, y likewise.
  std::vector<double> pax_i_, pbx_i_, pax_h_, pbx_h_, pay_i_, pby_i_, pay_h_, pby_h_;
  // C-PML memory variables psi of each derivative, named field_direction; the velocity
  // update's acceleration pass (a const member, also used read-only for outputs) updates the
  // stress-derivative ones.
  Array2 psi_vx_x_, psi_vy_y_, psi_vx_y_, psi_vy_x_;
  mutable Array2 psi_sxx_x_, psi_sxy_y_, psi_sxy_x_, psi_syy_y_;
  std::size_t cpml_nodes_ = 0;

  int nx_ = 0, ny_ = 0;
  double h_ = 0.0;
  // Fields: normal stresses at normal nodes, sxy at cell centres, velocities of the half step
  // (v) at the vx and vy nodes.
  Array2 sxx_, syy_, sxy_, vx_, vy_;
  mutable Array2 vsx_, vsy_;  ///< synchronised velocities, computed on demand
  mutable std::size_t sync_step_ = static_cast<std::size_t>(-1);
  mutable std::vector<std::vector<double>> sync_acc_;
  // Medium: lambda and lambda + 2 mu at normal nodes, mu at sxy nodes, buoyancies 1/rho.
  Array2 lam_, l2m_, mu_xy_, bx_, by_;
  Array2 mvx_, mvy_;  ///< node masses rho h^2 (half on a boundary line)
  // Sponge factors exp(-gamma dt) as the minimum of an x and a y profile (1 outside).
  std::vector<double> fx_vx_, fy_vx_, fx_vy_, fy_vy_;
  std::size_t sponge_nodes_ = 0;
  GridSources src_x_, src_y_;
  // Displacements at the receivers' nodes, and on the whole grid while snapshots are asked.
  std::vector<std::vector<double>> rec_ux_, rec_uy_;
  Array2 ux_, uy_;
  bool track_u_ = false;
  mutable std::vector<double> view_vx_, view_vy_, view_ux_, view_uy_, view_div_, view_curl_;
  // Per-row partial sums (deterministic reductions) and per-thread row buffers.
  std::vector<double> rows_a_, rows_b_, rows_c_, rows_d_;
  std::vector<std::vector<double>> thread_acc_, thread_inject_;
  double source_work_ = 0.0, pending_open_work_ = 0.0, sponge_loss_ = 0.0;
};

}  // namespace hpmseis::solver::fdm
