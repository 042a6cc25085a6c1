#pragma once
// Structured rectangle meshes for the FEM tests (header only, no gmsh): nodes at
// (x0 + i h, y0 + j h), i = 0..nx, j = 0..ny, node index i + (nx + 1) j; element (i, j) has the
// corners (i, j), (i+1, j), (i+1, j+1), (i, j+1), counter-clockwise, element index i + nx j.
// Optional: a material per element from its centre, and a vertical shift of every node (for
// distorted meshes; keep it small enough that the elements stay convex).
#include <cstdint>
#include <functional>

#include "mesher/quad_mesh.hpp"

namespace hpmseis::testing {

struct QuadGridOptions {
  /// Material index of the element with centre (x, y); default 0.
  std::function<int(double x, double y)> material;
  /// Added to the y of the node at (x, y); default none.
  std::function<double(double x, double y)> shift_y;
};

inline mesher::QuadMesh quad_grid(int nx, int ny, double h, double x0, double y0,
                                  const QuadGridOptions& options = {}) {
  mesher::QuadMesh m;
  const auto node = [nx](int i, int j) { return static_cast<std::int32_t>(i + (nx + 1) * j); };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = x0 + i * h, y = y0 + j * h;
      m.x.push_back(x);
      m.y.push_back(options.shift_y ? y + options.shift_y(x, y) : y);
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      for (std::int32_t v : {node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)})
        m.quads.push_back(v);
      m.material.push_back(options.material ? options.material(x0 + (i + 0.5) * h,
                                                               y0 + (j + 0.5) * h)
                                            : 0);
    }
  m.description = "structured test grid";
  m.structured = !options.shift_y;
  return m;
}

/// Node index of grid point (i, j) of a quad_grid with nx elements per row.
inline std::size_t grid_node(int nx, int i, int j) {
  return static_cast<std::size_t>(i + (nx + 1) * j);
}

}  // namespace hpmseis::testing
