#pragma once
// Checks of a set-up run that become banner lines and warnings (run.log and summary.json):
// how well the free surface carries Rayleigh waves, and output intervals that the whole-step
// rounding changes.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "cli/pipeline.hpp"
#include "cli/scene.hpp"

namespace hpmseis::app {

/// What a free-surface treatment needs, in points per minimum Rayleigh wavelength
/// c_R(min) / f_max / h (the convention of the banner's points per S wavelength), as
/// docs/verification.md measured it. One row per method and surface; edit here when a better
/// surface changes the figures.
struct SurfaceRule {
  const char* method;   ///< "hpm", "fdm", "fem"
  const char* surface;  ///< HPM: particles.surface; "" for FDM and FEM (their own surface)
  /// The row holds for a free surface made only of lattice lines (horizontal and vertical
  /// segments: a box, a flat profile), for any other, or for both.
  enum class Shape { lattice_aligned, other, any } shape;
  double min_points;     ///< below this the banner warns; infinity: no resolution suffices
  const char* evidence;  ///< what the verification measured (for the warning)
};
const std::vector<SurfaceRule>& surface_rules();

/// The banner line about the free surface, its warning and the summary fields.
struct SurfaceCheck {
  bool has_free_surface = false;
  double rayleigh_speed_min = 0.0;     ///< m/s, over the materials present with vs > 0
  double points_per_rayleigh = 0.0;    ///< c_R(min) / f_max / h
  bool lattice_aligned = true;         ///< every free segment horizontal or vertical
  bool rayleigh_excited = false;       ///< a source within a Rayleigh wavelength, or a packet
  const SurfaceRule* rule = nullptr;
  std::string banner;                  ///< "  surface      ..." (empty without a free surface)
  std::optional<std::string> warning;  ///< without the "warning" column
};

/// `present[m]`: material m fills part of the model (all of them for FDM and FEM); `h` the
/// method's spacing, `f_max` the sources' band edge (Hz), `spacing_key` the key of h.
SurfaceCheck check_free_surface(const Scene& scene, const Discretisation& disc,
                                const std::string& method, double h, double f_max,
                                const std::vector<char>& present, const std::string& spacing_key);

/// A warning when `every` whole steps of dt differ from the interval the scene asked for
/// (`key`, e.g. output.snapshot_interval) by more than 10 %: an interval far below dt becomes
/// every step, one longer than the run gives only t = 0. nullopt when none is needed.
std::optional<std::string> interval_warning(const Scene& scene, const std::string& key,
                                            double requested, int every, double dt,
                                            std::size_t n_steps);

}  // namespace hpmseis::app
