#include "geometry/profile.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"
#include "geometry/validate.hpp"

namespace hpmseis::geometry {
namespace {

/// Coordinates beyond this are taken for a unit or column mistake (m).
constexpr double kMaxCoordinate = 1e7;
/// Consecutive distances closer than this are one point twice (m). It also keeps the slopes
/// finite (at most 2 kMaxCoordinate / kMinStep): denormal steps made the spline NaN (fuzzing).
constexpr double kMinStep = 1e-6;

/// Splits a data line at commas, semicolons, tabs and spaces.
std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (const char c : line) {
    if (c == ',' || c == ';' || c == ' ' || c == '\t' || c == '\r') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

/// A decimal number ("12", "-3.5e2", "nan", "inf"; optionally in double quotes); no hex.
bool parse_number(std::string s, double& v) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  for (const char c : s)
    if (c == 'x' || c == 'X') return false;
  const char* p = s.c_str();
  char* end = nullptr;
  errno = 0;
  v = std::strtod(p, &end);
  return end != p && *end == '\0';
}

/// Slopes of the monotone cubic Hermite interpolant (Fritsch & Carlson 1980): smooth, and
/// never overshoots the data (a natural spline can invent troughs and peaks between points).
std::vector<double> monotone_slopes(const std::vector<Vec2>& p) {
  const std::size_t n = p.size();
  std::vector<double> d(n - 1), m(n, 0.0);
  for (std::size_t k = 0; k + 1 < n; ++k) d[k] = (p[k + 1].y - p[k].y) / (p[k + 1].x - p[k].x);
  m[0] = d[0];
  m[n - 1] = d[n - 2];
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (d[k - 1] * d[k] <= 0.0) continue;  // a local extremum stays flat
    // Weighted harmonic mean of the neighbouring secants (Fritsch-Butland form).
    const double h0 = p[k].x - p[k - 1].x, h1 = p[k + 1].x - p[k].x;
    const double w0 = 2.0 * h1 + h0, w1 = h1 + 2.0 * h0;
    m[k] = (w0 + w1) / (w0 / d[k - 1] + w1 / d[k]);
  }
  return m;
}

double evaluate(const std::vector<Vec2>& p, const std::vector<double>& m, double x,
                Interpolation how) {
  const auto it = std::upper_bound(p.begin(), p.end(), x,
                                   [](double xx, const Vec2& v) { return xx < v.x; });
  std::size_t k = static_cast<std::size_t>(it - p.begin());
  k = std::clamp<std::size_t>(k, 1, p.size() - 1);
  const Vec2 a = p[k - 1], b = p[k];
  const double h = b.x - a.x, t = (x - a.x) / h;
  if (how == Interpolation::linear) return a.y + t * (b.y - a.y);
  // Cubic Hermite with slopes m: h00 y_a + h10 h m_a + h01 y_b + h11 h m_b.
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * a.y + (t3 - 2 * t2 + t) * h * m[k - 1] +
         (-2 * t3 + 3 * t2) * b.y + (t3 - t2) * h * m[k];
}

}  // namespace

Profile read_profile(const std::string& path, const ProfileFormat& format) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open the profile file '" + path + "'");
  if (format.distance_column < 1 || format.elevation_column < 1 ||
      format.distance_column == format.elevation_column)
    throw InputError(path + ": the distance and elevation columns must be two different "
                            "columns counted from 1");
  Profile p;
  p.file = path;
  std::string line;
  std::size_t line_no = 0;
  bool header_allowed = true;
  const auto need = static_cast<std::size_t>(std::max(format.distance_column, format.elevation_column));
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
    // A UTF-16 export (a spreadsheet's "Unicode text") would read as one header and no data.
    const bool utf16_bom =
        line_no == 1 && (line.rfind("\xFF\xFE", 0) == 0 || line.rfind("\xFE\xFF", 0) == 0);
    if (utf16_bom || line.find('\0') != std::string::npos)
      throw InputError(strprintf("%s:%zu: the file is UTF-16 or binary (NUL bytes or a UTF-16 "
                                 "byte-order mark), not text; save it as UTF-8 or ASCII CSV",
                                 path.c_str(), line_no));
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const std::vector<std::string> f = split_fields(line);
    if (f.empty()) continue;
    double dist, elev;
    const bool ok_d = f.size() >= need && parse_number(f[static_cast<std::size_t>(format.distance_column - 1)], dist);
    const bool ok_e = f.size() >= need && parse_number(f[static_cast<std::size_t>(format.elevation_column - 1)], elev);
    if (!ok_d || !ok_e) {
      // A header line ("distance,elevation"): no number where the data columns are.
      double dummy;
      const bool d_num = f.size() >= static_cast<std::size_t>(format.distance_column) &&
                         parse_number(f[static_cast<std::size_t>(format.distance_column - 1)], dummy);
      const bool e_num = f.size() >= static_cast<std::size_t>(format.elevation_column) &&
                         parse_number(f[static_cast<std::size_t>(format.elevation_column - 1)], dummy);
      if (header_allowed && !d_num && !e_num) {
        header_allowed = false;
        continue;
      }
      if (f.size() < need)
        throw InputError(strprintf("%s:%zu: %zu column(s), but column %zu is needed (distance "
                                   "in column %d, elevation in column %d)",
                                   path.c_str(), line_no, f.size(), need,
                                   format.distance_column, format.elevation_column));
      throw InputError(strprintf("%s:%zu: '%s' is not a number", path.c_str(), line_no,
                                 f[static_cast<std::size_t>(!ok_d ? format.distance_column - 1
                                                                  : format.elevation_column - 1)]
                                     .c_str()));
    }
    header_allowed = false;
    if (!std::isfinite(dist) || !std::isfinite(elev))
      throw InputError(strprintf("%s:%zu: distance %s and elevation %s must be finite (NaN marks "
                                 "missing data, e.g. outside the grid in gmt grdtrack); remove "
                                 "or fill those points",
                                 path.c_str(), line_no, num(dist).c_str(), num(elev).c_str()));
    dist *= format.distance_scale;
    if (!(std::fabs(dist) <= kMaxCoordinate) || !(std::fabs(elev) <= kMaxCoordinate))
      throw InputError(strprintf("%s:%zu: distance %s m or elevation %s m is beyond %s m; check "
                                 "the columns and units",
                                 path.c_str(), line_no, num(dist).c_str(), num(elev).c_str(),
                                 num(kMaxCoordinate).c_str()));
    if (!p.points.empty() && !(dist > p.points.back().x))
      throw InputError(strprintf(
          "%s:%zu: distance %s m is %s the previous point's %s m (line %zu); distances must "
          "increase strictly along the profile",
          path.c_str(), line_no, num(dist).c_str(),
          dist == p.points.back().x ? "equal to" : "smaller than", num(p.points.back().x).c_str(),
          p.lines.back()));
    if (!p.points.empty() && dist - p.points.back().x < kMinStep)
      throw InputError(strprintf(
          "%s:%zu: distance %s m is only %s m after the previous point's %s m (line %zu); points "
          "closer than %s m are duplicates (and make the slopes meaningless): remove one",
          path.c_str(), line_no, num(dist).c_str(), num(dist - p.points.back().x).c_str(),
          num(p.points.back().x).c_str(), p.lines.back(), num(kMinStep).c_str()));
    p.points.push_back({dist, elev});
    p.lines.push_back(line_no);
  }
  if (p.points.size() < 2)
    throw InputError(strprintf("%s: %zu data point(s); a profile needs at least 2", path.c_str(),
                               p.points.size()));
  return p;
}

Profile resample_profile(const Profile& p, double step, Interpolation interpolation) {
  if (!(step > 0.0) || !std::isfinite(step))
    throw InputError("profile resampling step must be a positive number of metres");
  const double x0 = p.points.front().x, x1 = p.points.back().x;
  const double n_steps = std::ceil((x1 - x0) / step - 1e-9);
  if (n_steps > 1e7)
    throw InputError(strprintf("%s: resampling %s m of profile every %s m gives %.3g points; use "
                               "a larger step",
                               p.file.c_str(), num(x1 - x0).c_str(), num(step).c_str(), n_steps));
  const std::vector<double> m =
      interpolation == Interpolation::spline ? monotone_slopes(p.points) : std::vector<double>();
  Profile out;
  out.file = p.file;
  const auto n = static_cast<std::size_t>(std::max(1.0, n_steps));
  for (std::size_t k = 0; k <= n; ++k) {
    const double x = k == n ? x1 : x0 + (x1 - x0) * static_cast<double>(k) / static_cast<double>(n);
    out.points.push_back({x, evaluate(p.points, m, x, interpolation)});
    out.lines.push_back(0);
  }
  return out;
}

void add_interfaces(Domain& d, const std::vector<InterfaceSpec>& layers) {
  const double x0 = d.xmin, x1 = d.xmax, width = x1 - x0;
  for (const InterfaceSpec& l : layers) {
    const Profile ip = read_profile(l.file, l.format);
    if (ip.points.front().x > x0 + 1e-9 * width || ip.points.back().x < x1 - 1e-9 * width)
      throw InputError(strprintf(
          "%s: the interface spans distances %s to %s m, but the domain spans %s to %s m; "
          "extend it to both ends",
          l.file.c_str(), num(ip.points.front().x).c_str(), num(ip.points.back().x).c_str(),
          num(x0).c_str(), num(x1).c_str()));
    // Below the free surface at every interface vertex; validate() then checks with CGAL that
    // no interface segment crosses a free segment.
    for (std::size_t k = 0; k < ip.points.size(); ++k) {
      const Vec2 v = ip.points[k];
      double s;
      if (v.x < x0 || v.x > x1 || !d.free_surface_height(v.x, s)) continue;
      if (!(v.y < s))
        throw InputError(strprintf("%s:%zu: the interface at distance %s m is at %s m, not below "
                                   "the free surface (%s m there); interfaces must stay below it",
                                   l.file.c_str(), ip.lines[k], num(v.x).c_str(), num(v.y).c_str(),
                                   num(s).c_str()));
    }
    double top = -INFINITY;
    for (const Vec2& v : ip.points) top = std::max(top, v.y);
    if (!(top > d.ymin))
      throw InputError(strprintf("%s: the interface lies at or below the bottom of the domain "
                                 "(%s m); it claims no ground for material '%s'",
                                 l.file.c_str(), num(d.ymin).c_str(), l.material.c_str()));
    d.interfaces.push_back({ip.points, l.material, l.file});
  }
}

Domain make_profile_domain(const ProfileDomainSpec& spec, const std::vector<InterfaceSpec>& layers) {
  Profile prof = read_profile(spec.file, spec.format);
  const double h = spec.spacing;
  if (spec.resample)
    prof = resample_profile(prof, *spec.resample, spec.interpolation);
  else if (spec.interpolation == Interpolation::spline)
    prof = resample_profile(prof, 0.5 * h, spec.interpolation);

  const auto min_it = std::min_element(prof.points.begin(), prof.points.end(),
                                       [](Vec2 a, Vec2 b) { return a.y < b.y; });
  const double lowest = min_it->y;
  if (!(spec.bottom < lowest)) {
    const std::size_t k = static_cast<std::size_t>(min_it - prof.points.begin());
    throw InputError(strprintf(
        "domain.bottom = %s m is not below the terrain: the profile %s reaches down to %s m "
        "(at distance %s m%s); set the bottom below %s m",
        num(spec.bottom).c_str(), spec.file.c_str(), num(lowest).c_str(),
        num(prof.points[k].x).c_str(),
        prof.lines[k] ? strprintf(", line %zu", prof.lines[k]).c_str() : "", num(lowest).c_str()));
  }
  const double x0 = prof.points.front().x, x1 = prof.points.back().x;
  const double thickness = lowest - spec.bottom, width = x1 - x0;
  if (h > 0.0 && (thickness < 3.0 * h || width < 3.0 * h))
    throw InputError(strprintf(
        "particles.spacing = %s m is too coarse for the domain of %s: it is %s m wide and only "
        "%s m thick at its thinnest (under distance %s m); the spacing must be at most a third "
        "of both, i.e. <= %s m",
        num(h).c_str(), spec.file.c_str(), num(width).c_str(), num(thickness).c_str(),
        num(min_it->x).c_str(), num(std::min(thickness, width) / 3.0).c_str()));

  for (const std::string& s : spec.absorbing)
    if (s != "left" && s != "right" && s != "bottom")
      throw InputError("[boundary] absorbing: '" + s + "' is not a side of a profile domain; use "
                       "\"left\", \"right\" and \"bottom\" (the profile itself is the free surface)");
  auto absorbing = [&](const char* side) {
    return std::find(spec.absorbing.begin(), spec.absorbing.end(), side) != spec.absorbing.end()
               ? BoundaryKind::absorbing
               : BoundaryKind::free;
  };

  // Counter-clockwise: bottom left -> bottom right -> up the right side -> along the profile
  // from right to left -> down the left side.
  Domain d;
  d.type = "profile";
  d.outer.push_back({x0, spec.bottom});
  d.outer.push_back({x1, spec.bottom});
  for (std::size_t k = prof.points.size(); k-- > 0;) d.outer.push_back(prof.points[k]);
  d.update_bounds();
  const std::size_t n_profile = prof.points.size();
  tag_boundary(d, [&](std::size_t edge, std::size_t) {
    BoundarySegment s;
    if (edge == 0) {
      s.name = "bottom";
      s.kind = absorbing("bottom");
      s.origin = "the bottom of " + spec.file;
    } else if (edge == 1) {
      s.name = "right";
      s.kind = absorbing("right");
      s.origin = "the right side of " + spec.file;
    } else if (edge == n_profile + 1) {
      s.name = "left";
      s.kind = absorbing("left");
      s.origin = "the left side of " + spec.file;
    } else {
      // edge e joins profile points (n_profile - e + 1) and (n_profile - e)
      const std::size_t k = n_profile - edge;
      s.name = "surface";
      s.kind = BoundaryKind::free;
      s.origin = prof.lines[k] ? strprintf("%s:%zu", spec.file.c_str(), prof.lines[k])
                               : strprintf("%s (resampled point %zu)", spec.file.c_str(), k);
    }
    return s;
  });

  add_interfaces(d, layers);
  d.description = strprintf("profile %s, %s m wide, elevation %s to %s m, bottom at %s m",
                            spec.file.c_str(), num(width).c_str(), num(lowest).c_str(),
                            num(d.ymax).c_str(), num(spec.bottom).c_str());
  validate(d);
  return d;
}

}  // namespace hpmseis::geometry
