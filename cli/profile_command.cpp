#include "cli/profile_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cli/output_paths.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "geometry/dem_profile.hpp"

namespace hpmseis::app {
namespace {

/// One decimal number filling [begin, end) apart from blanks; false otherwise (no hex, inf, nan).
bool parse_number(const std::string& s, std::size_t begin, std::size_t end, double& v) {
  while (begin < end && (s[begin] == ' ' || s[begin] == '\t')) ++begin;
  while (end > begin && (s[end - 1] == ' ' || s[end - 1] == '\t')) --end;
  if (begin == end) return false;
  const std::string t = s.substr(begin, end - begin);
  if (t.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  char* stop = nullptr;
  v = std::strtod(t.c_str(), &stop);
  return stop == t.c_str() + t.size() && std::isfinite(v);
}

}  // namespace

Vec2 parse_point(const std::string& text, const std::string& option) {
  const std::size_t comma = text.find(',');
  Vec2 p;
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos ||
      !parse_number(text, 0, comma, p.x) || !parse_number(text, comma + 1, text.size(), p.y))
    throw InputError(option + " \"" + text + "\": expected x,y in the raster's CRS units, two "
                     "numbers separated by one comma (easting,northing in m for a projected CRS, "
                     "lon,lat in degrees for a geographic one), e.g. " + option + " 500000,5000000");
  return p;
}

int profile_command(const ProfileOptions& o) {
  if (o.raster.empty()) throw InputError("profile: give the DEM raster file");
  if (o.out.empty()) throw InputError("profile: --out: give the output CSV file, e.g. --out profile.csv");
  const Vec2 a = parse_point(o.from, "--from");
  const Vec2 b = parse_point(o.to, "--to");
  if (!(o.step > 0.0) || !std::isfinite(o.step))
    throw InputError("--step " + num(o.step) + ": must be a positive distance in m, e.g. --step 10");
  check_output_file(o.out, "--out");

  const geometry::DemCrossSection p = geometry::dem_cross_section(o.raster, a, b, o.step);
  const std::vector<std::string> comments = {
      "hpmseis " HPMSEIS_VERSION " profile: terrain cross-section of a DEM",
      "raster: " + o.raster + " (band 1)",
      strprintf("from: %.12g,%.12g", a.x, a.y),
      strprintf("to: %.12g,%.12g", b.x, b.y),
      "step: " + num(o.step) + " m (the last interval ends at 'to' and may be shorter)"};
  geometry::write_profile_csv(o.out, p, comments);

  if (!o.quiet) {
    double zmin = INFINITY, zmax = -INFINITY;
    for (const auto& q : p.points) zmin = std::min(zmin, q.elevation), zmax = std::max(zmax, q.elevation);
    std::printf("profile: %zu points over %.3f m (%s, %s), elevation %.2f..%.2f m -> %s\n",
                p.points.size(), p.length, p.crs_name.c_str(),
                p.geographic ? "geodesic" : "straight line", zmin, zmax, o.out.c_str());
  }
  return 0;
}

}  // namespace hpmseis::app
