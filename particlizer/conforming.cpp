#include "particlizer/conforming.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "core/format.hpp"
#include "particlizer/particle_grid.hpp"
#include "particlizer/representation.hpp"

namespace hpmseis::particles {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<long, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<K, Tds>;

constexpr double kRemoveBelow = 0.7;  // lattice particles closer than this x h to the surface go
constexpr double kBand = 3.0;         // volumes from Voronoi cells within this x h of the boundary
constexpr double kMinVolume = 0.1;    // cells below this x h^2 are slivers: their particle goes
constexpr int kSliverRounds = 5;      // rounds of sliver removal (each recomputes the cells)

double ring_area_in_cell(const geometry::Ring& ring, const std::vector<Vec2>& cell) {
  // Only the part of the ring near the cell matters: start from the ring clipped to the cell's
  // bounding box, then to each edge of the cell.
  double x0 = cell[0].x, x1 = x0, y0 = cell[0].y, y1 = y0;
  for (const Vec2& v : cell) {
    x0 = std::min(x0, v.x);
    x1 = std::max(x1, v.x);
    y0 = std::min(y0, v.y);
    y1 = std::max(y1, v.y);
  }
  std::vector<Vec2> poly(ring.begin(), ring.end());
  if (geometry::signed_area(poly) < 0) std::reverse(poly.begin(), poly.end());
  poly = clip_half_plane(poly, {x0, y0}, {x1, y0});
  poly = clip_half_plane(poly, {x1, y0}, {x1, y1});
  poly = clip_half_plane(poly, {x1, y1}, {x0, y1});
  poly = clip_half_plane(poly, {x0, y1}, {x0, y0});
  for (std::size_t k = 0; k < cell.size() && !poly.empty(); ++k)
    poly = clip_half_plane(poly, cell[k], cell[(k + 1) % cell.size()]);
  return poly.size() < 3 ? 0.0 : std::fabs(geometry::signed_area(poly));
}

/// Particles along every chain of consecutive free segments, at equal arc-length spacing ~h,
/// both chain ends included.
void place_surface_particles(const geometry::Domain& d, const LatticeSpec& spec, ParticleSet& ps,
                             FillReport& rep) {
  const double h = spec.spacing;
  std::size_t offset = 0;
  for (std::size_t r = 0; r <= d.holes.size(); ++r) {
    const geometry::Ring& ring = r == 0 ? d.outer : d.holes[r - 1];
    const std::size_t n = ring.size();
    auto seg = [&](std::size_t k) -> const geometry::BoundarySegment& {
      return d.boundary[offset + (k % n)];
    };
    auto is_free = [&](std::size_t k) { return seg(k).kind == geometry::BoundaryKind::free; };
    // Start chains after a non-free edge; a ring that is free all round is one closed chain.
    std::size_t start = n;
    for (std::size_t k = 0; k < n; ++k)
      if (!is_free(k) && is_free(k + 1)) {
        start = k + 1;
        break;
      }
    const bool closed = start == n;
    if (closed && !is_free(0)) {
      offset += n;
      continue;  // no free edge on this ring
    }
    if (closed) start = 0;
    std::size_t k = start;
    std::size_t visited = 0;
    while (visited < n) {
      if (!is_free(k)) {
        ++k;
        ++visited;
        continue;
      }
      // Collect the chain k, k+1, ... while free.
      std::vector<std::size_t> chain;
      while (visited < n && is_free(k)) {
        chain.push_back(k % n);
        ++k;
        ++visited;
      }
      double length = 0.0;
      for (std::size_t e : chain) length += norm(seg(e).b - seg(e).a);
      const std::size_t m = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(length / h)));
      const std::size_t last = closed && chain.size() == n ? m - 1 : m;
      std::size_t e = 0;
      double e_start = 0.0;  // arc length at the start of chain[e]
      for (std::size_t q = 0; q <= last; ++q) {
        const double s = length * static_cast<double>(q) / static_cast<double>(m);
        while (e + 1 < chain.size() && e_start + norm(seg(chain[e]).b - seg(chain[e]).a) < s) {
          e_start += norm(seg(chain[e]).b - seg(chain[e]).a);
          ++e;
        }
        const geometry::BoundarySegment& sg = seg(chain[e]);
        const double len = norm(sg.b - sg.a);
        const double t = std::clamp((s - e_start) / len, 0.0, 1.0);
        const Vec2 p = sg.a + t * (sg.b - sg.a);
        Vec2 nrm = (1.0 / len) * Vec2{sg.b.y - sg.a.y, -(sg.b.x - sg.a.x)};
        // At a vertex between two free edges, the mean of both normals.
        if (t == 1.0 && e + 1 < chain.size()) {
          const geometry::BoundarySegment& s2 = seg(chain[e + 1]);
          const double l2 = norm(s2.b - s2.a);
          const Vec2 n2 = (1.0 / l2) * Vec2{s2.b.y - s2.a.y, -(s2.b.x - s2.a.x)};
          nrm = (1.0 / norm(nrm + n2)) * (nrm + n2);
        }
        std::uint8_t flags = kFreeSurface | kOnSurface;
        if ((q == 0 || q == m) && !closed) flags |= kAbsorbingEdge;  // a chain end meets another kind
        ps.add(p, spec.spacing * spec.spacing, material_of(d, spec, p), flags);
        ps.surface_distance.back() = 0.0;
        ps.normal_x.back() = nrm.x;
        ps.normal_y.back() = nrm.y;
        ++rep.n_surface_particles;
      }
    }
    offset += n;
  }
}

/// Voronoi volumes (clipped to the domain) of the particles within kBand h of the boundary;
/// the others keep their exact square cells h^2. Cells that do not reach the boundary need no
/// clipping; the others are clipped against the boundary near them only (LocalBoundary).
void voronoi_volumes(const geometry::Domain& d, ParticleSet& ps) {
  const double h = ps.spacing;
  std::vector<double> near(ps.size(), std::numeric_limits<double>::infinity());
  for (auto kind : {geometry::BoundaryKind::free, geometry::BoundaryKind::absorbing}) {
    const std::vector<double> dk = boundary_distance(ps, d, kind, (kBand + 2.0) * h);
    for (std::size_t i = 0; i < ps.size(); ++i) near[i] = std::min(near[i], dk[i]);
  }
  std::vector<std::pair<K::Point_2, long>> sites;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (near[i] <= (kBand + 2.0) * h || (ps.flags[i] & kOnSurface))
      sites.push_back({K::Point_2(ps.x[i], ps.y[i]), static_cast<long>(i)});
  // Ghost sites bound every cell. They sit a domain diagonal away from the bounding box, so no
  // point of the domain is nearer to a ghost than to a particle, however thin a feature is.
  const double diag = std::hypot(d.xmax - d.xmin, d.ymax - d.ymin);
  const double m = std::max(4.0 * h, diag), gx0 = d.xmin - m, gx1 = d.xmax + m;
  const double gy0 = d.ymin - m, gy1 = d.ymax + m;
  for (int k = 0; k <= 16; ++k) {
    const double t = k / 16.0;
    sites.push_back({K::Point_2(gx0 + t * (gx1 - gx0), gy0), -1});
    sites.push_back({K::Point_2(gx0 + t * (gx1 - gx0), gy1), -1});
    if (k > 0 && k < 16) {
      sites.push_back({K::Point_2(gx0, gy0 + t * (gy1 - gy0)), -1});
      sites.push_back({K::Point_2(gx1, gy0 + t * (gy1 - gy0)), -1});
    }
  }
  Delaunay dt;
  dt.insert(sites.begin(), sites.end());
  LocalBoundary local(d, 8.0 * h, 4.0 * h);
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    const long i = v->info();
    if (i < 0 || near[static_cast<std::size_t>(i)] > kBand * h) continue;
    std::vector<Vec2> cell;
    auto f = dt.incident_faces(v), done = f;
    double radius = 0.0;
    const Vec2 site{v->point().x(), v->point().y()};
    do {
      if (dt.is_infinite(f))
        throw InputError("conforming surface: a Voronoi cell is unbounded (internal error)");
      const K::Point_2 c = dt.circumcenter(f);
      cell.push_back({c.x(), c.y()});
      radius = std::max(radius, norm(cell.back() - site));
    } while (++f != done);
    // Co-circular sites give repeated (or nearly repeated) Voronoi vertices; an edge of length
    // ~1e-15 has a random direction and would clip everything away, so merge them.
    std::vector<Vec2> clean;
    for (const Vec2& c : cell)
      if (clean.empty() || norm(c - clean.back()) > 1e-9 * std::max(h, radius)) clean.push_back(c);
    while (clean.size() > 1 && norm(clean.front() - clean.back()) <= 1e-9 * std::max(h, radius))
      clean.pop_back();
    const auto ii = static_cast<std::size_t>(i);
    ps.volume[ii] = near[ii] > radius ? geometry::signed_area(clean) : local.clipped(clean, site);
    // Ground farther than kRepresentedRadius h from the site is farther than that from every
    // particle (the site is the nearest): no particle represents it (the fill reports it as
    // lost), and the cell of a particle next to a thin feature does not take it. The cell is
    // cut by the 16-gon around that circle; the cut cell's area is used only where it differs
    // (a cell that holds no such ground keeps its area to the last bit).
    if (radius > kRepresentedRadius * h) {
      const double rc = kRepresentedRadius * h / std::cos(M_PI / 16.0);
      std::vector<Vec2> cut = clean;
      for (int k = 0; k < 16 && cut.size() >= 3; ++k) {
        const double a0 = 2.0 * M_PI * k / 16.0, a1 = 2.0 * M_PI * (k + 1) / 16.0;
        cut = clip_half_plane(cut, site + rc * Vec2{std::cos(a0), std::sin(a0)},
                              site + rc * Vec2{std::cos(a1), std::sin(a1)});
      }
      const double cut_area = cut.size() < 3    ? 0.0
                              : near[ii] > rc ? geometry::signed_area(cut)
                                              : local.clipped(cut, site);
      if (ps.volume[ii] - cut_area > 1e-9 * h * h) ps.volume[ii] = cut_area;
    }
  }
}

}  // namespace

std::vector<Vec2> clip_half_plane(const std::vector<Vec2>& subject, Vec2 a, Vec2 b) {
  std::vector<Vec2> out;
  if (subject.empty()) return out;
  const Vec2 d = b - a;
  auto side = [&](Vec2 p) { return d.x * (p.y - a.y) - d.y * (p.x - a.x); };  // > 0: inside
  Vec2 prev = subject.back();
  double sp = side(prev);
  for (const Vec2& cur : subject) {
    const double sc = side(cur);
    if (sc >= 0) {
      if (sp < 0) out.push_back(prev + (sp / (sp - sc)) * (cur - prev));
      out.push_back(cur);
    } else if (sp >= 0) {
      out.push_back(prev + (sp / (sp - sc)) * (cur - prev));
    }
    prev = cur;
    sp = sc;
  }
  return out;
}


double LocalBoundary::clipped(const std::vector<Vec2>& cell, Vec2 site) {
  const auto key = std::make_pair(static_cast<long>(std::floor((site.x - d_.xmin) / block_)),
                                  static_cast<long>(std::floor((site.y - d_.ymin) / block_)));
  auto it = windows_.find(key);
  if (it == windows_.end()) it = windows_.emplace(key, make_window(key)).first;
  auto area_in = [&](std::vector<Vec2> poly) {
    for (std::size_t k = 0; k < cell.size() && poly.size() >= 3; ++k)
      poly = clip_half_plane(poly, cell[k], cell[(k + 1) % cell.size()]);
    return poly.size() < 3 ? 0.0 : std::fabs(geometry::signed_area(poly));
  };
  double a = area_in(it->second.front());
  for (std::size_t k = 1; k < it->second.size(); ++k) a -= area_in(it->second[k]);
  return a;
}

std::vector<std::vector<Vec2>> LocalBoundary::make_window(std::pair<long, long> key) const {
  const double x0 = d_.xmin + static_cast<double>(key.first) * block_ - margin_;
  const double y0 = d_.ymin + static_cast<double>(key.second) * block_ - margin_;
  const double x1 = x0 + block_ + 2.0 * margin_, y1 = y0 + block_ + 2.0 * margin_;
  auto clip_box = [&](const geometry::Ring& ring) {
    std::vector<Vec2> poly(ring.begin(), ring.end());
    if (geometry::signed_area(poly) < 0) std::reverse(poly.begin(), poly.end());
    poly = clip_half_plane(poly, {x0, y0}, {x1, y0});
    poly = clip_half_plane(poly, {x1, y0}, {x1, y1});
    poly = clip_half_plane(poly, {x1, y1}, {x0, y1});
    poly = clip_half_plane(poly, {x0, y1}, {x0, y0});
    return poly;
  };
  std::vector<std::vector<Vec2>> out = {clip_box(d_.outer)};
  for (const auto& hole : d_.holes) out.push_back(clip_box(hole));
  return out;
}

int material_of(const geometry::Domain& d, const LatticeSpec& spec, Vec2 p) {
  const std::string m = d.material_at(p);
  if (m.empty()) return spec.material;
  for (std::size_t k = 0; k < spec.material_names.size(); ++k)
    if (spec.material_names[k] == m) return static_cast<int>(k);
  return spec.material;  // unknown names were refused by the lattice fill already
}

double clipped_area(const std::vector<Vec2>& cell, const geometry::Domain& domain) {
  double a = ring_area_in_cell(domain.outer, cell);
  for (const auto& hole : domain.holes) a -= ring_area_in_cell(hole, cell);
  return a;
}

void neighbourhood_quality(const ParticleSet& ps, double radius, WeightFunction weight,
                           std::vector<int>& count, std::vector<double>& cond) {
  const std::size_t n = ps.size();
  count.assign(n, 0);
  cond.assign(n, 1.0);
  if (n == 0) return;
  const Grid grid(ps, radius);
  const double r2 = radius * radius * (1.0 - 1e-9);
  for (std::size_t i = 0; i < n; ++i) {
    double axx = 0, axy = 0, ayy = 0;
    grid.around(ps.x[i], ps.y[i], radius, [&](std::size_t j) {
      if (j == i) return;
      const double rx = ps.x[j] - ps.x[i], ry = ps.y[j] - ps.y[i];
      const double d2 = rx * rx + ry * ry;
      if (!(d2 < r2) || d2 == 0.0) return;
      const double w = hpmseis::weight(weight, std::sqrt(d2), radius);
      axx += w * rx * rx;
      axy += w * rx * ry;
      ayy += w * ry * ry;
      ++count[i];
    });
    cond[i] = count[i] < 3 ? INFINITY : condition_number_2x2(axx, axy, ayy);
  }
}

void make_conforming(const geometry::Domain& d, const LatticeSpec& spec, ParticleSet& ps,
                     FillReport& rep) {
  const double h = spec.spacing;
  // 1. Lattice particles too close to the free surface make room for surface particles.
  std::vector<char> keep(ps.size(), 1);
  for (std::size_t i = 0; i < ps.size(); ++i)
    if ((ps.flags[i] & kFreeSurface) && ps.surface_distance[i] < kRemoveBelow * h) {
      keep[i] = 0;
      ++rep.n_removed;
    }
  ps.filter(keep);
  // 2. Particles on the free surface.
  place_surface_particles(d, spec, ps, rep);
  // 3. Volumes, and repairs until none is needed: particles whose cell is a sliver, or whose
  // A_i is singular or ill-conditioned (a whole one-particle-wide cascade at once), are
  // removed and the volumes recomputed. After kSliverRounds slivers are kept (their particles
  // are sound, only small), so the loop ends.
  const std::size_t unsupported_before = rep.n_unsupported;
  for (int round = 0;; ++round) {
    voronoi_volumes(d, ps);
    std::vector<char> sliver(ps.size(), 0);
    if (round < kSliverRounds)
      for (std::size_t i = 0; i < ps.size(); ++i) sliver[i] = ps.volume[i] < kMinVolume * h * h;
    std::size_t removed = remove_unsupported(spec, sliver, ps, rep);
    // Slivers cut off from the rest go too (reported: their ground is lost); the cells of
    // the others are recomputed without them.
    removed += remove_detached(spec, ps, rep);
    if (removed == 0) break;
    rep.n_repaired += removed;
  }
  // These removals are part of building the conforming surface (the Voronoi cells of the
  // others take their ground), not losses to report.
  rep.n_unsupported = unsupported_before;
  rep.unsupported_at.resize(std::min(rep.unsupported_at.size(), unsupported_before));
}

}  // namespace hpmseis::particles
