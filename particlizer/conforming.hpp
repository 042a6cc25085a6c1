#pragma once
// Conforming free surface: particles placed on the free-surface curves at spacing ~h, lattice
// particles closer than 0.7 h to the surface removed, and the volumes of all particles near the
// boundary taken from their Voronoi cells (CGAL Delaunay triangulation) clipped to the domain,
// so that the volumes add up to the domain's area. Particles whose neighbourhood would give a
// singular or ill-conditioned A_i (or a sliver cell) are removed and the volumes recomputed.
#include <map>
#include <utility>
#include <vector>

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

/// Sutherland-Hodgman: the polygon `subject` clipped to the half-plane left of a->b (the
/// subject may be non-convex; the shoelace area of the result is its area in the half-plane).
std::vector<Vec2> clip_half_plane(const std::vector<Vec2>& subject, Vec2 a, Vec2 b);

/// The domain's rings clipped to one square window: the only part of the boundary a cell
/// near the window's centre can meet. Built lazily per block of a coarse grid, so that the
/// area of many small cells inside the domain costs no pass over the whole boundary each.
class LocalBoundary {
 public:
  /// `block`: side of the grid's blocks (m); `margin`: how far a window reaches beyond its
  /// block (m), at least the size of any cell clipped with it.
  LocalBoundary(const geometry::Domain& d, double block, double margin)
      : d_(d), block_(block), margin_(margin) {}
  /// Area of the convex cell (counter-clockwise) inside the domain, using the window of the
  /// block that contains `site`.
  double clipped(const std::vector<Vec2>& cell, Vec2 site);

 private:
  std::vector<std::vector<Vec2>> make_window(std::pair<long, long> key) const;
  const geometry::Domain& d_;
  double block_, margin_;
  std::map<std::pair<long, long>, std::vector<std::vector<Vec2>>> windows_;
};

/// Per particle: number of neighbours within r_e and cond(A_i) with the given weight.
void neighbourhood_quality(const ParticleSet& ps, double radius, WeightFunction weight,
                           std::vector<int>& count, std::vector<double>& cond);

}  // namespace hpmseis::particles
