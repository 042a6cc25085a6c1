#pragma once
// Topography profiles: a file of (distance, elevation) pairs along a cross-section, as written by
// `gmt project | gmt grdtrack`, a spreadsheet or `hpmseis profile`. The profile is the free
// surface of a domain with a flat bottom; layer interfaces are profiles too.
#include <optional>
#include <string>
#include <vector>

#include "core/vec2.hpp"
#include "geometry/domain.hpp"

namespace hpmseis::geometry {

enum class Interpolation {
  linear,  ///< straight lines between the points (the default)
  spline,  ///< monotone cubic through the points (Fritsch-Carlson: smooth, no overshoot)
};

/// How to read a profile file: CSV or whitespace columns, '#' comments and one header line
/// allowed; distances strictly increasing (by at least 1e-6 m).
struct ProfileFormat {
  int distance_column = 1;      ///< 1-based
  int elevation_column = 2;     ///< 1-based
  double distance_scale = 1.0;  ///< metres per file unit of distance (1000 for km)
};

/// A profile read from a file: points (distance, elevation) in m, and each point's file line.
struct Profile {
  std::string file;
  std::vector<Vec2> points;
  std::vector<std::size_t> lines;
};

/// Reads and checks a profile; throws InputError naming the file and line for unreadable
/// numbers, NaN/inf, missing columns, repeated, decreasing or less than 1e-6 m apart distances,
/// fewer than 2 points.
Profile read_profile(const std::string& path, const ProfileFormat& format);

/// The profile sampled every `step` m from its first to its last distance (both kept exactly).
Profile resample_profile(const Profile& p, double step, Interpolation interpolation);

struct ProfileDomainSpec {
  std::string file;
  ProfileFormat format;
  double bottom = 0.0;                   ///< elevation of the flat bottom (m)
  std::optional<double> resample;        ///< m; default: the file's points (linear), h/2 (spline)
  Interpolation interpolation = Interpolation::linear;
  std::vector<std::string> absorbing = {"left", "right", "bottom"};  ///< sides with a sponge
  double spacing = 0.0;                  ///< particle spacing h (m), for resolution checks
};

struct InterfaceSpec {
  std::string file;
  ProfileFormat format;
  std::string material;  ///< fills the ground below the interface
};

/// Reads the interface profiles and attaches them to the domain; throws InputError for an
/// interface that does not span the domain's x range or rises above the free surface.
void add_interfaces(Domain& d, const std::vector<InterfaceSpec>& layers);

/// The domain under a profile: the profile is the free surface, the sides and the bottom are
/// tagged absorbing (unless `absorbing` says otherwise); interfaces split it into layers.
/// Throws InputError for a bottom above the terrain, a spacing too coarse for the domain,
/// interfaces that do not span the profile or that cross the surface.
Domain make_profile_domain(const ProfileDomainSpec& spec, const std::vector<InterfaceSpec>& layers);

}  // namespace hpmseis::geometry
