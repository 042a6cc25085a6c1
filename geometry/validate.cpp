#include "geometry/validate.hpp"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <algorithm>
#include <cmath>
#include <list>
#include <map>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::geometry {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using Polygon = CGAL::Polygon_2<K>;
using EPolygon = CGAL::Polygon_2<EK>;
using EPolygonWithHoles = CGAL::Polygon_with_holes_2<EK>;

Polygon to_polygon(const Ring& r) {
  Polygon p;
  for (const Vec2& v : r) p.push_back(K::Point_2(v.x, v.y));
  return p;
}

EPolygon to_exact(const Ring& r) {
  EPolygon p;
  for (const Vec2& v : r) p.push_back(EK::Point_2(v.x, v.y));
  return p;
}

EPolygonWithHoles to_exact(const Ring& outer, const std::vector<Ring>& holes) {
  EPolygon o = to_exact(outer);
  if (o.orientation() == CGAL::CLOCKWISE) o.reverse_orientation();
  std::vector<EPolygon> hs;
  for (const Ring& h : holes) {
    EPolygon e = to_exact(h);
    if (e.orientation() == CGAL::COUNTERCLOCKWISE) e.reverse_orientation();
    hs.push_back(e);
  }
  return EPolygonWithHoles(o, hs.begin(), hs.end());
}

double area_of(const EPolygonWithHoles& p) {
  double a = std::fabs(CGAL::to_double(p.outer_boundary().area()));
  for (auto h = p.holes_begin(); h != p.holes_end(); ++h) a -= std::fabs(CGAL::to_double(h->area()));
  return a;
}

/// Index of the boundary segment that starts at ring r, edge k (for origins).
const BoundarySegment* segment_of(const Domain& d, std::size_t ring, std::size_t edge) {
  std::size_t offset = 0;
  for (std::size_t r = 0; r < ring; ++r) offset += r == 0 ? d.outer.size() : d.holes[r - 1].size();
  const std::size_t i = offset + edge;
  return i < d.boundary.size() ? &d.boundary[i] : nullptr;
}

std::string origin_of(const Domain& d, std::size_t ring, std::size_t edge) {
  const BoundarySegment* s = segment_of(d, ring, edge);
  return s && !s->origin.empty() ? s->origin : strprintf("ring %zu, edge %zu", ring, edge);
}

}  // namespace

bool find_crossing(const Ring& r, std::size_t& e1, std::size_t& e2) {
  const std::size_t n = r.size();
  // Bucket edges by x range for an O(n log n)-ish search on long profiles.
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = k;
  auto lo = [&](std::size_t k) { return std::min(r[k].x, r[(k + 1) % n].x); };
  auto hi = [&](std::size_t k) { return std::max(r[k].x, r[(k + 1) % n].x); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return lo(a) < lo(b); });
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t i = order[a];
    const K::Segment_2 si(K::Point_2(r[i].x, r[i].y), K::Point_2(r[(i + 1) % n].x, r[(i + 1) % n].y));
    for (std::size_t b = a + 1; b < n && lo(order[b]) <= hi(i); ++b) {
      const std::size_t j = order[b];
      const bool adjacent = (i + 1) % n == j || (j + 1) % n == i;
      const K::Segment_2 sj(K::Point_2(r[j].x, r[j].y), K::Point_2(r[(j + 1) % n].x, r[(j + 1) % n].y));
      if (adjacent) {
        // Adjacent edges may only share their common vertex: overlapping means a spike.
        if (si.is_degenerate() || sj.is_degenerate()) continue;
        if (CGAL::collinear(si.source(), si.target(), sj.target()) &&
            CGAL::collinear(si.source(), si.target(), sj.source())) {
          const auto o = CGAL::intersection(si, sj);
          if (o && boost::get<K::Segment_2>(&*o)) {
            e1 = std::min(i, j);
            e2 = std::max(i, j);
            return true;
          }
        }
        continue;
      }
      if (CGAL::do_intersect(si, sj)) {
        e1 = std::min(i, j);
        e2 = std::max(i, j);
        return true;
      }
    }
  }
  return false;
}

namespace {

void check_ring(const Domain& d, std::size_t ring_index, const Ring& r, bool outer) {
  const std::string what = outer ? "the domain's outer boundary" : strprintf("hole %zu", ring_index);
  if (r.size() < 3)
    throw InputError(strprintf("%s has %zu vertices; a polygon needs at least 3", what.c_str(), r.size()));
  for (std::size_t k = 0; k < r.size(); ++k) {
    const Vec2 a = r[k], b = r[(k + 1) % r.size()];
    if (!std::isfinite(a.x) || !std::isfinite(a.y))
      throw InputError(origin_of(d, ring_index, k) + ": a boundary vertex is not finite");
    if (a.x == b.x && a.y == b.y)
      throw InputError(strprintf("%s: %s repeats the vertex (%s, %s); remove the duplicate",
                                 origin_of(d, ring_index, k).c_str(), what.c_str(),
                                 num(a.x).c_str(), num(a.y).c_str()));
  }
  std::size_t e1 = 0, e2 = 0;
  if (find_crossing(r, e1, e2))
    throw InputError(strprintf("%s is not a simple polygon: the edge at %s crosses the edge at "
                               "%s; fix the geometry so that the boundary does not cross itself",
                               what.c_str(), origin_of(d, ring_index, e1).c_str(),
                               origin_of(d, ring_index, e2).c_str()));
  const Polygon p = to_polygon(r);
  const auto orientation = p.orientation();
  if (outer && orientation != CGAL::COUNTERCLOCKWISE)
    throw InputError(what + " (" + origin_of(d, ring_index, 0) +
                     ") is oriented clockwise; the outer boundary must run counter-clockwise");
  if (!outer && orientation != CGAL::CLOCKWISE)
    throw InputError(what + " (" + origin_of(d, ring_index, 0) +
                     ") is oriented counter-clockwise; holes must run clockwise");
}

}  // namespace

void validate(const Domain& d) {
  check_ring(d, 0, d.outer, true);
  for (std::size_t h = 0; h < d.holes.size(); ++h) check_ring(d, h + 1, d.holes[h], false);

  // Holes inside the outer ring, and no two rings touching or crossing.
  const Polygon outer = to_polygon(d.outer);
  std::vector<const Ring*> rings = {&d.outer};
  for (const Ring& h : d.holes) rings.push_back(&h);
  for (std::size_t a = 0; a < rings.size(); ++a) {
    for (std::size_t b = a + 1; b < rings.size(); ++b) {
      const Ring& ra = *rings[a];
      const Ring& rb = *rings[b];
      for (std::size_t i = 0; i < ra.size(); ++i) {
        const K::Segment_2 si(K::Point_2(ra[i].x, ra[i].y),
                              K::Point_2(ra[(i + 1) % ra.size()].x, ra[(i + 1) % ra.size()].y));
        for (std::size_t j = 0; j < rb.size(); ++j) {
          const K::Segment_2 sj(K::Point_2(rb[j].x, rb[j].y),
                                K::Point_2(rb[(j + 1) % rb.size()].x, rb[(j + 1) % rb.size()].y));
          if (CGAL::do_intersect(si, sj))
            throw InputError(strprintf("the boundary at %s touches or crosses the boundary at %s; "
                                       "holes must lie strictly inside the domain and apart",
                                       origin_of(d, a, i).c_str(), origin_of(d, b, j).c_str()));
        }
      }
    }
  }
  for (std::size_t h = 0; h < d.holes.size(); ++h) {
    const Vec2 v = d.holes[h].front();
    if (outer.bounded_side(K::Point_2(v.x, v.y)) != CGAL::ON_BOUNDED_SIDE)
      throw InputError(strprintf("hole %zu (%s) lies outside the domain's outer boundary",
                                 h + 1, origin_of(d, h + 1, 0).c_str()));
  }

  // Regions: disjoint interiors, and together exactly the solid.
  if (!d.regions.empty()) {
    const double area = d.area();
    std::vector<EPolygonWithHoles> regions;
    double sum = 0.0;
    for (const Region& r : d.regions) {
      const Polygon p = to_polygon(r.outer);
      if (!p.is_simple())
        throw InputError(r.origin + ": the region of material '" + r.material +
                         "' is not a simple polygon");
      regions.push_back(to_exact(r.outer, r.holes));
      sum += area_of(regions.back());
    }
    for (std::size_t a = 0; a < regions.size(); ++a)
      for (std::size_t b = a + 1; b < regions.size(); ++b) {
        std::list<EPolygonWithHoles> common;
        CGAL::intersection(regions[a], regions[b], std::back_inserter(common));
        double overlap = 0.0;
        for (const auto& c : common) overlap += area_of(c);
        if (overlap > 1e-9 * area)
          throw InputError(strprintf("%s and %s overlap (%s m^2 in common); material regions "
                                     "must not overlap",
                                     d.regions[a].origin.c_str(), d.regions[b].origin.c_str(),
                                     num(overlap).c_str()));
      }
    const EPolygonWithHoles solid = to_exact(d.outer, d.holes);
    double inside = 0.0;
    for (std::size_t a = 0; a < regions.size(); ++a) {
      std::list<EPolygonWithHoles> part;
      CGAL::intersection(regions[a], solid, std::back_inserter(part));
      double in = 0.0;
      for (const auto& c : part) in += area_of(c);
      const double ra = area_of(regions[a]);
      if (ra - in > 1e-9 * area)
        throw InputError(strprintf("%s: %s m^2 of the region of material '%s' lie outside the "
                                   "domain",
                                   d.regions[a].origin.c_str(), num(ra - in).c_str(),
                                   d.regions[a].material.c_str()));
      inside += in;
    }
    if (std::fabs(inside - area) > 1e-9 * area || std::fabs(sum - area) > 1e-9 * area)
      throw InputError(strprintf("the material regions cover %s m^2 of the %s m^2 domain; every "
                                 "part of the domain needs exactly one material region",
                                 num(inside).c_str(), num(area).c_str()));
  }

  // Interfaces must not cross the free surface. They span the domain, so their end points lie
  // on its sides, which may be free too: touching a free segment at an end point is allowed.
  for (const Interface& i : d.interfaces) {
    if (i.line.size() < 2) continue;
    const double scale = std::max(d.xmax - d.xmin, d.ymax - d.ymin);
    const double tol2 = 1e-18 * scale * scale;
    const K::Point_2 first(i.line.front().x, i.line.front().y), last(i.line.back().x, i.line.back().y);
    for (std::size_t k = 0; k + 1 < i.line.size(); ++k) {
      const K::Segment_2 si(K::Point_2(i.line[k].x, i.line[k].y),
                            K::Point_2(i.line[k + 1].x, i.line[k + 1].y));
      for (const BoundarySegment& s : d.boundary) {
        if (s.kind != BoundaryKind::free) continue;
        const K::Segment_2 ss(K::Point_2(s.a.x, s.a.y), K::Point_2(s.b.x, s.b.y));
        const auto hit = CGAL::intersection(si, ss);
        if (!hit) continue;
        if (const K::Point_2* pt = boost::get<K::Point_2>(&*hit)) {
          const bool at_end = (k == 0 && CGAL::squared_distance(*pt, first) <= tol2) ||
                              (k + 2 == i.line.size() && CGAL::squared_distance(*pt, last) <= tol2);
          const bool on_side = std::fabs(pt->x() - d.xmin) <= 1e-9 * scale ||
                               std::fabs(pt->x() - d.xmax) <= 1e-9 * scale;
          if (at_end && on_side) continue;
        }
        throw InputError(strprintf("%s: the interface segment from (%s, %s) to (%s, %s) m "
                                   "crosses the free surface at %s; interfaces must stay below it",
                                   i.origin.c_str(), num(i.line[k].x).c_str(),
                                   num(i.line[k].y).c_str(), num(i.line[k + 1].x).c_str(),
                                   num(i.line[k + 1].y).c_str(), s.origin.c_str()));
      }
    }
  }
}

}  // namespace hpmseis::geometry
