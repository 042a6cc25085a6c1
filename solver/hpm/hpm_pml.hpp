#pragma once
// A convolutional PML for HPM (experimental). The
// elastic force is -dW/du with W = sum_i V_i sigma_i : H_i / 2 and the MLS gradient
// H_i,ac = sum_j (u_j,a - u_i,a) g_ij,c, g_ij = w_ij A_i^-1 r0_ij. Within the layer both
// derivative directions c are stretched as in the FDM C-PML (Komatitsch & Martin 2007,
// kappa = 1): the gradient H_i,ac gains psi^n = b_c psi^{n-1} + a_c H_i,ac^n at particle i, and
// the force's part f_j,a^(c) (its terms with g_c) gains the same filter at particle j. The
// correction f_pml - f_plain is added to the kernel's acceleration (artificial force
// unchanged), for the particles of the layer and their neighbours; outside, nothing changes.
// Small strain only; the layer's outer edge is rigid (v = u = 0 at the particles within 3/4 h
// of an absorbing side: the outermost lattice row). Box and profile domains (the layer along x = xmin, xmax, y = ymin, ymax;
// a profile's free surface is its top).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/state_io.hpp"

#include "solver/hpm/hpm_model.hpp"

namespace hpmseis::solver {

struct HpmPmlProfile {
  double width = 0.0;      ///< L (m); 0 = none
  double d0 = 0.0;         ///< 1/s: d(s) = d0 (s/L)^2 at depth s
  double alpha_max = 0.0;  ///< 1/s: alpha = alpha_max (1 - s/L)
  bool left = false, right = false, bottom = false, top = false;
  double xmin = 0.0, xmax = 0.0, ymin = 0.0, ymax = 0.0;  ///< the sides (m)
  bool enabled() const { return width > 0.0 && (left || right || bottom || top); }
};

class HpmPml {
 public:
  HpmPml(const HpmModel& model, const HpmPmlProfile& profile, double dt);
  /// a += (f_pml - f_plain) / m and v += half_dt times that, for the particles near the
  /// layer; updates the memory variables (call once per step, after the force pass).
  void correct(const double* ux, const double* uy, double* ax, double* ay, double* vx,
               double* vy, double half_dt);
  /// The rigid outer edge: v = u = 0 there (after the drift).
  void clamp_edge(double* ux, double* uy, double* vx, double* vy) const;
  void reset();
  /// Checkpoints: the memory variables.
  void save(StateWriter& w) const;
  void load(StateReader& r);
  std::size_t n_layer() const { return n_layer_; }
  std::size_t memory_bytes() const;

 private:
  const HpmModel& model_;
  std::vector<std::int32_t> q_;      ///< particles whose stress is needed (sorted)
  std::vector<std::int32_t> local_;  ///< particle -> index in q_, or -1
  std::vector<std::uint8_t> in_p_;   ///< per q: its force changes
  std::vector<double> ax_, bx_, ay_, by_;  ///< per q: C-PML coefficients of x and y
  std::vector<double> psi_h_[4];     ///< per q: memory of H_xx, H_xy, H_yx, H_yy
  std::vector<double> psi_f_[4];     ///< per q: memory of f_x^(x), f_x^(y), f_y^(x), f_y^(y)
  std::vector<double> s_plain_[3], s_pml_[3];  ///< per q: V sigma (xx, yy, xy)
  std::vector<std::int32_t> edge_;   ///< rigid outer edge particles
  // Precomputed pairs (CSR over q): the gradient's neighbours j of each q with g_qj, and for
  // each q in P the stresses it gathers: (local index k, weight x, weight y), its own with
  // +g_qj and each neighbour's with -g_jq.
  std::vector<std::int64_t> grad_begin_, force_begin_;
  std::vector<std::int32_t> grad_j_, force_k_;
  std::vector<double> grad_wx_, grad_wy_, force_wx_, force_wy_;
  std::size_t n_layer_ = 0;
};

}  // namespace hpmseis::solver
