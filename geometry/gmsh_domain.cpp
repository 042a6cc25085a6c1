#include "geometry/gmsh_domain.hpp"

#include <gmsh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include "core/error.hpp"
#include "core/format.hpp"
#include "geometry/gmsh_session.hpp"
#include "geometry/validate.hpp"

namespace hpmseis::geometry {
namespace {

Vec2 point_of(int tag) {
  std::vector<double> xyz;
  gmsh::model::getValue(0, tag, {}, xyz);
  return {xyz[0], xyz[1]};
}

/// The curve as a polyline from its start to its end point.
std::vector<Vec2> curve_polyline(const std::string& file, int tag, double spacing) {
  std::string type;
  gmsh::model::getType(1, tag, type);
  gmsh::vectorpair ends;
  gmsh::model::getBoundary({{1, tag}}, ends, false, true, false);
  if (ends.size() != 2)
    throw InputError(strprintf("%s: curve %d has %zu end points; closed curves (circles without "
                               "points on them, ...) must be split into at least two curves",
                               file.c_str(), tag, ends.size()));
  const Vec2 a = point_of(std::abs(ends[0].second)), b = point_of(std::abs(ends[1].second));
  if (type == "Line") return {a, b};
  // Meshed curves (.msh): chain the line elements from a to b.
  std::vector<int> etypes;
  std::vector<std::vector<std::size_t>> etags, enodes;
  gmsh::model::mesh::getElements(etypes, etags, enodes, 1, tag);
  if (!etypes.empty() && !enodes.empty() && !enodes[0].empty()) {
    std::vector<std::size_t> ntags;
    std::vector<double> coord, par;
    gmsh::model::mesh::getNodes(ntags, coord, par, 1, tag, true, false);
    std::map<std::size_t, Vec2> where;
    for (std::size_t k = 0; k < ntags.size(); ++k) where[ntags[k]] = {coord[3 * k], coord[3 * k + 1]};
    std::map<std::size_t, std::vector<std::size_t>> next;
    const std::vector<std::size_t>& n = enodes[0];
    const std::size_t per = n.size() / etags[0].size();  // nodes per element (2 for lines)
    for (std::size_t e = 0; e + per <= n.size(); e += per) {
      next[n[e]].push_back(n[e + 1]);
      next[n[e + 1]].push_back(n[e]);
    }
    // Start at the node nearest to a, walk to the end.
    std::size_t start = n[0];
    double best = INFINITY;
    for (const auto& [t, p] : where)
      if (next.count(t) && norm(p - a) < best) {
        best = norm(p - a);
        start = t;
      }
    std::vector<Vec2> line;
    std::set<std::size_t> seen;
    std::size_t cur = start;
    while (true) {
      line.push_back(where.at(cur));
      seen.insert(cur);
      std::size_t nxt = 0;
      bool found = false;
      for (std::size_t c : next[cur])
        if (!seen.count(c)) {
          nxt = c;
          found = true;
          break;
        }
      if (!found) break;
      cur = nxt;
    }
    const bool closed = norm(a - b) == 0.0;
    if (closed) {
      line.push_back(a);  // the walk ends one element before its start
    } else if (norm(line.back() - b) > 1e-9 * (1.0 + norm(b))) {
      throw InputError(strprintf("%s: the line elements of curve %d do not lead from its start "
                                 "to its end point",
                                 file.c_str(), tag));
    }
    line.front() = a;
    line.back() = b;
    return line;
  }
  if (type.rfind("Discrete", 0) == 0)
    throw InputError(strprintf(
        "%s: curve %d has no mesh elements (gmsh saves only the elements of physical groups): "
        "save the mesh with all elements (gmsh -save_all, or Mesh.SaveAll = 1) or put the curve "
        "in a physical group",
        file.c_str(), tag));
  // Geometric curves (splines, arcs): sample the parametrisation, vertices <= h/4 apart.
  std::vector<double> lo, hi;
  gmsh::model::getParametrizationBounds(1, tag, lo, hi);
  auto at = [&](double u) {
    std::vector<double> xyz;
    gmsh::model::getValue(1, tag, {u}, xyz);
    return Vec2{xyz[0], xyz[1]};
  };
  double length = 0.0;
  Vec2 prev = at(lo[0]);
  for (int k = 1; k <= 64; ++k) {
    const Vec2 p = at(lo[0] + (hi[0] - lo[0]) * k / 64.0);
    length += norm(p - prev);
    prev = p;
  }
  const int n = std::max(8, static_cast<int>(std::ceil(length / (0.25 * spacing))));
  if (n > 1000000)
    throw InputError(strprintf("%s: curve %d is %s m long; at spacing %s m it would need %d "
                               "vertices", file.c_str(), tag, num(length).c_str(),
                               num(spacing).c_str(), n));
  std::vector<Vec2> line;
  for (int k = 0; k <= n; ++k) line.push_back(at(lo[0] + (hi[0] - lo[0]) * k / n));
  line.front() = a;
  line.back() = b;
  return line;
}

/// Chains oriented pieces (each a polyline) into closed rings; piece ids are kept per vertex.
struct Piece {
  std::vector<Vec2> line;  // oriented: the region lies on its left
  int curve;               // gmsh curve tag
};

std::vector<std::vector<const Piece*>> chain(const std::string& file, const std::vector<Piece>& pieces,
                                             const std::string& what) {
  std::vector<std::vector<const Piece*>> rings;
  std::vector<char> used(pieces.size(), 0);
  double scale = 0.0;
  for (const Piece& p : pieces)
    for (const Vec2& v : p.line) scale = std::max({scale, std::fabs(v.x), std::fabs(v.y)});
  const double tol = 1e-9 * std::max(scale, 1.0);
  for (std::size_t s = 0; s < pieces.size(); ++s) {
    if (used[s]) continue;
    std::vector<const Piece*> ring = {&pieces[s]};
    used[s] = 1;
    while (norm(ring.back()->line.back() - ring.front()->line.front()) > tol) {
      bool found = false;
      for (std::size_t k = 0; k < pieces.size() && !found; ++k)
        if (!used[k] && norm(pieces[k].line.front() - ring.back()->line.back()) <= tol) {
          ring.push_back(&pieces[k]);
          used[k] = 1;
          found = true;
        }
      if (!found)
        throw InputError(strprintf("%s: the boundary of %s is not closed at curve %d (its end "
                                   "(%s, %s) starts no other curve)",
                                   file.c_str(), what.c_str(), ring.back()->curve,
                                   num(ring.back()->line.back().x).c_str(),
                                   num(ring.back()->line.back().y).c_str()));
    }
    rings.push_back(ring);
  }
  return rings;
}

Ring ring_of(const std::vector<const Piece*>& pieces) {
  Ring r;
  for (const Piece* p : pieces)
    for (std::size_t k = 0; k + 1 < p->line.size(); ++k) r.push_back(p->line[k]);
  return r;
}

/// The curve of edge k of ring_of(pieces).
int curve_of_edge(const std::vector<const Piece*>& pieces, std::size_t k) {
  for (const Piece* p : pieces) {
    const std::size_t n = p->line.size() - 1;  // edges of this piece in the ring
    if (k < n) return p->curve;
    k -= n;
  }
  return pieces.back()->curve;
}

/// MSH files before format 4 have no entity topology: refuse them with a way out.
void check_msh_version(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("$MeshFormat", 0) != 0) continue;
    double version = 0.0;
    in >> version;
    if (version < 4.0)
      throw InputError(strprintf("%s: MSH format %g has no geometric entities; re-save the mesh "
                                 "as MSH 4.1 with all elements: gmsh -save_all -format msh41",
                                 file.c_str(), version));
    return;
  }
}

}  // namespace

Domain read_gmsh_domain(const std::string& file, const std::vector<std::string>& materials,
                        double spacing) {
  const std::string ext = std::filesystem::path(file).extension().string();
  if (ext == ".geo") {
    check_geo_script(file);
    probe_geo_script(file);
  } else if (ext == ".msh")
    check_msh_version(file);
  else
    throw InputError(file + ": a gmsh model must be a .geo or .msh file");
  GmshSession session;
  // gmsh 4.8 throws from inside its .geo parser on the first error, which skips the parser's
  // clean-up: the next script read in this process then fails with a bogus syntax error
  // (found by replaying the fuzz corpus). Without the throw the parser finishes the file and
  // the error is in the log.
  gmsh::option::setNumber("General.AbortOnError", 0);
  gmsh::logger::start();
  try {
    gmsh::open(file);
  } catch (const std::string& e) {
    throw InputError(file + ": gmsh cannot read it: " + e);
  } catch (const std::exception& e) {
    throw InputError(file + ": gmsh cannot read it: " + e.what());
  }
  gmsh::option::setNumber("General.AbortOnError", 2);
  std::vector<std::string> log;
  gmsh::logger::get(log);
  gmsh::logger::stop();
  for (const std::string& m : log)  // the first error says most ("Error loading" comes last)
    if (m.rfind("Error: ", 0) == 0) throw InputError(file + ": gmsh cannot read it: " + m.substr(7));
  std::string last;
  gmsh::logger::getLastError(last);
  gmsh::vectorpair surfaces;
  gmsh::model::getEntities(surfaces, 2);
  if (surfaces.empty())
    throw InputError(file + ": the model has no surfaces" + (last.empty() ? "" : " (gmsh: " + last + ")") +
                     "; a 2D model needs Plane Surfaces (or a 2D mesh) inside its curves");
  gmsh::vectorpair volumes;
  gmsh::model::getEntities(volumes, 3);
  if (!volumes.empty()) throw InputError(file + ": the model has volumes; hpmseis reads 2D models");
  {
    // A 2D model lies in the plane z = 0.
    gmsh::vectorpair points;
    gmsh::model::getEntities(points, 0);
    double scale = 1.0;
    std::vector<std::array<double, 3>> xyz;
    for (const auto& [dim, tag] : points) {
      (void)dim;
      std::vector<double> c;
      gmsh::model::getValue(0, tag, {}, c);
      xyz.push_back({c[0], c[1], c[2]});
      scale = std::max({scale, std::fabs(c[0]), std::fabs(c[1])});
    }
    for (std::size_t k = 0; k < points.size(); ++k)
      if (std::fabs(xyz[k][2]) > 1e-9 * scale)
        throw InputError(strprintf("%s: point %d has z = %s; a 2D model must lie in the plane "
                                   "z = 0 (x right, y up)",
                                   file.c_str(), points[k].second, num(xyz[k][2]).c_str()));
  }

  try {
    // Physical groups: curve kinds and surface materials.
    std::map<int, BoundaryKind> curve_kind;
    std::map<int, std::string> surface_material;
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups, -1);
    for (const auto& [dim, gtag] : groups) {
      std::string name;
      gmsh::model::getPhysicalName(dim, gtag, name);
      std::vector<int> tags;
      gmsh::model::getEntitiesForPhysicalGroup(dim, gtag, tags);
      if (dim == 1) {
        BoundaryKind k;
        if (name == "free_surface")
          k = BoundaryKind::free;
        else if (name == "absorbing")
          k = BoundaryKind::absorbing;
        else
          throw InputError(strprintf("%s: physical curve group %d is named '%s'; name boundary "
                                     "curve groups \"free_surface\" or \"absorbing\"",
                                     file.c_str(), gtag, name.c_str()));
        for (int c : tags) {
          if (curve_kind.count(c) && curve_kind[c] != k)
            throw InputError(strprintf("%s: curve %d is both free_surface and absorbing",
                                       file.c_str(), c));
          curve_kind[c] = k;
        }
      } else if (dim == 2) {
        if (std::find(materials.begin(), materials.end(), name) == materials.end()) {
          std::string known;
          for (const auto& m : materials) known += (known.empty() ? "" : ", ") + m;
          throw InputError(strprintf("%s: physical surface group %d is named '%s', which is not "
                                     "a scene material (%s); name each physical surface after the "
                                     "[[material]] that fills it",
                                     file.c_str(), gtag, name.c_str(), known.c_str()));
        }
        for (int s : tags) {
          if (surface_material.count(s) && surface_material[s] != name)
            throw InputError(strprintf("%s: surface %d is in two material groups ('%s' and '%s')",
                                       file.c_str(), s, surface_material[s].c_str(), name.c_str()));
          surface_material[s] = name;
        }
      }
    }

    // Region rings from each surface's oriented boundary curves.
    std::map<int, std::vector<Vec2>> curves;  // tag -> polyline start..end
    std::map<int, int> curve_use;             // how many surfaces a curve bounds
    std::map<int, Piece> boundary_piece;      // oriented with its only surface on the left
    Domain d;
    d.type = "gmsh";
    for (const auto& [dim, s] : surfaces) {
      (void)dim;
      if (!surface_material.count(s))
        throw InputError(strprintf("%s: surface %d is in no physical surface group; add it to "
                                   "the group of its material, e.g. Physical Surface(\"%s\") = "
                                   "{%d};",
                                   file.c_str(), s, materials.empty() ? "rock" : materials[0].c_str(), s));
      gmsh::vectorpair bnd;
      gmsh::model::getBoundary({{2, s}}, bnd, false, true, false);
      std::vector<Piece> pieces;
      for (const auto& [cd, signed_tag] : bnd) {
        (void)cd;
        const int c = std::abs(signed_tag);
        if (!curves.count(c)) curves[c] = curve_polyline(file, c, spacing);
        Piece p{curves[c], c};
        if (signed_tag < 0) std::reverse(p.line.begin(), p.line.end());
        pieces.push_back(p);
        ++curve_use[c];
        boundary_piece[c] = p;
      }
      const auto loops = chain(file, pieces, strprintf("surface %d", s));
      Region reg;
      reg.material = surface_material[s];
      reg.origin = strprintf("%s: surface %d", file.c_str(), s);
      std::vector<Ring> rings;
      for (const auto& l : loops) {
        rings.push_back(ring_of(l));
        // gmsh accepts a crossing curve loop; caught here, it would confuse the orientation
        // of the domain boundary below into "not closed" (a bow tie of the fuzz seed corpus).
        std::size_t e1 = 0, e2 = 0;
        if (rings.back().size() >= 3 && find_crossing(rings.back(), e1, e2)) {
          const int c1 = curve_of_edge(l, e1), c2 = curve_of_edge(l, e2);
          const std::string which = c1 == c2 ? strprintf("curve %d crosses itself", c1)
                                             : strprintf("curve %d crosses curve %d", c1, c2);
          throw InputError(strprintf("%s: the boundary of surface %d crosses itself (%s); a "
                                     "surface must be a simple polygon: fix its curve loop",
                                     file.c_str(), s, which.c_str()));
        }
      }
      std::size_t outer = 0;
      for (std::size_t k = 1; k < rings.size(); ++k)
        if (std::fabs(signed_area(rings[k])) > std::fabs(signed_area(rings[outer]))) outer = k;
      for (std::size_t k = 0; k < rings.size(); ++k) {
        Ring r = rings[k];
        const bool ccw = signed_area(r) > 0;
        if ((k == outer) != ccw) std::reverse(r.begin(), r.end());
        if (k == outer)
          reg.outer = r;
        else
          reg.holes.push_back(r);
      }
      d.regions.push_back(reg);
    }

    // The domain boundary: curves that bound exactly one surface, kept with that surface on
    // their left. (The orientation above follows gmsh's curve loops; make each region's outer
    // loop counter-clockwise first so "left" means "inside".)
    std::vector<Piece> outer_pieces;
    for (const auto& [c, uses] : curve_use) {
      if (uses == 1) {
        if (!curve_kind.count(c))
          throw InputError(strprintf("%s: curve %d lies on the domain boundary but is in neither "
                                     "physical curve group; add it to Physical Curve(\"free_surface\") "
                                     "or Physical Curve(\"absorbing\")",
                                     file.c_str(), c));
        outer_pieces.push_back(boundary_piece[c]);
      } else if (curve_kind.count(c)) {
        throw InputError(strprintf("%s: curve %d separates two surfaces, so it cannot be a %s "
                                   "boundary; remove it from that physical curve group",
                                   file.c_str(), c, kind_name(curve_kind[c])));
      }
    }
    for (const auto& [c, k] : curve_kind)
      if (!curve_use.count(c))
        throw InputError(strprintf("%s: curve %d is in physical group \"%s\" but bounds no "
                                   "surface", file.c_str(), c, k == BoundaryKind::free ? "free_surface" : "absorbing"));
    // Orient each piece with its surface on the left: compare with that region's outer ring
    // orientation is not enough for holes, so test the side of a point just left of the piece.
    for (Piece& p : outer_pieces) {
      const Vec2 a = p.line[0], b = p.line[1];
      const Vec2 mid = 0.5 * (a + b);
      const Vec2 left = mid + 1e-6 * Vec2{-(b.y - a.y), b.x - a.x};
      bool inside = false;
      for (const Region& r : d.regions) {
        Domain probe;
        probe.outer = r.outer;
        probe.holes = r.holes;
        if (probe.contains(left)) inside = true;
      }
      if (!inside) std::reverse(p.line.begin(), p.line.end());
    }
    const auto rings = chain(file, outer_pieces, "the domain");
    std::vector<std::vector<const Piece*>> outer_rings, hole_rings;
    for (const auto& r : rings) (signed_area(ring_of(r)) > 0 ? outer_rings : hole_rings).push_back(r);
    if (outer_rings.size() != 1)
      throw InputError(strprintf("%s: the model's surfaces form %zu separate pieces; hpmseis needs "
                                 "one connected domain", file.c_str(), outer_rings.size()));
    d.outer = ring_of(outer_rings[0]);
    for (const auto& h : hole_rings) d.holes.push_back(ring_of(h));
    d.boundary.clear();
    auto add_segments = [&](const std::vector<const Piece*>& ring) {
      for (const Piece* p : ring)
        for (std::size_t k = 0; k + 1 < p->line.size(); ++k) {
          BoundarySegment s;
          s.a = p->line[k];
          s.b = p->line[k + 1];
          s.kind = curve_kind[p->curve];
          s.name = s.kind == BoundaryKind::free ? "free_surface" : "absorbing";
          s.origin = strprintf("%s: curve %d", file.c_str(), p->curve);
          d.boundary.push_back(s);
        }
    };
    add_segments(outer_rings[0]);
    for (const auto& h : hole_rings) add_segments(h);
    d.update_bounds();
    d.description = strprintf("gmsh model %s: %zu surface(s), %zu boundary curve(s)",
                              file.c_str(), surfaces.size(), outer_pieces.size());
    validate(d);
    return d;
  } catch (const std::string& e) {
    throw InputError(file + ": gmsh: " + e);
  }
}

}  // namespace hpmseis::geometry
