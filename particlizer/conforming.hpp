#pragma once
// Conforming free surface: particles placed on the free-surface curves at spacing ~h, lattice
// particles closer than 0.7 h to the surface removed, and the volumes of all particles near the
// boundary taken from their Voronoi cells (CGAL Delaunay triangulation) clipped to the domain,
// so that the volumes add up to the domain's area. Particles whose neighbourhood would give a
// singular or ill-conditioned A_i (or a sliver cell) are removed and the volumes recomputed.
#include "geometry/domain.hpp"
#include "particlizer/lattice_fill.hpp"
#include "particlizer/particle_set.hpp"

namespace hpmseis::particles {

/// Turns a staircase lattice fill into a conforming one (in place).
void make_conforming(const geometry::Domain& domain, const LatticeSpec& spec, ParticleSet& ps,
                     FillReport& report);

/// Material index (into spec.material_names) of the ground at p: its region or layer.
int material_of(const geometry::Domain& domain, const LatticeSpec& spec, Vec2 p);

/// Area of (convex polygon `cell`, counter-clockwise) intersected with the domain (m^2).
double clipped_area(const std::vector<Vec2>& cell, const geometry::Domain& domain);

/// Per particle: number of neighbours within r_e and cond(A_i) with the given weight.
void neighbourhood_quality(const ParticleSet& ps, double radius, WeightFunction weight,
                           std::vector<int>& count, std::vector<double>& cond);

}  // namespace hpmseis::particles
