#include "particlizer/representation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <unordered_map>

#include "core/error.hpp"
#include "core/format.hpp"
#include "particlizer/conforming.hpp"
#include "particlizer/particle_grid.hpp"

namespace hpmseis::particles {
namespace {

/// Positions of removed particles kept for the report.
constexpr std::size_t kKeepPositions = 5;
/// Sub-cells per lattice cell side for the lost-ground measure (and parts per sub-cell side
/// where a 1.5 h circle crosses it): the measure is resolved to h / 64.
constexpr int kSub = 8;

/// Even-odd point-in-ring test (a point on the ring may count either way).
bool inside_ring(const geometry::Ring& r, Vec2 p) {
  bool in = false;
  for (std::size_t k = 0, j = r.size() - 1; k < r.size(); j = k++) {
    const Vec2 a = r[k], b = r[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x))
      in = !in;
  }
  return in;
}

/// y of a polyline with increasing x at x, if x lies within its range.
bool line_height(const std::vector<Vec2>& line, double x, double& y) {
  if (line.size() < 2 || x < line.front().x || x > line.back().x) return false;
  auto it = std::lower_bound(line.begin(), line.end(), x,
                             [](const Vec2& v, double xx) { return v.x < xx; });
  if (it == line.begin()) ++it;
  const Vec2 b = *it, a = *(it - 1);
  y = a.y + (x - a.x) / (b.x - a.x) * (b.y - a.y);
  return true;
}

/// Index of the interface whose layer holds p (the lowest interface above p), or -1 when p
/// lies above all of them (the first material's ground).
long layer_of(const geometry::Domain& d, Vec2 p) {
  long best = -1;
  double best_y = std::numeric_limits<double>::infinity();
  for (std::size_t q = 0; q < d.interfaces.size(); ++q) {
    double y;
    if (line_height(d.interfaces[q].line, p.x, y) && y > p.y && y < best_y) {
      best_y = y;
      best = static_cast<long>(q);
    }
  }
  return best;
}

}  // namespace

std::size_t remove_unsupported(const LatticeSpec& spec, const std::vector<char>& also_bad,
                               ParticleSet& ps, FillReport& rep) {
  const std::size_t n = ps.size();
  if (n == 0) return 0;
  const double h = spec.spacing, re = spec.influence_radius * h;
  const double r2 = re * re * (1.0 - 1e-9);  // as the solver's neighbour search
  const Grid grid(ps, re);
  std::vector<char> alive(n, 1), queued(n, 0);
  auto bad = [&](std::size_t i) {
    if (!also_bad.empty() && also_bad[i]) return true;
    double axx = 0, axy = 0, ayy = 0;
    int count = 0;
    grid.around(ps.x[i], ps.y[i], re, [&](std::size_t j) {
      if (j == i || !alive[j]) return;
      const double rx = ps.x[j] - ps.x[i], ry = ps.y[j] - ps.y[i];
      const double dd = rx * rx + ry * ry;
      if (!(dd < r2) || dd == 0.0) return;
      const double w = hpmseis::weight(spec.weight, std::sqrt(dd), re);
      axx += w * rx * rx;
      axy += w * rx * ry;
      ayy += w * ry * ry;
      ++count;
    });
    return count < 3 || !(condition_number_2x2(axx, axy, ayy) <= spec.max_condition_number);
  };
  // A particle farther than one spacing from the boundary (no flag) has the disk of radius h
  // around it in the ground, so its four lattice neighbours exist (the conforming surface
  // removes at most the ones towards the surface, within 0.7 h of it): its A_i is sound. Only
  // flagged particles (and the neighbours of removed ones) can be bad.
  std::deque<std::size_t> work;
  for (std::size_t i = 0; i < n; ++i)
    if ((ps.flags[i] & (kFreeSurface | kAbsorbingEdge | kOnSurface)) ||
        (!also_bad.empty() && also_bad[i])) {
      work.push_back(i);
      queued[i] = 1;
    }
  std::size_t removed = 0;
  while (!work.empty()) {
    const std::size_t i = work.front();
    work.pop_front();
    queued[i] = 0;
    if (!alive[i] || !bad(i)) continue;
    alive[i] = 0;
    ++removed;
    if (!(!also_bad.empty() && also_bad[i])) {
      ++rep.n_unsupported;
      if (rep.unsupported_at.size() < kKeepPositions) rep.unsupported_at.push_back(ps.position(i));
    }
    grid.around(ps.x[i], ps.y[i], re, [&](std::size_t j) {
      if (alive[j] && !queued[j]) {
        work.push_back(j);
        queued[j] = 1;
      }
    });
  }
  if (removed) ps.filter(alive);
  if (ps.size() == 0)
    throw InputError(strprintf(
        "particles.spacing = %s m: no particle of the domain has the 3 or more neighbours within "
        "the influence radius (%s m) that its moment matrix A_i needs; the domain is thinner "
        "than the spacing everywhere: use a smaller spacing",
        num(h).c_str(), num(re).c_str()));
  return removed;
}

namespace {

/// Labels the pieces of the particle set (particles linked when closer than the influence
/// radius): piece[i] for every particle, and each piece's size.
void label_pieces(const LatticeSpec& spec, const ParticleSet& ps, std::vector<std::int32_t>& piece,
                  std::vector<std::size_t>& size) {
  const std::size_t n = ps.size();
  piece.assign(n, -1);
  size.clear();
  if (n == 0) return;
  const double re = spec.influence_radius * spec.spacing, r2 = re * re * (1.0 - 1e-9);
  const Grid grid(ps, re);
  std::vector<std::size_t> stack;
  for (std::size_t s = 0; s < n; ++s) {
    if (piece[s] >= 0) continue;
    const auto id = static_cast<std::int32_t>(size.size());
    size.push_back(0);
    piece[s] = id;
    stack.push_back(s);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      ++size.back();
      grid.around(ps.x[i], ps.y[i], re, [&](std::size_t j) {
        if (piece[j] >= 0) return;
        const double rx = ps.x[j] - ps.x[i], ry = ps.y[j] - ps.y[i];
        if (!(rx * rx + ry * ry < r2)) return;
        piece[j] = id;
        stack.push_back(j);
      });
    }
  }
}

/// A sufficient test that the particle set is one piece, in O(N) without a radius search for
/// most particles: links to the previous particle in storage order and to the previous one in
/// the same lattice column (the fill stores rows bottom-up, so that is the one below), and all
/// links of the particles near the boundary, each kept when shorter than the influence radius
/// (so every link found is a true one). In the interior every particle has its four lattice
/// neighbours, so a connected fill is found connected; false means "look closer".
bool quickly_connected(const LatticeSpec& spec, const ParticleSet& ps) {
  const std::size_t n = ps.size();
  if (n <= 1) return true;
  const double h = spec.spacing, re = spec.influence_radius * h, r2 = re * re * (1.0 - 1e-9);
  std::vector<std::size_t> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = i;
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::size_t pieces = n;
  auto link = [&](std::size_t i, std::size_t j) {
    const double rx = ps.x[j] - ps.x[i], ry = ps.y[j] - ps.y[i];
    if (!(rx * rx + ry * ry < r2)) return;
    const std::size_t a = find(i), b = find(j);
    if (a != b) {
      parent[a] = b;
      --pieces;
    }
  };
  const auto [xlo, xhi] = std::minmax_element(ps.x.begin(), ps.x.end());
  const double x0 = *xlo;
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> last_in_column(static_cast<std::size_t>((*xhi - x0) / h) + 2, kNone);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) link(i - 1, i);
    std::size_t& last = last_in_column[static_cast<std::size_t>((ps.x[i] - x0) / h + 0.5)];
    if (last != kNone) link(last, i);
    last = i;
  }
  if (pieces == 1) return true;
  const Grid grid(ps, re);
  for (std::size_t i = 0; i < n && pieces > 1; ++i)
    if (ps.flags[i] & (kFreeSurface | kAbsorbingEdge | kOnSurface))
      grid.around(ps.x[i], ps.y[i], re, [&](std::size_t j) { link(i, j); });
  return pieces == 1;
}

}  // namespace

std::size_t remove_detached(const LatticeSpec& spec, ParticleSet& ps, FillReport& rep) {
  if (quickly_connected(spec, ps)) return 0;
  std::vector<std::int32_t> piece;
  std::vector<std::size_t> size;
  label_pieces(spec, ps, piece, size);
  if (size.size() <= 1) return 0;
  const auto largest = static_cast<std::int32_t>(std::max_element(size.begin(), size.end()) - size.begin());
  std::vector<char> has_interior(size.size(), 0);
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (!(ps.flags[i] & (kFreeSurface | kAbsorbingEdge))) has_interior[static_cast<std::size_t>(piece[i])] = 1;
  // A body other than the largest piece: the model falls apart (removing particles never joins
  // pieces again, so this is final). Name the smallest such body: where it is and how big.
  std::size_t bodies = 0, small = size.size();
  for (std::size_t k = 0; k < size.size(); ++k)
    if (static_cast<std::int32_t>(k) == largest || has_interior[k]) {
      ++bodies;
      if (small == size.size() || size[k] < size[small]) small = k;
    }
  if (bodies > 1) {
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (piece[i] == static_cast<std::int32_t>(small)) {
        x0 = std::min(x0, ps.x[i]);
        x1 = std::max(x1, ps.x[i]);
        y0 = std::min(y0, ps.y[i]);
        y1 = std::max(y1, ps.y[i]);
      }
    throw InputError(strprintf(
        "particles.spacing = %s m: the particles fall apart into %zu pieces that no neighbour "
        "(within the influence radius %s m) links: %zu particle(s) at x = %s..%s m, y = %s..%s m "
        "are joined to the rest only through ground thinner than the spacing, and would move "
        "freely; use a smaller spacing or widen the connection",
        num(spec.spacing).c_str(), bodies, num(spec.influence_radius * spec.spacing).c_str(),
        size[small], num(x0).c_str(), num(x1).c_str(), num(y0).c_str(), num(y1).c_str()));
  }
  std::vector<char> keep(ps.size(), 1);
  std::size_t removed = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (piece[i] != largest) {
      keep[i] = 0;
      ++removed;
      if (rep.detached_at.size() < kKeepPositions) rep.detached_at.push_back(ps.position(i));
    }
  rep.n_detached += removed;
  ps.filter(keep);
  return removed;
}

void check_materials_represented(const geometry::Domain& d, const LatticeSpec& spec,
                                 const ParticleSet& ps) {
  const double h = spec.spacing;
  for (const geometry::Region& r : d.regions) {
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (const Vec2& v : r.outer) {
      x0 = std::min(x0, v.x);
      x1 = std::max(x1, v.x);
      y0 = std::min(y0, v.y);
      y1 = std::max(y1, v.y);
    }
    bool found = false;
    for (std::size_t i = 0; i < ps.size() && !found; ++i) {
      const Vec2 p = ps.position(i);
      if (p.x < x0 || p.x > x1 || p.y < y0 || p.y > y1 || !inside_ring(r.outer, p)) continue;
      found = std::none_of(r.holes.begin(), r.holes.end(),
                           [&](const geometry::Ring& hole) { return inside_ring(hole, p); });
    }
    if (!found) {
      double area = std::fabs(geometry::signed_area(r.outer));
      for (const auto& hole : r.holes) area -= std::fabs(geometry::signed_area(hole));
      throw InputError(strprintf(
          "particles.spacing = %s m: the region of material '%s' (%s, %s m^2 at x = %s..%s m, "
          "y = %s..%s m) holds no particle: it is thinner than the spacing everywhere and would "
          "vanish from the model; use a smaller spacing or widen the region",
          num(h).c_str(), r.material.c_str(), r.origin.c_str(), num(area).c_str(),
          num(x0).c_str(), num(x1).c_str(), num(y0).c_str(), num(y1).c_str()));
    }
  }
  if (d.interfaces.empty()) return;
  // Layers: the ground under interface q down to the next interface (q = -1: above them all).
  const std::size_t nq = d.interfaces.size();
  std::vector<std::size_t> held(nq + 1, 0);
  for (std::size_t i = 0; i < ps.size(); ++i)
    ++held[static_cast<std::size_t>(layer_of(d, ps.position(i)) + 1)];
  for (std::size_t k = 0; k <= nq; ++k) {
    if (held[k] > 0) continue;
    const long q = static_cast<long>(k) - 1;
    // The layer's thickness, sampled across the domain: zero means it is empty in the model
    // itself (nothing vanished).
    double thickest = 0.0, at = d.xmin;
    for (double x = d.xmin; x <= d.xmax; x += 0.25 * h) {
      double top;
      if (!d.free_surface_height(x, top)) top = d.ymax;
      if (q >= 0) {
        double yq;
        if (!line_height(d.interfaces[static_cast<std::size_t>(q)].line, x, yq)) continue;
        top = std::min(top, yq);
      }
      double bottom = d.ymin;
      for (std::size_t r = 0; r < nq; ++r) {
        double yr;
        if (static_cast<long>(r) != q && line_height(d.interfaces[r].line, x, yr) && yr < top)
          bottom = std::max(bottom, yr);
      }
      if (top - bottom > thickest) {
        thickest = top - bottom;
        at = x;
      }
    }
    if (!(thickest > 1e-9 * h)) continue;
    const std::string which =
        q >= 0 ? strprintf("the layer of material '%s' under the interface %s",
                           d.interfaces[static_cast<std::size_t>(q)].material.c_str(),
                           d.interfaces[static_cast<std::size_t>(q)].origin.c_str())
               : std::string("the top layer (above every interface: the first material)");
    throw InputError(strprintf(
        "particles.spacing = %s m: %s is at most %s m thick (at x = %s m) and holds no "
        "particle: it would vanish from the model; use a spacing of at most %s m or remove the "
        "layer",
        num(h).c_str(), which.c_str(), num(thickest).c_str(), num(at).c_str(),
        num(thickest / 2.0).c_str()));
  }
}

void measure_lost_ground(const geometry::Domain& d, const LatticeSpec& spec, ParticleSet& ps,
                         FillReport& rep) {
  rep.lost.clear();
  rep.lost_area = 0.0;
  if (ps.size() == 0) return;
  const double h = spec.spacing, radius = kRepresentedRadius * h, sub = h / kSub;
  const Grid grid(ps, 2.0 * h);
  auto nearest = [&](Vec2 p, double within) {
    double best2 = INFINITY;
    grid.around(p.x, p.y, within, [&](std::size_t j) {
      const double dx = ps.x[j] - p.x, dy = ps.y[j] - p.y;
      best2 = std::min(best2, dx * dx + dy * dy);
    });
    return std::sqrt(best2);
  };
  // Lattice cells the boundary passes through, and their neighbours: only there can ground lie
  // farther than 1.5 h from every particle (deeper ground has the particle of its own cell).
  auto cell_key = [](long i, long j) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
           static_cast<std::uint32_t>(j);
  };
  std::vector<std::uint64_t> cells;
  for (const geometry::BoundarySegment& s : d.boundary) {
    const int steps = std::max(1, static_cast<int>(std::ceil(norm(s.b - s.a) / (0.25 * h))));
    for (int k = 0; k <= steps; ++k) {
      const Vec2 p = s.a + (static_cast<double>(k) / steps) * (s.b - s.a);
      const long ci = static_cast<long>(std::floor((p.x - d.xmin) / h));
      const long cj = static_cast<long>(std::floor((p.y - d.ymin) / h));
      for (long dj = -1; dj <= 1; ++dj)
        for (long di = -1; di <= 1; ++di) cells.push_back(cell_key(ci + di, cj + dj));
    }
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  // Lost sub-cells, keyed by their global sub-cell indices.
  std::unordered_map<std::uint64_t, double> lost;
  LocalBoundary local(d, 8.0 * h, 2.0 * h);
  const double cell_half_diagonal = h / std::sqrt(2.0), half_sub_diagonal = sub / std::sqrt(2.0);
  for (const std::uint64_t key : cells) {
    const long ci = static_cast<std::int32_t>(static_cast<std::uint32_t>(key >> 32));
    const long cj = static_cast<std::int32_t>(static_cast<std::uint32_t>(key & 0xffffffffu));
    const Vec2 c{d.xmin + (static_cast<double>(ci) + 0.5) * h, d.ymin + (static_cast<double>(cj) + 0.5) * h};
    // A particle this near the centre is within 1.5 h of the whole cell.
    if (nearest(c, radius - cell_half_diagonal) <= radius - cell_half_diagonal) continue;
    // A cell outside the domain (beside an absorbing side, above the surface) holds no ground.
    const double x0c = d.xmin + static_cast<double>(ci) * h, y0c = d.ymin + static_cast<double>(cj) * h;
    if (!(local.clipped({{x0c, y0c}, {x0c + h, y0c}, {x0c + h, y0c + h}, {x0c, y0c + h}}, c) > 0.0))
      continue;
    for (int sj = 0; sj < kSub; ++sj)
      for (int si = 0; si < kSub; ++si) {
        const double x0 = d.xmin + static_cast<double>(ci) * h + si * sub;
        const double y0 = d.ymin + static_cast<double>(cj) * h + sj * sub;
        const Vec2 q{x0 + 0.5 * sub, y0 + 0.5 * sub};
        const double dq = nearest(q, radius + sub);
        if (dq <= radius - half_sub_diagonal) continue;  // all of it within 1.5 h
        double a = 0.0;
        if (dq > radius + half_sub_diagonal) {
          // All of it farther than 1.5 h.
          a = local.clipped({{x0, y0}, {x0 + sub, y0}, {x0 + sub, y0 + sub}, {x0, y0 + sub}}, q);
        } else {
          // The circle of 1.5 h around a particle crosses it: judge kSub x kSub parts.
          const double fine = sub / kSub;
          for (int fj = 0; fj < kSub; ++fj)
            for (int fi = 0; fi < kSub; ++fi) {
              const double u0 = x0 + fi * fine, v0 = y0 + fj * fine;
              const Vec2 f{u0 + 0.5 * fine, v0 + 0.5 * fine};
              if (nearest(f, radius) <= radius) continue;
              a += local.clipped({{u0, v0}, {u0 + fine, v0}, {u0 + fine, v0 + fine}, {u0, v0 + fine}}, f);
            }
        }
        // (Round-off leaves ~1e-16 h^2 of a sub-cell that only touches the boundary.)
        if (a > 1e-9 * h * h) lost[cell_key(ci * kSub + si, cj * kSub + sj)] = a;
      }
  }
  if (lost.empty()) return;
  // Places: sub-cells joined by an edge or a corner.
  std::unordered_map<std::uint64_t, char> seen;
  std::vector<std::uint64_t> stack;
  std::vector<std::uint64_t> keys;
  keys.reserve(lost.size());
  for (const auto& kv : lost) keys.push_back(kv.first);
  std::sort(keys.begin(), keys.end());  // a fixed order, whatever the hash
  for (std::uint64_t start : keys) {
    if (seen.count(start)) continue;
    LostGround g;
    g.xmin = g.ymin = INFINITY;
    g.xmax = g.ymax = -INFINITY;
    seen[start] = 1;
    stack.push_back(start);
    while (!stack.empty()) {
      const std::uint64_t k = stack.back();
      stack.pop_back();
      const long si = static_cast<std::int32_t>(static_cast<std::uint32_t>(k >> 32));
      const long sj = static_cast<std::int32_t>(static_cast<std::uint32_t>(k & 0xffffffffu));
      g.area += lost[k];
      g.xmin = std::min(g.xmin, d.xmin + static_cast<double>(si) * sub);
      g.xmax = std::max(g.xmax, d.xmin + static_cast<double>(si + 1) * sub);
      g.ymin = std::min(g.ymin, d.ymin + static_cast<double>(sj) * sub);
      g.ymax = std::max(g.ymax, d.ymin + static_cast<double>(sj + 1) * sub);
      for (long dj = -1; dj <= 1; ++dj)
        for (long di = -1; di <= 1; ++di) {
          const std::uint64_t nk = cell_key(si + di, sj + dj);
          if (lost.count(nk) && !seen.count(nk)) {
            seen[nk] = 1;
            stack.push_back(nk);
          }
        }
    }
    // The bounding box of the ground itself, not of the sub-cells around it.
    g.xmin = std::max(g.xmin, d.xmin);
    g.xmax = std::min(g.xmax, d.xmax);
    g.ymin = std::max(g.ymin, d.ymin);
    g.ymax = std::min(g.ymax, d.ymax);
    rep.lost.push_back(g);
    rep.lost_area += g.area;
  }
  std::stable_sort(rep.lost.begin(), rep.lost.end(),
                   [](const LostGround& a, const LostGround& b) { return a.area > b.area; });

  // Fitted mode: a column's top particle has its strip up to the surface as volume; the lost
  // ground in that strip above it is not its own.
  if (spec.surface != SurfaceMode::fitted) return;
  std::unordered_map<long, std::vector<std::size_t>> tops;  // lattice column -> strip particles
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.flags[i] & kStripVolume)
      tops[std::lround((ps.x[i] - d.xmin) / h - 0.5)].push_back(i);
  for (std::uint64_t k : keys) {
    const long si = static_cast<std::int32_t>(static_cast<std::uint32_t>(k >> 32));
    const long sj = static_cast<std::int32_t>(static_cast<std::uint32_t>(k & 0xffffffffu));
    const auto it = tops.find(static_cast<long>(std::floor(static_cast<double>(si) / kSub)));
    if (it == tops.end()) continue;
    const double yq = d.ymin + (static_cast<double>(sj) + 0.5) * sub;
    // The strip particle nearest below the sub-cell owns it (its strip reaches up to ymax + h).
    std::size_t owner = ps.size();
    for (std::size_t i : it->second)
      if (ps.y[i] < yq && (owner == ps.size() || ps.y[i] > ps.y[owner])) owner = i;
    if (owner < ps.size()) ps.volume[owner] -= lost[k];
  }
}

}  // namespace hpmseis::particles
