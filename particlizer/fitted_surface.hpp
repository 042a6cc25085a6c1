#pragma once
// Fitted free surface: the staircase lattice with its columns bent to follow the top free
// surface. In every lattice column under a free segment the top particle moves vertically to
// h/2 below the surface and the shift fades out linearly over the next kFitRows rows, so a flat
// surface aligned with the lattice is left exactly as the staircase has it (top row h/2 below
// the surface, V = h^2), and a slope or a curve no longer scatters waves at stair steps. A moved
// particle's volume is its segment of the column strip (width h) between the midpoints to its
// neighbours, clipped to the domain (the top one's up to the surface), so the columns tile the
// ground under the surface exactly. Only the topmost free surface above each column is
// followed: cavities, vertical walls and overhangs stay staircases.
#include "geometry/domain.hpp"
#include "particlizer/lattice_fill.hpp"
#include "particlizer/particle_set.hpp"

namespace hpmseis::particles {

/// Rows over which a column's shift fades out (the top particle moves fully, row kFitRows not).
constexpr int kFitRows = 4;

/// Bends a staircase lattice fill (row order, as fill_lattice makes it) to the top free
/// surface, in place; the surface flags, distances and normals are left for the caller.
void fit_to_surface(const geometry::Domain& domain, const LatticeSpec& spec, ParticleSet& ps,
                    FillReport& report);

}  // namespace hpmseis::particles
