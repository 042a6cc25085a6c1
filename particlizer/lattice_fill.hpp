#pragma once
// Particles for a domain: a square lattice of spacing h clipped to the polygon by a scan-line
// fill (one particle per h x h cell whose centre lies inside the solid, V = h^2), materials per
// region or layer, and the free-surface flags with distance and outward normal. In `fitted`
// mode the lattice columns are bent to the top free surface (fitted_surface.hpp). In
// `conforming` mode particles are also placed on the free surface itself and every volume is
// the particle's Voronoi cell clipped to the domain, so the volumes add up to the domain area.
#include <string>
#include <vector>

#include "core/weights.hpp"
#include "geometry/domain.hpp"
#include "particlizer/particle_set.hpp"

namespace hpmseis::particles {

enum class SurfaceMode {
  staircase,   ///< lattice points only (the paper's choice): the surface is a staircase of cells
  conforming,  ///< plus particles on the free surface at spacing ~h, Voronoi volumes
  fitted,      ///< lattice columns bent so the top particle lies h/2 below the top free surface
};

struct LatticeSpec {
  LatticeSpec() = default;
  LatticeSpec(double h, int default_material) : spacing(h), material(default_material) {}
  double spacing = 0.0;  ///< h (m)
  int material = 0;      ///< material index of ground no region or interface claims
  SurfaceMode surface = SurfaceMode::staircase;
  /// Scene material names: region and interface materials are looked up here (index = position).
  std::vector<std::string> material_names;
  // Neighbourhood check of conforming particles (the solver's HPM parameters).
  double influence_radius = 1.9;  ///< in units of h
  WeightFunction weight = WeightFunction::mps;
  double max_condition_number = 1e3;
};

/// A connected place of ground that no particle represents (representation.hpp).
struct LostGround {
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;  ///< its bounding box (m)
  double area = 0.0;                              ///< m^2
};

/// What the fill did, for the particlize report.
struct FillReport {
  /// n_removed: conforming lattice particles that made room on the surface; n_repaired:
  /// conforming particles removed for a sliver cell or a bad neighbourhood.
  std::size_t n_lattice = 0, n_surface_particles = 0, n_removed = 0, n_repaired = 0;
  /// Particles removed (any mode) because their A_i was singular or ill-conditioned: the tips
  /// of features one particle wide; the first few positions (m).
  std::size_t n_unsupported = 0;
  std::vector<Vec2> unsupported_at;
  /// Particles removed (any mode) because they formed a sliver cut off from the rest (a piece
  /// with no particle farther than one spacing from the boundary), e.g. the tip of a wedge;
  /// the first few positions (m).
  std::size_t n_detached = 0;
  std::vector<Vec2> detached_at;
  /// Ground farther than kRepresentedRadius h from every particle, largest place first.
  std::vector<LostGround> lost;
  double lost_area = 0.0;  ///< m^2, the sum over `lost`
  std::size_t n_fitted_columns = 0;  ///< fitted mode: columns bent to the surface
  double max_fit_shift = 0.0;        ///< fitted mode: largest vertical move of a particle (m)
  std::vector<std::size_t> per_material;
  double domain_area = 0.0, total_volume = 0.0;  ///< m^2
  double seconds = 0.0;
};

/// "staircase", "conforming" or "fitted" (the scene's spelling).
const char* surface_mode_name(SurfaceMode m);

/// Fills the domain. Features thinner than h are approximated: the particles whose A_i would
/// be singular are removed and the ground no particle represents is reported (report.lost).
/// Throws InputError when h does not divide a box's sides, when the fill leaves fewer than 3
/// particles across or none at all, when a region/interface names an unknown material, and
/// when the model cannot be represented: particles in more than one piece, a region or layer
/// that holds no particle (representation.hpp).
ParticleSet fill_lattice(const geometry::Domain& domain, const LatticeSpec& spec,
                         FillReport* report = nullptr);

/// Number of lattice points in the domain's bounding box (an upper bound, for memory checks).
double lattice_particle_count(const geometry::Domain& domain, double spacing);

/// Distance of every particle to the nearest boundary segment of kind k, up to `radius` (m):
/// infinity farther away. With nearest != null, the segment index (or -1) is stored there.
std::vector<double> boundary_distance(const ParticleSet& ps, const geometry::Domain& domain,
                                      geometry::BoundaryKind k, double radius,
                                      std::vector<long>* nearest = nullptr);
/// The same for any points (x[i], y[i]) (m): mesh or grid nodes.
std::vector<double> boundary_distance(const std::vector<double>& x, const std::vector<double>& y,
                                      const geometry::Domain& domain, geometry::BoundaryKind k,
                                      double radius, std::vector<long>* nearest = nullptr);

}  // namespace hpmseis::particles
