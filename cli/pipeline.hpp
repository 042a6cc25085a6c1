#pragma once
// Scene -> geometry -> particlizer: the stages every command shares.
#include <optional>
#include <string>
#include <vector>

#include "cli/output_paths.hpp"
#include "cli/scene.hpp"
#include "geometry/domain.hpp"
#include "particlizer/lattice_fill.hpp"
#include "particlizer/particle_set.hpp"
#include "solver/hpm/hpm_simulation.hpp"

namespace hpmseis::app {

struct Discretisation {
  geometry::Domain domain;
  particles::ParticleSet particles;
  particles::FillReport fill;
  /// Sources and receivers at their used positions (on_surface ones moved onto the surface).
  std::vector<solver::PointSource> sources;
  std::vector<solver::Receiver> receivers;
  double seconds_domain = 0.0, seconds_particles = 0.0;
};

/// The scene's domain (box, profile or gmsh model, with its layers), validated.
geometry::Domain build_domain(const Scene& scene);

/// Builds the domain and places the sources and receivers (on-surface ones moved onto the
/// surface), checking that they lie in the solid: what every method needs.
Discretisation place_points(const Scene& scene);

/// Fills the domain of `disc` with particles (HPM), after a memory check.
void fill_particles(const Scene& scene, Discretisation& disc);

/// The warning about features thinner than the spacing that the fill approximated (ground no
/// particle represents, particles removed at the tips of one-particle-wide features), or
/// nullopt when it represented everything.
std::optional<std::string> fill_warning(const particles::FillReport& fill, double spacing);

/// place_points + fill_particles.
Discretisation discretise(const Scene& scene);

/// The damping profile of the sponge along the boundaries tagged absorbing (width 0 if there
/// are none): width W = boundary.width, default one dominant P wavelength vp_max / f0; gamma_max
/// = 3 vp ln(1/R) / (2 W) with R = 1e-3. `spacing` is the method's h (the sponge needs W >= 5 h)
/// and `spacing_key` the scene key it comes from, for messages.
solver::SpongeProfile sponge_profile(const Scene& scene, const geometry::Domain& domain,
                                     double spacing, const std::string& spacing_key);

/// The sponge on points (x[i], y[i]) (particles or mesh nodes) within the profile's width of
/// an absorbing boundary: gamma = gamma_max (1 - d/W)^2.
solver::Sponge sponge_on_points(const solver::SpongeProfile& profile, const geometry::Domain& domain,
                                const std::vector<double>& x, const std::vector<double>& y);

/// The HPM sponge: sponge_on_points over the particles.
solver::Sponge make_sponge(const Scene& scene, const Discretisation& disc);

/// Refuses a source whose band the discretisation of spacing h cannot represent: wavelengths
/// shorter than two spacings at 2.5 f0. `spacing_key` names the scene key of h.
void check_source_resolution(const Scene& scene, double spacing, const std::string& spacing_key,
                             const std::string& points);

/// Bytes of memory currently available (MemAvailable), or 0 if unknown.
double available_memory_bytes();

}  // namespace hpmseis::app
