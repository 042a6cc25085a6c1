#include "particlizer/fitted_surface.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "particlizer/conforming.hpp"

namespace hpmseis::particles {

void fit_to_surface(const geometry::Domain& d, const LatticeSpec& spec, ParticleSet& ps,
                    FillReport& rep) {
  const double h = spec.spacing;
  // Lattice columns, each bottom-up (fill_lattice adds rows from the bottom).
  std::map<long, std::vector<std::size_t>> columns;
  for (std::size_t i = 0; i < ps.size(); ++i)
    columns[std::lround((ps.x[i] - d.xmin) / h - 0.5)].push_back(i);
  std::vector<double> y_new;
  for (const auto& [column, members] : columns) {
    const std::size_t top = members.back();
    const double xc = ps.x[top], yt = ps.y[top];
    double s;
    if (!d.free_surface_height(xc, s)) continue;
    // The top particle must be the one under this surface (within its cell), not the roof
    // of a cavity or a particle under an overhang.
    if (s < yt - 1e-9 * h || s - yt > (1.0 + 1e-9) * h) continue;
    // Contiguous particles below the top: the rows the shift fades out over.
    std::size_t rows = 0;
    while (rows < static_cast<std::size_t>(kFitRows) && rows + 1 < members.size() &&
           std::fabs(ps.y[members[members.size() - 2 - rows]] - (yt - static_cast<double>(rows + 1) * h)) < 1e-6 * h)
      ++rows;
    if (rows == 0) continue;  // a one-particle column (a thin peak) keeps its cell
    // Shift of the top particle to h/2 below the surface, in [-h/2, h/2): the whole of it on
    // the top `rigid` particles, then a linear fade-out to zero at row `rows` (a short column
    // keeps at least one fading row).
    const double shift = (s - 0.5 * h) - yt;
    if (std::fabs(shift) <= 1e-9 * h) continue;  // already in place (a surface on the lattice)
    const std::size_t rigid = std::max<std::size_t>(1, std::min(static_cast<std::size_t>(kRigidRows), rows - 1));
    y_new.assign(rows + 2, 0.0);  // y_new[k]: k-th particle from the top (k = rows: unshifted)
    for (std::size_t k = 0; k <= rows + 1; ++k) {
      double w = 0.0;  // the share of the shift
      if (k < rigid)
        w = 1.0;
      else if (k < rows)
        w = 1.0 - static_cast<double>(k - rigid + 1) / static_cast<double>(rows - rigid + 1);
      y_new[k] = yt - static_cast<double>(k) * h + shift * w;
    }
    const bool layered = !d.regions.empty() || !d.interfaces.empty();
    for (std::size_t k = 0; k < rows; ++k) {
      const std::size_t i = members[members.size() - 1 - k];
      ps.y[i] = y_new[k];
      if (layered) ps.material[i] = material_of(d, spec, ps.position(i));  // may cross a layer
    }
    // Volumes: each particle's segment of the column strip (width h) between the midpoints to
    // its neighbours above and below, clipped to the domain; the top one's reaches above the
    // surface. On a steep slope the surface also cuts the segments under the top particle.
    // y_new[rows + 1] is the lattice position below the last moved particle.
    for (std::size_t k = 0; k <= rows; ++k) {
      const double lo = 0.5 * (y_new[k] + y_new[k + 1]);
      const double hi = k == 0 ? d.ymax + h : 0.5 * (y_new[k - 1] + y_new[k]);
      const std::vector<Vec2> segment = {{xc - 0.5 * h, lo}, {xc + 0.5 * h, lo},
                                         {xc + 0.5 * h, hi}, {xc - 0.5 * h, hi}};
      ps.volume[members[members.size() - 1 - k]] = clipped_area(segment, d);
    }
    ps.flags[top] |= kStripVolume;  // its strip reaches up to the surface
    ++rep.n_fitted_columns;
    rep.max_fit_shift = std::max(rep.max_fit_shift, std::fabs(shift));
  }
}

}  // namespace hpmseis::particles
