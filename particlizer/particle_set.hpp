#pragma once
// The particle discretisation of a domain, structure of arrays. Lattice particles are stored
// row by row (y rows from the bottom, x increasing within a row), conforming surface particles
// after them; the solver uses the row order to find contiguous runs of interior particles but
// works for any order.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/vec2.hpp"

namespace hpmseis::particles {

/// Bits of ParticleSet::flags.
enum ParticleFlag : std::uint8_t {
  kFreeSurface = 1u << 0,    ///< within one spacing of a traction-free boundary
  kAbsorbingEdge = 1u << 1,  ///< within one spacing of an absorbing boundary
  kOnSurface = 1u << 2,      ///< placed exactly on the free surface (conforming mode)
  kStripVolume = 1u << 3,    ///< volume is its column's strip up to the surface (fitted mode)
};

struct ParticleSet {
  double spacing = 0.0;             ///< lattice spacing h (m)
  std::vector<double> x, y;         ///< reference positions X_i (m)
  std::vector<double> volume;       ///< V_i, area per unit thickness (m^2)
  std::vector<int> material;        ///< index into the scene's material list
  std::vector<std::uint8_t> flags;  ///< ParticleFlag bits
  /// Distance to the nearest free-surface segment (m); infinity beyond one spacing.
  std::vector<double> surface_distance;
  /// Outward unit normal of the free surface at the nearest point (0 beyond one spacing).
  std::vector<double> normal_x, normal_y;

  std::size_t size() const { return x.size(); }
  Vec2 position(std::size_t i) const { return {x[i], y[i]}; }
  /// Appends one particle (no surface data).
  void add(Vec2 p, double v, int mat, std::uint8_t f);
  /// Keeps the particles with keep[i] true, in order.
  void filter(const std::vector<char>& keep);
  /// Throws InputError if the arrays disagree in length or hold non-finite/non-positive values.
  void validate() const;
  double total_volume() const;
};

}  // namespace hpmseis::particles
