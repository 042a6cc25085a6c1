#pragma once
// The staggered-grid finite-difference reference: 2D P-SV velocity-stress (Virieux 1986) with
// 2nd- or 4th-order spatial operators (Levander 1988), leap-frog in time. Grid (y up):
//   sxx, syy at (x0 + i h, y0 + j h),            i = 0..nx, j = 0..ny   ("normal nodes")
//   vx       at (x0 + (i + 1/2) h, y0 + j h),     i = 0..nx-1, j = 0..ny
//   vy       at (x0 + i h, y0 + (j + 1/2) h),     i = 0..nx, j = 0..ny-1
//   sxy      at (x0 + (i + 1/2) h, y0 + (j + 1/2) h), i = 0..nx-1, j = 0..ny-1
// All four sides of the grid are traction-free by stress imaging (Levander 1988): the normal
// stress vanishes on the boundary line of normal nodes and the stresses are odd across it.
// Sides tagged absorbing get a sponge inside the grid, as HPM does.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "solver/common/material.hpp"

namespace hpmseis::solver::fdm {

enum class Order { second = 2, fourth = 4 };

struct Grid {
  double x0 = 0.0, y0 = 0.0;  ///< position of normal node (0, 0) (m)
  double h = 0.0;             ///< grid spacing (m)
  int nx = 0, ny = 0;         ///< cells in x and y (normal nodes: (nx + 1) x (ny + 1))
  double xmax() const { return x0 + nx * h; }
  double ymax() const { return y0 + ny * h; }
};

/// The medium on the grid: material index per normal node. Moduli at sxy nodes are harmonic
/// means of the four surrounding normal nodes (mu = 0 if any is 0), buoyancies at vx / vy nodes
/// are arithmetic means of the densities of the two neighbouring normal nodes.
struct FdmModel {
  Grid grid;
  Order order = Order::fourth;
  std::vector<Material> materials;
  std::vector<std::int32_t> material;  ///< (nx + 1) * (ny + 1), index i + (nx + 1) j
};

/// Throws InputError unless the grid has at least 4 cells per side, h > 0, and the material
/// array matches the grid with valid indices.
void validate(const FdmModel& model);

/// The Courant limit of the leap-frog scheme, dt <= h / (vp_max sqrt(2) sum_k |c_k|) with
/// c = {1} (2nd order) or {9/8, 1/24} (4th order): 0.7071 h / vp and 0.6061 h / vp.
double courant_limit(Order order);

/// The absorbing sides of the grid (left, right, bottom, top).
struct AbsorbingSides {
  bool left = false, right = false, bottom = false, top = false;
  bool any() const { return left || right || bottom || top; }
};

}  // namespace hpmseis::solver::fdm
