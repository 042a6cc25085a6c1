#pragma once
// Fitted free surface: the staircase lattice with its columns bent to follow the top free
// surface. In every lattice column under a free segment the top kRigidRows particles move
// vertically by the same shift, which puts the top one h/2 below the surface, and the shift
// fades out linearly over the rows below them down to row kFitRows, so a flat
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

/// Rows that move with the top particle, keeping the lattice spacing: the rows the consistent
/// surface's ghosts and boundary terms read (a stretched top layer carries an O(h^2) energy
/// flux that the lattice's does not: +0.064 % in the Rayleigh speed at 37 ppw under a flat
/// surface 0.3 h off the lattice with the shift faded over the top four rows, +0.0033 % with
/// them rigid).
constexpr int kRigidRows = 4;
/// Rows moved in all (row kFitRows keeps its lattice place); the spacing between the rigid rows
/// and it changes by at most h / (2 (kFitRows - kRigidRows + 1)).
constexpr int kFitRows = 8;

/// Bends a staircase lattice fill (row order, as fill_lattice makes it) to the top free
/// surface, in place; the surface flags, distances and normals are left for the caller.
void fit_to_surface(const geometry::Domain& domain, const LatticeSpec& spec, ParticleSet& ps,
                    FillReport& report);

}  // namespace hpmseis::particles
