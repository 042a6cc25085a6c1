#include "particlizer/lattice_fill.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/round_divisors.hpp"
#include "particlizer/conforming.hpp"
#include "particlizer/fitted_surface.hpp"
#include "particlizer/particle_grid.hpp"
#include "particlizer/representation.hpp"

namespace hpmseis::particles {
namespace {

/// Number of cells of size h along a box side of length L; L must be a multiple of h.
/// `sides` are both side lengths, for the suggestion of round spacings that divide them.
long cells_along(double length, double h, const char* axis, const std::vector<double>& sides) {
  const double ratio = length / h;
  const double n = std::round(ratio);
  // At most 1e-6 of a cell off in total, so the lattice never overshoots the box noticeably.
  if (std::fabs(ratio - n) > 1e-6) {
    std::string example = round_divisor_text(sides, h);
    if (example.empty()) example = num(length / std::ceil(ratio)) + " m";
    throw InputError(strprintf(
        "%s m does not divide the box %s-extent %s m (%.6g cells); "
        "choose a spacing that divides both sides (%s m x %s m), e.g. %s",
        num(h).c_str(), axis, num(length).c_str(), ratio, num(sides[0]).c_str(),
        num(sides[1]).c_str(), example.c_str()));
  }
  return static_cast<long>(n);
}

/// Edges bucketed by the lattice rows they cross, so each row visits only its own edges.
struct RowIndex {
  std::vector<std::vector<std::pair<Vec2, Vec2>>> edges;  // per row
  RowIndex(const std::vector<const geometry::Ring*>& rings, double ymin, double h, long ny) {
    edges.resize(static_cast<std::size_t>(ny));
    for (const geometry::Ring* rp : rings) {
      const geometry::Ring& r = *rp;
      for (std::size_t k = 0; k < r.size(); ++k) {
        // Canonical order (lower end first), so that an edge shared by two regions gives the
        // same crossing in both, to the last bit.
        Vec2 a = r[k], b = r[(k + 1) % r.size()];
        if (b.y < a.y || (b.y == a.y && b.x < a.x)) std::swap(a, b);
        const double lo = a.y, hi = b.y;
        const long j0 = std::max(0L, static_cast<long>(std::floor((lo - ymin) / h - 0.5)) - 1);
        const long j1 = std::min(ny - 1, static_cast<long>(std::ceil((hi - ymin) / h - 0.5)) + 1);
        for (long j = j0; j <= j1; ++j) edges[static_cast<std::size_t>(j)].push_back({a, b});
      }
    }
  }
  void intervals(long j, double y, std::vector<double>& xs) const {
    xs.clear();
    for (const auto& [a, b] : edges[static_cast<std::size_t>(j)])
      if (a.y <= y && y < b.y) xs.push_back(a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x));
    std::sort(xs.begin(), xs.end());
  }
};

int material_index(const std::string& name, const LatticeSpec& spec, const std::string& origin) {
  if (name.empty()) return spec.material;
  for (std::size_t k = 0; k < spec.material_names.size(); ++k)
    if (spec.material_names[k] == name) return static_cast<int>(k);
  std::string known;
  for (const std::string& m : spec.material_names) known += (known.empty() ? "" : ", ") + m;
  throw InputError(origin + ": material '" + name + "' is not one of the scene's materials (" +
                   known + "); add a [[material]] of that name or rename it");
}

/// y of a polyline with increasing x at x (clamped to its ends).
double polyline_y(const std::vector<Vec2>& line, double x) {
  if (x <= line.front().x) return line.front().y;
  if (x >= line.back().x) return line.back().y;
  const auto it = std::lower_bound(line.begin(), line.end(), x,
                                   [](const Vec2& v, double xx) { return v.x < xx; });
  const Vec2 b = *it, a = *(it - 1);
  return a.y + (x - a.x) / (b.x - a.x) * (b.y - a.y);
}

/// Free-surface flags, distances and normals, and absorbing-edge flags (within one spacing).
void mark_boundaries(const geometry::Domain& domain, ParticleSet& ps) {
  const double h = ps.spacing;
  std::vector<long> seg;
  const std::vector<double> dfree = boundary_distance(ps, domain, geometry::BoundaryKind::free, h, &seg);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!std::isfinite(dfree[i])) continue;
    ps.flags[i] |= kFreeSurface;
    ps.surface_distance[i] = dfree[i];
    const Vec2 n = geometry::outward_normal(domain.boundary[static_cast<std::size_t>(seg[i])],
                                            ps.position(i));
    ps.normal_x[i] = n.x;
    ps.normal_y[i] = n.y;
  }
  const std::vector<double> dabs = boundary_distance(ps, domain, geometry::BoundaryKind::absorbing, h);
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (std::isfinite(dabs[i])) ps.flags[i] |= kAbsorbingEdge;
}

}  // namespace

const char* surface_mode_name(SurfaceMode m) {
  switch (m) {
    case SurfaceMode::conforming: return "conforming";
    case SurfaceMode::fitted: return "fitted";
    case SurfaceMode::staircase: break;
  }
  return "staircase";
}

double lattice_particle_count(const geometry::Domain& domain, double spacing) {
  return std::ceil((domain.xmax - domain.xmin) / spacing - 1e-9) *
         std::ceil((domain.ymax - domain.ymin) / spacing - 1e-9);
}

std::vector<double> boundary_distance(const ParticleSet& ps, const geometry::Domain& domain,
                                      geometry::BoundaryKind kind, double radius,
                                      std::vector<long>* nearest) {
  return boundary_distance(ps.x, ps.y, domain, kind, radius, nearest);
}

std::vector<double> boundary_distance(const std::vector<double>& px, const std::vector<double>& py,
                                      const geometry::Domain& domain, geometry::BoundaryKind kind,
                                      double radius, std::vector<long>* nearest) {
  struct Points {
    const std::vector<double>& x;
    const std::vector<double>& y;
  } ps{px, py};
  const std::size_t n = px.size();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  if (nearest) nearest->assign(n, -1);
  if (n == 0) return dist;
  // Particles in a uniform grid of cells of size `radius`; each segment visits the cells its
  // bounding box (grown by the radius) touches.
  const double cell = std::max(radius, 1e-12);
  double x0 = ps.x[0], y0 = ps.y[0], x1 = x0, y1 = y0;
  for (std::size_t i = 0; i < n; ++i) {
    x0 = std::min(x0, ps.x[i]);
    x1 = std::max(x1, ps.x[i]);
    y0 = std::min(y0, ps.y[i]);
    y1 = std::max(y1, ps.y[i]);
  }
  const long ncx = static_cast<long>((x1 - x0) / cell) + 1, ncy = static_cast<long>((y1 - y0) / cell) + 1;
  if (static_cast<double>(ncx) * static_cast<double>(ncy) > 4e8)
    throw InputError("boundary distance: radius too small for the domain");
  std::vector<std::int64_t> begin(static_cast<std::size_t>(ncx * ncy) + 1, 0);
  std::vector<std::int32_t> items(n);
  auto cell_of = [&](std::size_t i) {
    const long cx = std::min(ncx - 1, static_cast<long>((ps.x[i] - x0) / cell));
    const long cy = std::min(ncy - 1, static_cast<long>((ps.y[i] - y0) / cell));
    return static_cast<std::size_t>(cy * ncx + cx);
  };
  for (std::size_t i = 0; i < n; ++i) ++begin[cell_of(i) + 1];
  for (std::size_t c = 0; c + 1 < begin.size(); ++c) begin[c + 1] += begin[c];
  {
    std::vector<std::int64_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t i = 0; i < n; ++i) items[static_cast<std::size_t>(fill[cell_of(i)]++)] = static_cast<std::int32_t>(i);
  }
  for (std::size_t s = 0; s < domain.boundary.size(); ++s) {
    const geometry::BoundarySegment& seg = domain.boundary[s];
    if (seg.kind != kind) continue;
    const Vec2 a = seg.a, ab = seg.b - seg.a;
    const double len2 = dot(ab, ab);
    const long cx0 = std::max(0L, static_cast<long>((std::min(a.x, seg.b.x) - radius - x0) / cell));
    const long cx1 = std::min(ncx - 1, static_cast<long>((std::max(a.x, seg.b.x) + radius - x0) / cell));
    const long cy0 = std::max(0L, static_cast<long>((std::min(a.y, seg.b.y) - radius - y0) / cell));
    const long cy1 = std::min(ncy - 1, static_cast<long>((std::max(a.y, seg.b.y) + radius - y0) / cell));
    for (long cy = cy0; cy <= cy1; ++cy)
      for (long cx = cx0; cx <= cx1; ++cx) {
        const auto c = static_cast<std::size_t>(cy * ncx + cx);
        for (std::int64_t q = begin[c]; q < begin[c + 1]; ++q) {
          const auto i = static_cast<std::size_t>(items[static_cast<std::size_t>(q)]);
          const Vec2 p{ps.x[i], ps.y[i]};
          const double t = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
          const double d = norm(p - (a + t * ab));
          if (d <= radius && d < dist[i]) {
            dist[i] = d;
            if (nearest) (*nearest)[i] = static_cast<long>(s);
          }
        }
      }
  }
  return dist;
}

ParticleSet fill_lattice(const geometry::Domain& domain, const LatticeSpec& spec,
                         FillReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  const double h = spec.spacing;
  if (!(h > 0.0) || !std::isfinite(h))
    throw InputError("the spacing must be a positive number of metres");
  long nx, ny;
  if (domain.type == "box") {
    const std::vector<double> sides = {domain.xmax - domain.xmin, domain.ymax - domain.ymin};
    nx = cells_along(sides[0], h, "x", sides);
    ny = cells_along(sides[1], h, "y", sides);
  } else {
    nx = static_cast<long>(std::ceil((domain.xmax - domain.xmin) / h - 1e-9));
    ny = static_cast<long>(std::ceil((domain.ymax - domain.ymin) / h - 1e-9));
  }
  if (nx < 3 || ny < 3)
    throw InputError(strprintf(
        "%s m gives only %ld x %ld lattice cells over the domain; it needs at least 3 "
        "particles across in each direction; use a smaller spacing",
        num(h).c_str(), nx, ny));

  std::vector<const geometry::Ring*> rings = {&domain.outer};
  for (const auto& hole : domain.holes) rings.push_back(&hole);
  const RowIndex index(rings, domain.ymin, h, ny);

  // Region rings per material (scan-lines as for the domain).
  std::vector<RowIndex> region_index;
  std::vector<int> region_material;
  for (const auto& r : domain.regions) {
    std::vector<const geometry::Ring*> rr = {&r.outer};
    for (const auto& hole : r.holes) rr.push_back(&hole);
    region_index.emplace_back(rr, domain.ymin, h, ny);
    region_material.push_back(material_index(r.material, spec, r.origin));
  }
  std::vector<int> interface_material;
  for (const auto& i : domain.interfaces)
    interface_material.push_back(material_index(i.material, spec, i.origin));

  ParticleSet ps;
  ps.spacing = h;
  std::vector<double> xs, rxs;
  for (long j = 0; j < ny; ++j) {
    const double y = domain.ymin + (static_cast<double>(j) + 0.5) * h;
    index.intervals(j, y, xs);
    if (xs.size() % 2 != 0) xs.pop_back();  // a tangency at a vertex: drop the stray crossing
    std::vector<std::pair<std::size_t, std::vector<double>>> region_rows;
    for (std::size_t r = 0; r < region_index.size(); ++r) {
      region_index[r].intervals(j, y, rxs);
      region_rows.emplace_back(r, rxs);
    }
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      // Columns i with centre x_i = xmin + (i + 1/2) h in [xs[k], xs[k+1]]: a centre on the
      // boundary counts as inside on either side (as Domain::contains does).
      // (Within 1e-9 h counts as on the boundary: the crossing's rounding must not decide.)
      const long i0 = std::max(0L, static_cast<long>(std::ceil((xs[k] - domain.xmin) / h - 0.5 - 1e-9)));
      const long i1 = std::min(nx - 1, static_cast<long>(std::floor((xs[k + 1] - domain.xmin) / h - 0.5 + 1e-9)));
      for (long i = i0; i <= i1; ++i) {
        const double x = domain.xmin + (static_cast<double>(i) + 0.5) * h;
        int mat = spec.material;
        bool in_region = false;
        for (const auto& [r, rx] : region_rows) {
          const auto it = std::upper_bound(rx.begin(), rx.end(), x);
          if ((it - rx.begin()) % 2 == 1) {
            mat = region_material[r];
            in_region = true;
            break;
          }
        }
        if (!in_region && !domain.regions.empty()) {
          // On a shared region edge to the last bit: ask CGAL.
          mat = material_index(domain.material_at({x, y}), spec, "the domain");
        } else if (!in_region && !domain.interfaces.empty()) {
          double best = std::numeric_limits<double>::infinity();
          for (std::size_t q = 0; q < domain.interfaces.size(); ++q) {
            const double yi = polyline_y(domain.interfaces[q].line, x);
            if (yi > y && yi < best) {
              best = yi;
              mat = interface_material[q];
            }
          }
        }
        ps.add({x, y}, h * h, mat, 0);
      }
    }
  }
  if (ps.size() == 0)
    throw InputError(strprintf("the domain holds no lattice point at spacing %s m; use a smaller "
                               "spacing", num(h).c_str()));

  FillReport rep;
  rep.n_lattice = ps.size();
  if (spec.surface == SurfaceMode::fitted) fit_to_surface(domain, spec, ps, rep);
  mark_boundaries(domain, ps);
  // Features thinner than h: the tips of one-particle-wide ones go (their A_i is singular;
  // conforming does this with its volume repairs), and the ground no particle represents is
  // measured for the warning. A model that falls apart or loses a layer is refused.
  if (spec.surface == SurfaceMode::conforming)
    make_conforming(domain, spec, ps, rep);
  else
    remove_unsupported(spec, {}, ps, rep);
  // (Cut-off pieces are no neighbours of the rest: removing them changes no other A_i.)
  remove_detached(spec, ps, rep);
  check_materials_represented(domain, spec, ps);
  measure_lost_ground(domain, spec, ps, rep);
  rep.per_material.assign(std::max<std::size_t>(spec.material_names.size(), 1), 0);
  for (int m : ps.material)
    if (m >= 0 && static_cast<std::size_t>(m) < rep.per_material.size()) ++rep.per_material[static_cast<std::size_t>(m)];
  rep.domain_area = domain.area();
  rep.total_volume = ps.total_volume();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report) *report = rep;
  return ps;
}

}  // namespace hpmseis::particles
