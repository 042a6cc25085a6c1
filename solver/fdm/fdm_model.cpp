#include "solver/fdm/fdm_model.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::solver::fdm {

void validate(const FdmModel& model) {
  const Grid& g = model.grid;
  if (!std::isfinite(g.x0) || !std::isfinite(g.y0))
    throw InputError("FDM grid: the origin (x0, y0) = (" + num(g.x0) + ", " + num(g.y0) +
                     ") m must be finite");
  if (!(g.h > 0.0) || !std::isfinite(g.h))
    throw InputError("FDM grid: spacing h = " + num(g.h) + " m must be > 0");
  if (g.nx < 4 || g.ny < 4)
    throw InputError(strprintf("FDM grid: %d x %d cells; the grid needs at least 4 cells in x "
                               "and in y (make the spacing smaller)",
                               g.nx, g.ny));
  if (model.order != Order::second && model.order != Order::fourth)
    throw InputError("FDM grid: the spatial order must be 2 or 4");
  if (model.materials.empty()) throw InputError("FDM grid: no material given");
  for (std::size_t m = 0; m < model.materials.size(); ++m)
    validate_material(model.materials[m], strprintf("FDM material %zu '%s'", m,
                                                    model.materials[m].name.c_str()));
  const std::size_t n = static_cast<std::size_t>(g.nx + 1) * static_cast<std::size_t>(g.ny + 1);
  if (model.material.size() != n)
    throw InputError(strprintf("FDM grid: the material array has %zu entries, but a %d x %d-cell "
                               "grid has (nx + 1) (ny + 1) = %zu normal nodes",
                               model.material.size(), g.nx, g.ny, n));
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t m = model.material[k];
    if (m < 0 || static_cast<std::size_t>(m) >= model.materials.size())
      throw InputError(strprintf(
          "FDM grid: normal node (%zu, %zu) has material index %d; valid indices are 0..%zu",
          k % static_cast<std::size_t>(g.nx + 1), k / static_cast<std::size_t>(g.nx + 1), m,
          model.materials.size() - 1));
  }
}

double courant_limit(Order order) {
  // Von Neumann: the highest wavenumber (pi/h, pi/h) of D^T C D has omega h / vp =
  // 2 sqrt(2) sum_k |c_k|, and leap-frog needs omega dt <= 2.
  const double sum = order == Order::second ? 1.0 : 9.0 / 8.0 + 1.0 / 24.0;
  return 1.0 / (std::sqrt(2.0) * sum);
}

}  // namespace hpmseis::solver::fdm
