#include "mesher/quad_mesh.hpp"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <queue>
#include <utility>

#include "core/error.hpp"
#include "core/format.hpp"
#include "geometry/gmsh_session.hpp"

namespace hpmseis::mesher {
namespace {

using geometry::Domain;

/// gmsh needs about 0.4 GB per million quads (measured: 370 MB for a 1000 x 1000 box).
constexpr double kMaxElements = 3e7;

/// Index of a material name in the scene's list; "" (unclaimed ground) is the first material.
std::int32_t material_index(const std::string& name, const std::vector<std::string>& materials,
                            const std::string& origin) {
  if (name.empty()) return 0;
  const auto it = std::find(materials.begin(), materials.end(), name);
  if (it != materials.end()) return static_cast<std::int32_t>(it - materials.begin());
  std::string known;
  for (const auto& m : materials) known += (known.empty() ? "'" : ", '") + m + "'";
  throw InputError(strprintf("%s names material '%s', which is not a scene material (%s); add a "
                             "[[material]] of that name or rename it",
                             origin.c_str(), name.c_str(),
                             known.empty() ? "none given" : known.c_str()));
}

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

/// Signed area of quad k (> 0 counter-clockwise).
double quad_area(const QuadMesh& m, std::size_t k) {
  double a = 0.0;
  for (int c = 0; c < 4; ++c) {
    const auto p = static_cast<std::size_t>(m.quads[4 * k + static_cast<std::size_t>(c)]);
    const auto q = static_cast<std::size_t>(m.quads[4 * k + static_cast<std::size_t>((c + 1) % 4)]);
    a += m.x[p] * m.y[q] - m.x[q] * m.y[p];
  }
  return 0.5 * a;
}

Vec2 node(const QuadMesh& m, std::size_t k, int corner) {
  const auto n = static_cast<std::size_t>(m.quads[4 * k + static_cast<std::size_t>((corner + 4) % 4)]);
  return {m.x[n], m.y[n]};
}

// ---------------------------------------------------------------------------------------------
// Layered domains (box, profile): polylines over x and one transfinite patch per layer.

/// A polyline with strictly increasing x spanning [x0, x1] (bottom, interfaces, top).
struct Horizon {
  std::vector<Vec2> line;
  std::string origin;    ///< for messages
  std::string material;  ///< interfaces: the material below; else ""
};

double arc_length(const std::vector<Vec2>& l) {
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < l.size(); ++k) s += norm(l[k + 1] - l[k]);
  return s;
}

/// y of the polyline at x (x within its range; strictly increasing x).
double height_at(const std::vector<Vec2>& l, double x) {
  if (x <= l.front().x) return l.front().y;
  if (x >= l.back().x) return l.back().y;
  const auto it = std::lower_bound(l.begin(), l.end(), x,
                                   [](const Vec2& v, double xx) { return v.x < xx; });
  const Vec2 b = *it, a = *(it - 1);
  return a.y + (x - a.x) / (b.x - a.x) * (b.y - a.y);
}

/// Splits the outer ring of a box/profile domain into its bottom and top polylines (both from
/// left to right); the sides must be vertical and the top and bottom graphs over x.
void split_outer(const Domain& d, std::vector<Vec2>& bottom, std::vector<Vec2>& top) {
  const std::string what = "the " + d.type + " domain";
  if (!d.holes.empty())
    throw InputError(what + " has holes; the structured mesher handles layered domains "
                            "without holes (use a gmsh model for holes)");
  const geometry::Ring& r = d.outer;
  const std::size_t n = r.size();
  if (n < 4) throw InputError(what + " has fewer than 4 corners");
  const double width = d.xmax - d.xmin;
  const double tol = 1e-12 * std::max(width, 1.0);
  auto on_left = [&](const Vec2& p) { return std::fabs(p.x - d.xmin) <= tol; };
  auto on_right = [&](const Vec2& p) { return std::fabs(p.x - d.xmax) <= tol; };
  std::size_t start = n;
  for (std::size_t k = 0; k < n; ++k)
    if (on_left(r[k]) && (start == n || r[k].y < r[start].y)) start = k;
  auto at = [&](std::size_t k) { return r[(start + k) % n]; };
  std::size_t k = 0;
  bottom.assign(1, at(0));
  const char* advice = "; the structured mesher needs vertical sides and a bottom and top that "
                       "are graphs over x (no overhangs): use a gmsh model otherwise";
  while (!on_right(at(k))) {
    ++k;
    if (k >= n || !(at(k).x > at(k - 1).x))
      throw InputError(strprintf("the bottom of %s does not run from left to right (at (%s, %s) m)%s",
                                 what.c_str(), num(at(k % n).x).c_str(),
                                 num(at(k % n).y).c_str(), advice));
    bottom.push_back(at(k));
  }
  while (k + 1 < n && on_right(at(k + 1))) {
    if (!(at(k + 1).y > at(k).y))
      throw InputError(what + " has a right side that does not go up" + advice);
    ++k;
  }
  std::vector<Vec2> upper = {at(k)};
  while (k + 1 < n && !on_left(at(k + 1))) {
    ++k;
    if (!(at(k).x < upper.back().x))
      throw InputError(strprintf("the top of %s does not run from right to left (at (%s, %s) m)%s",
                                 what.c_str(), num(at(k).x).c_str(), num(at(k).y).c_str(), advice));
    upper.push_back(at(k));
  }
  if (k + 1 >= n)
    throw InputError(what + " has no left side" + advice);
  ++k;
  upper.push_back(at(k));  // top left corner
  for (std::size_t j = k + 1; j < n; ++j)
    if (!on_left(at(j)) || !(at(j).y < at(j - 1).y))
      throw InputError(what + " has a left side that does not go down" + advice);
  if (!(upper.front().x > upper.back().x))
    throw InputError(what + " has no top" + advice);
  top.assign(upper.rbegin(), upper.rend());
  top.front().x = d.xmin;
  top.back().x = d.xmax;
  bottom.front().x = d.xmin;
  bottom.back().x = d.xmax;
}

/// The interface cut to [x0, x1]; throws unless it spans that range with increasing x.
Horizon clip_interface(const geometry::Interface& i, double x0, double x1) {
  const double tol = 1e-9 * (x1 - x0);
  const std::string origin = "the interface " + i.origin;
  if (i.line.size() < 2)
    throw InputError(origin + " has fewer than 2 points; give it points across the whole domain");
  for (std::size_t k = 0; k + 1 < i.line.size(); ++k)
    if (!(i.line[k + 1].x > i.line[k].x))
      throw InputError(strprintf("%s: its x does not increase at (%s, %s) m; an interface must "
                                 "be a profile with strictly increasing distances",
                                 origin.c_str(), num(i.line[k + 1].x).c_str(),
                                 num(i.line[k + 1].y).c_str()));
  if (i.line.front().x > x0 + tol || i.line.back().x < x1 - tol)
    throw InputError(strprintf(
        "%s spans x = %s to %s m but the domain spans %s to %s m; a layer interface must run "
        "from the left side to the right side: extend it to both ends",
        origin.c_str(), num(i.line.front().x).c_str(), num(i.line.back().x).c_str(),
        num(x0).c_str(), num(x1).c_str()));
  Horizon h;
  h.origin = origin;
  h.material = i.material;
  h.line.push_back({x0, height_at(i.line, x0)});
  for (const Vec2& v : i.line)
    if (v.x > x0 + tol && v.x < x1 - tol) h.line.push_back(v);
  h.line.push_back({x1, height_at(i.line, x1)});
  return h;
}

/// Smallest and largest of upper(x) - lower(x) over the width (both are piecewise linear, so
/// at the vertices of both), and the first place where the gap falls to `tol` or below (the
/// crossing point, interpolated, when it turns negative).
struct Gap {
  double min = 0.0, max = 0.0;
  Vec2 where;
};
Gap gap_between(const std::vector<Vec2>& lower, const std::vector<Vec2>& upper, double tol) {
  std::vector<double> xs;
  for (const Vec2& v : lower) xs.push_back(v.x);
  for (const Vec2& v : upper) xs.push_back(v.x);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  Gap g;
  g.min = std::numeric_limits<double>::infinity();
  g.max = -g.min;
  bool found = false;
  double prev_x = 0.0, prev_gap = 0.0;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double x = xs[k], gap = height_at(upper, x) - height_at(lower, x);
    g.min = std::min(g.min, gap);
    g.max = std::max(g.max, gap);
    if (!found && !(gap > tol)) {
      found = true;
      double xc = x;
      if (k > 0 && gap < 0.0 && prev_gap > 0.0) xc = prev_x + (x - prev_x) * prev_gap / (prev_gap - gap);
      g.where = {xc, height_at(lower, xc)};
    }
    prev_x = x;
    prev_gap = gap;
  }
  return g;
}

/// How one horizon is cut into gmsh curves: vertex indices of the curve ends (first 0, last
/// line.size() - 1) and the number of elements on each curve (summing to n_elements).
struct Pieces {
  std::vector<std::size_t> breaks;
  std::vector<int> elements;
};

/// Puts a mesh node on every vertex when the horizon has at most n segments (the n elements are
/// shared out so that the longest element is as short as possible); otherwise one polyline
/// curve with n elements of equal arc length.
Pieces cut_horizon(const std::vector<Vec2>& line, int n) {
  const std::size_t m = line.size() - 1;  // segments
  const auto n_el = static_cast<std::size_t>(n);
  Pieces p;
  if (m <= n_el) {
    p.breaks.resize(m + 1);
    for (std::size_t k = 0; k <= m; ++k) p.breaks[k] = k;
    p.elements.assign(m, 1);
    // Min-max apportionment: repeatedly split the piece with the longest elements (ties: the
    // first), which is deterministic.
    using Entry = std::pair<double, std::size_t>;
    auto cmp = [](const Entry& a, const Entry& b) {
      return a.first < b.first || (a.first == b.first && a.second > b.second);
    };
    std::priority_queue<Entry, std::vector<Entry>, decltype(cmp)> queue(cmp);
    std::vector<double> len(m);
    for (std::size_t k = 0; k < m; ++k) {
      len[k] = norm(line[k + 1] - line[k]);
      queue.push({len[k], k});
    }
    for (std::size_t extra = n_el - m; extra > 0; --extra) {
      const std::size_t k = queue.top().second;
      queue.pop();
      ++p.elements[k];
      queue.push({len[k] / p.elements[k], k});
    }
    return p;
  }
  // More vertices than elements: one polyline curve with its nodes at equal arc-length
  // steps (elements no longer than h, nodes on the profile, vertices between them cut by
  // chords; the area error is at most the sum over elements of length x sagitta).
  p.breaks = {0, m};
  p.elements = {n};
  return p;
}

/// Compact mesh from gmsh's nodes and the quads of the given surfaces (gmsh tags), each with a
/// material; only nodes used by a quad are kept, numbered in gmsh tag order.
QuadMesh collect_quads(const std::vector<int>& surfaces, const std::vector<std::int32_t>& materials,
                       const std::string& what) {
  std::vector<std::size_t> tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(tags, coord, param, -1, -1, false, false);
  std::size_t max_tag = 0;
  for (const std::size_t t : tags) max_tag = std::max(max_tag, t);
  std::vector<double> xs(max_tag + 1, 0.0), ys(max_tag + 1, 0.0);
  std::vector<char> known(max_tag + 1, 0);
  for (std::size_t k = 0; k < tags.size(); ++k) {
    xs[tags[k]] = coord[3 * k];
    ys[tags[k]] = coord[3 * k + 1];
    known[tags[k]] = 1;
  }
  std::vector<std::size_t> conn;
  QuadMesh mesh;
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> etags, enodes;
    gmsh::model::mesh::getElements(types, etags, enodes, 2, surfaces[s]);
    for (std::size_t t = 0; t < types.size(); ++t) {
      if (etags[t].empty()) continue;
      if (types[t] != 3) {
        std::string name;
        int dim = 0, order = 0, n_nodes = 0, n_primary = 0;
        std::vector<double> local;
        gmsh::model::mesh::getElementProperties(types[t], name, dim, order, n_nodes, local,
                                                n_primary);
        throw InputError(strprintf(
            "%s: surface %d has %zu %s element(s); the FEM needs first-order quadrilaterals only: "
            "remesh with recombination (gmsh -2 -order 1 -format msh41 -setnumber "
            "Mesh.RecombineAll 1 -setnumber Mesh.SubdivisionAlgorithm 1), or give the .geo",
            what.c_str(), surfaces[s], etags[t].size(), name.c_str()));
      }
      conn.insert(conn.end(), enodes[t].begin(), enodes[t].end());
      mesh.material.insert(mesh.material.end(), etags[t].size(), materials[s]);
    }
  }
  std::vector<std::int32_t> index(max_tag + 1, -1);
  for (const std::size_t t : conn) {
    if (t > max_tag || !known[t])
      throw InputError(strprintf("%s: an element refers to node %zu, which gmsh does not have",
                                 what.c_str(), t));
    index[t] = 0;
  }
  std::int32_t next = 0;
  for (std::size_t t = 0; t <= max_tag; ++t)
    if (index[t] == 0) {
      index[t] = next++;
      mesh.x.push_back(xs[t]);
      mesh.y.push_back(ys[t]);
    }
  mesh.quads.resize(conn.size());
  for (std::size_t k = 0; k < conn.size(); ++k) mesh.quads[k] = index[conn[k]];
  for (std::size_t e = 0; e < mesh.n_elements(); ++e)
    if (quad_area(mesh, e) < 0.0) std::swap(mesh.quads[4 * e + 1], mesh.quads[4 * e + 3]);
  return mesh;
}

/// Meshes the surfaces of the current gmsh model with quadrilaterals of about h: Frontal-Delaunay
/// triangles recombined by blossom full-quad, or, when a curve has an odd number of segments or
/// triangles remain, twice as coarse with blossom and every element split into quads. Returns
/// true in the first case. (Measured on Debian's gmsh 4.8.4:
///  - Mesh.Algorithm 8, Frontal-Delaunay for quads, crashes (MElementOctree::find from
///    backgroundMesh::getAngle), so it is not used;
///  - plain blossom (1) is 10x slower than full-quad on two_layers.geo at h = 2 m, with worse
///    elements;
///  - full-quad halves the 1D mesh of each curve and throws inside an OpenMP region (which
///    terminates the program) when a curve has an odd number of segments, e.g. a .geo
///    "Transfinite Curve" with an even number of nodes. So the curves are meshed first and
///    checked; with an odd curve, or if triangles remain, the model is meshed twice as coarse
///    with blossom and every element split into quads (Mesh.SubdivisionAlgorithm = 1), which
///    gives edges of about the same size.)
bool mesh_recombined(double h) {
  auto set_options = [&](bool subdivide) {
    gmsh::option::setNumber("Mesh.Algorithm", 6);
    gmsh::option::setNumber("Mesh.RecombineAll", 1);
    gmsh::option::setNumber("Mesh.RecombinationAlgorithm", subdivide ? 1 : 3);
    gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", subdivide ? 1 : 0);
    gmsh::option::setNumber("Mesh.ElementOrder", 1);
    gmsh::option::setNumber("Mesh.MeshSizeMax", subdivide ? 2.0 * h : h);
  };
  set_options(false);
  gmsh::model::mesh::generate(1);
  bool full_quad = true;
  {
    gmsh::vectorpair curves;
    gmsh::model::getEntities(curves, 1);
    for (const auto& c : curves) {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> etags, enodes;
      gmsh::model::mesh::getElements(types, etags, enodes, 1, c.second);
      std::size_t n = 0;
      for (const auto& t : etags) n += t.size();
      if (n % 2 != 0) full_quad = false;
    }
  }
  bool all_quads = false;
  if (full_quad) {
    gmsh::model::mesh::generate(2);
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> etags, enodes;
    gmsh::model::mesh::getElements(types, etags, enodes, 2, -1);
    all_quads = !types.empty();
    for (std::size_t t = 0; t < types.size(); ++t) all_quads &= types[t] == 3 || etags[t].empty();
  }
  if (!all_quads) {
    gmsh::model::mesh::clear();
    set_options(true);
    gmsh::model::mesh::generate(2);
  }
  return all_quads;
}

/// `structured`: one transfinite patch per layer; otherwise (the fallback where a patch folds:
/// a near-vertical cliff, whose many nodes the patch's columns fan out from) each layer is a
/// plane surface meshed by mesh_recombined, the layers sharing their boundary curves.
QuadMesh mesh_layers(const Domain& d, const MeshOptions& o, bool structured) {
  const double h = o.element_size;
  std::vector<Vec2> bottom, top;
  split_outer(d, bottom, top);
  const double x0 = d.xmin, x1 = d.xmax;

  // Horizons from the bottom up: bottom, interfaces sorted by their height at the left side,
  // the top. Consecutive ones must keep apart everywhere (then no two cross).
  std::vector<Horizon> hz;
  hz.push_back({bottom, "the bottom of the domain", ""});
  std::vector<Horizon> inner;
  for (const auto& i : d.interfaces) inner.push_back(clip_interface(i, x0, x1));
  std::stable_sort(inner.begin(), inner.end(), [](const Horizon& a, const Horizon& b) {
    return a.line.front().y < b.line.front().y;
  });
  hz.insert(hz.end(), inner.begin(), inner.end());
  hz.push_back({top, d.type == "profile" ? "the free surface (profile)" : "the top of the domain", ""});
  const double scale = std::max(x1 - x0, d.ymax - d.ymin);
  const std::size_t n_layers = hz.size() - 1;
  std::vector<int> ny(n_layers);
  for (std::size_t j = 0; j < n_layers; ++j) {
    const Gap g = gap_between(hz[j].line, hz[j + 1].line, 1e-9 * scale);
    if (!(g.min > 1e-9 * scale)) {
      const bool two_interfaces = j > 0 && j + 1 < n_layers;
      throw InputError(strprintf(
          "%s %s %s at x = %s m (y = %s m); layers must keep apart across the whole width: %s",
          (j + 1 < n_layers ? hz[j + 1].origin : hz[j].origin).c_str(),
          g.min < -1e-9 * scale ? "crosses" : "touches",
          (j + 1 < n_layers ? hz[j].origin : hz[j + 1].origin).c_str(), num(g.where.x).c_str(),
          num(g.where.y).c_str(),
          two_interfaces ? "separate the two interfaces or merge them into one"
                         : "keep the interface strictly inside the domain (below the surface, "
                           "above the bottom)"));
    }
    ny[j] = std::max(1, static_cast<int>(std::ceil(g.max / h - 1e-9)));
  }
  // The ground of layer j: the material below the interface on top of it; the top layer
  // what the domain says at its centre (the first material unless a region claims it).
  auto layer_material = [&](std::size_t j) {
    if (j + 1 < n_layers) return material_index(hz[j + 1].material, o.materials, hz[j + 1].origin);
    const double xc = 0.5 * (x0 + x1);
    return material_index(
        d.material_at({xc, 0.5 * (height_at(hz[j].line, xc) + height_at(hz[j + 1].line, xc))}),
        o.materials, "the top layer of the " + d.type + " domain");
  };
  if (!structured) {
    namespace geo = gmsh::model::geo;
    gmsh::model::add("hpmseis_layers_unstructured");
    std::vector<std::vector<int>> points(hz.size()), curves(hz.size());
    for (std::size_t j = 0; j < hz.size(); ++j) {
      for (const Vec2& v : hz[j].line) points[j].push_back(geo::addPoint(v.x, v.y, 0.0));
      for (std::size_t k = 0; k + 1 < points[j].size(); ++k)
        curves[j].push_back(geo::addLine(points[j][k], points[j][k + 1]));
    }
    std::vector<int> surfaces;
    std::vector<std::int32_t> materials;
    for (std::size_t j = 0; j < n_layers; ++j) {
      const int left = geo::addLine(points[j].front(), points[j + 1].front());
      const int right = geo::addLine(points[j].back(), points[j + 1].back());
      std::vector<int> loop = curves[j];
      loop.push_back(right);
      for (auto it = curves[j + 1].rbegin(); it != curves[j + 1].rend(); ++it) loop.push_back(-*it);
      loop.push_back(-left);
      surfaces.push_back(geo::addPlaneSurface({geo::addCurveLoop(loop)}));
      materials.push_back(layer_material(j));
    }
    geo::synchronize();
    const bool all_quads = mesh_recombined(h);
    QuadMesh mesh = collect_quads(surfaces, materials, d.type + " domain");
    if (mesh.n_elements() == 0) {
      std::string last;
      gmsh::logger::getLastError(last);
      throw InputError("gmsh made no quadrilaterals of the " + d.type + " domain" +
                       (last.empty() ? "" : " (gmsh: " + last + ")"));
    }
    mesh.description = strprintf("unstructured recombined, %zu layer(s) (gmsh Frontal-Delaunay, "
                                 "blossom%s)",
                                 n_layers, all_quads ? " full-quad" : ", subdivided into quads");
    return mesh;
  }

  double longest = 0.0;
  for (const Horizon& z : hz) longest = std::max(longest, arc_length(z.line));
  const double nx_real = std::ceil(longest / h - 1e-9);
  double total = 0.0;
  for (int v : ny) total += v;
  if (nx_real * total > kMaxElements)
    throw InputError(strprintf("element_size = %s m would need %.3g elements for this domain; "
                               "use a larger element size (the mesher stops at %.0e, about 12 GB)",
                               num(h).c_str(), nx_real * total, kMaxElements));
  const int nx = std::max(1, static_cast<int>(nx_real));

  namespace geo = gmsh::model::geo;
  gmsh::model::add("hpmseis_layers");
  std::vector<std::vector<int>> points(hz.size());  // gmsh point tag per vertex
  std::vector<std::vector<int>> curves(hz.size());  // gmsh curve tags, left to right
  for (std::size_t j = 0; j < hz.size(); ++j) {
    const std::vector<Vec2>& l = hz[j].line;
    for (const Vec2& v : l) points[j].push_back(geo::addPoint(v.x, v.y, 0.0));
    const Pieces p = cut_horizon(l, nx);
    for (std::size_t c = 0; c + 1 < p.breaks.size(); ++c) {
      const std::size_t a = p.breaks[c], b = p.breaks[c + 1];
      const int tag = b == a + 1 ? geo::addLine(points[j][a], points[j][b])
                                 : geo::addPolyline(std::vector<int>(points[j].begin() + static_cast<std::ptrdiff_t>(a),
                                                                     points[j].begin() + static_cast<std::ptrdiff_t>(b) + 1));
      geo::mesh::setTransfiniteCurve(tag, p.elements[c] + 1);
      curves[j].push_back(tag);
    }
  }
  std::vector<int> surfaces;
  std::vector<std::int32_t> materials;
  for (std::size_t j = 0; j < n_layers; ++j) {
    const int bl = points[j].front(), br = points[j].back();
    const int tl = points[j + 1].front(), tr = points[j + 1].back();
    const int left = geo::addLine(bl, tl), right = geo::addLine(br, tr);
    geo::mesh::setTransfiniteCurve(left, ny[j] + 1);
    geo::mesh::setTransfiniteCurve(right, ny[j] + 1);
    std::vector<int> loop = curves[j];
    loop.push_back(right);
    for (auto it = curves[j + 1].rbegin(); it != curves[j + 1].rend(); ++it) loop.push_back(-*it);
    loop.push_back(-left);
    const int s = geo::addPlaneSurface({geo::addCurveLoop(loop)});
    geo::mesh::setTransfiniteSurface(s, "Left", {bl, br, tr, tl});
    geo::mesh::setRecombine(2, s);
    surfaces.push_back(s);
    materials.push_back(layer_material(j));
  }
  geo::synchronize();
  gmsh::model::mesh::generate(2);
  QuadMesh mesh = collect_quads(surfaces, materials, d.type + " domain");
  std::size_t expected = 0;
  for (int v : ny) expected += static_cast<std::size_t>(nx) * static_cast<std::size_t>(v);
  if (mesh.n_elements() != expected) {
    std::string last;
    gmsh::logger::getLastError(last);
    throw InputError(strprintf("gmsh made %zu quadrilaterals instead of the %zu of the "
                               "transfinite grid%s",
                               mesh.n_elements(), expected,
                               last.empty() ? "" : (" (gmsh: " + last + ")").c_str()));
  }
  mesh.structured = true;
  mesh.description = strprintf("structured transfinite, %zu layer(s), %d x %d elements",
                               n_layers, nx, static_cast<int>(total));
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// gmsh models: the .geo meshed by gmsh with recombination, or the quads of a .msh.

/// Material of each surface entity from its physical group name.
std::vector<std::int32_t> surface_materials(const std::string& file, const std::vector<int>& surfaces,
                                            const std::vector<std::string>& materials) {
  std::vector<std::int32_t> out;
  for (const int s : surfaces) {
    std::vector<int> groups;
    gmsh::model::getPhysicalGroupsForEntity(2, s, groups);
    std::string name;
    for (const int g : groups) {
      std::string n;
      gmsh::model::getPhysicalName(2, g, n);
      if (n.empty()) continue;
      if (!name.empty() && n != name)
        throw InputError(strprintf("%s: surface %d is in two material groups ('%s' and '%s'); "
                                   "put each surface in one physical surface group",
                                   file.c_str(), s, name.c_str(), n.c_str()));
      name = n;
    }
    out.push_back(material_index(name, materials,
                                 strprintf("%s: the physical surface group of surface %d",
                                           file.c_str(), s)));
  }
  return out;
}

QuadMesh mesh_gmsh_model(const MeshOptions& o) {
  const std::string& file = o.gmsh_file;
  if (file.empty())
    throw InputError("a gmsh domain is meshed from its file, but no gmsh_file was given");
  if (!std::filesystem::exists(file))
    throw InputError("cannot open the gmsh model '" + file + "'");
  const std::string ext = std::filesystem::path(file).extension().string();
  if (ext != ".geo" && ext != ".msh")
    throw InputError(file + ": a gmsh model must be a .geo or .msh file");
  try {
    gmsh::open(file);
  } catch (const std::string& e) {
    throw InputError(file + ": gmsh cannot read it: " + e);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(file + ": gmsh cannot read it: " + e.what());
  }
  gmsh::vectorpair ents;
  gmsh::model::getEntities(ents, 2);
  std::vector<int> surfaces;
  for (const auto& dt : ents) surfaces.push_back(dt.second);
  if (surfaces.empty()) throw InputError(file + ": the model has no surfaces to mesh");
  const std::vector<std::int32_t> materials = surface_materials(file, surfaces, o.materials);
  if (ext == ".msh") {
    QuadMesh mesh = collect_quads(surfaces, materials, file);
    if (mesh.n_elements() == 0)
      throw InputError(file + ": the mesh has no 2D elements; save it with its surface elements "
                              "(gmsh -2 -save_all -format msh41)");
    mesh.description = "unstructured, the quadrilaterals of " + file;
    return mesh;
  }
  const bool all_quads = mesh_recombined(o.element_size);
  QuadMesh mesh = collect_quads(surfaces, materials, file);
  if (mesh.n_elements() == 0) {
    std::string last;
    gmsh::logger::getLastError(last);
    throw InputError(file + ": gmsh made no quadrilaterals" + (last.empty() ? "" : " (gmsh: " + last + ")"));
  }
  mesh.description = all_quads ? "unstructured recombined (gmsh Frontal-Delaunay, blossom "
                                 "full-quad)"
                               : "unstructured recombined (gmsh Frontal-Delaunay, blossom, "
                                 "subdivided into quads)";
  return mesh;
}

}  // namespace

QuadMesh mesh_domain(const Domain& domain, const MeshOptions& options) {
  const double h = options.element_size;
  if (!(h > 0.0) || !std::isfinite(h))
    throw InputError(strprintf("element_size = %s m: the mesh element size must be a positive "
                               "number of metres",
                               num(h).c_str()));
  const double area = domain.area();
  if (area / (h * h) > kMaxElements)
    throw InputError(strprintf("element_size = %s m would need about %.3g elements for a domain "
                               "of %s m^2; use a larger element size (the mesher stops at %.0e, about "
                               "12 GB)",
                               num(h).c_str(), area / (h * h), num(area).c_str(), kMaxElements));
  if (domain.type != "box" && domain.type != "profile" && domain.type != "gmsh")
    throw InputError("cannot mesh a domain of type '" + domain.type +
                     "'; the mesher knows \"box\", \"profile\" and \"gmsh\"");
  QuadMesh mesh;
  {
    // The .geo is a script run by gmsh: the same refusal of commands as when it was read.
    if (domain.type == "gmsh" && std::filesystem::path(options.gmsh_file).extension() == ".geo")
      geometry::check_geo_script(options.gmsh_file);
    geometry::GmshSession session;
    try {
      if (domain.type == "gmsh") {
        mesh = mesh_gmsh_model(options);
      } else {
        mesh = mesh_layers(domain, options, true);
        // A transfinite patch folds where the profile is so steep (a near-vertical cliff) that
        // its columns fan out from the nodes on the steep part: the same at any element size.
        // Mesh the layers unstructured then.
        Vec2 where;
        if (!mesh_is_valid(mesh, &where)) {
          gmsh::clear();
          mesh = mesh_layers(domain, options, false);
          mesh.description += strprintf(
              "; the structured mesh folded near (%s, %s) m, where the surface is steep",
              num(where.x).c_str(), num(where.y).c_str());
        }
      }
    } catch (const InputError&) {
      throw;
    } catch (const std::string& e) {
      throw InputError("gmsh failed to mesh the " + domain.type + " domain: " + e);
    } catch (const std::exception& e) {
      throw InputError("gmsh failed to mesh the " + domain.type + " domain: " + e.what());
    } catch (...) {
      throw InputError("gmsh failed to mesh the " + domain.type + " domain");
    }
  }
  check_mesh(mesh, domain.type == "gmsh" ? options.gmsh_file : "the " + domain.type + " domain");
  return mesh;
}

MeshQuality mesh_quality(const QuadMesh& mesh) {
  MeshQuality q;
  q.min_edge = q.min_angle = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < mesh.n_elements(); ++e) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (int c = 0; c < 4; ++c) {
      const Vec2 p = node(mesh, e, c), next = node(mesh, e, c + 1), prev = node(mesh, e, c - 1);
      const double l = norm(next - p);
      lo = std::min(lo, l);
      hi = std::max(hi, l);
      const Vec2 a = next - p, b = prev - p;
      const double angle = std::atan2(cross(a, b), dot(a, b)) * 180.0 / M_PI;
      q.min_angle = std::min(q.min_angle, angle);
      q.max_angle = std::max(q.max_angle, angle);
    }
    q.min_edge = std::min(q.min_edge, lo);
    q.max_edge = std::max(q.max_edge, hi);
    q.max_aspect = std::max(q.max_aspect, lo > 0.0 ? hi / lo : std::numeric_limits<double>::infinity());
    q.area += quad_area(mesh, e);
  }
  if (mesh.n_elements() == 0) q.min_edge = q.min_angle = 0.0;
  return q;
}

bool mesh_is_valid(const QuadMesh& mesh, Vec2* where) {
  for (std::size_t e = 0; e < mesh.n_elements(); ++e) {
    bool ok = quad_area(mesh, e) > 0.0;
    for (int c = 0; c < 4 && ok; ++c) {
      const Vec2 p = node(mesh, e, c);
      const Vec2 u = node(mesh, e, c + 1) - p, v = node(mesh, e, c - 1) - p;
      ok = cross(u, v) > 1e-12 * norm(u) * norm(v);
    }
    if (!ok) {
      if (where) *where = node(mesh, e, 0);
      return false;
    }
  }
  return true;
}

void check_mesh(const QuadMesh& mesh, const std::string& what) {
  if (mesh.quads.size() != 4 * mesh.n_elements() || mesh.x.size() != mesh.y.size())
    throw InputError(what + ": the mesh arrays are inconsistent (4 nodes per element expected)");
  for (const std::int32_t n : mesh.quads)
    if (n < 0 || static_cast<std::size_t>(n) >= mesh.n_nodes())
      throw InputError(strprintf("%s: an element refers to node %d of %zu", what.c_str(), n,
                                 mesh.n_nodes()));
  auto corners = [&](std::size_t e) {
    std::string s;
    for (int c = 0; c < 4; ++c) {
      const Vec2 p = node(mesh, e, c);
      s += strprintf("%s(%s, %s)", c ? ", " : "", num(p.x).c_str(), num(p.y).c_str());
    }
    return s + " m";
  };
  for (std::size_t e = 0; e < mesh.n_elements(); ++e) {
    const double a = quad_area(mesh, e);
    if (!(a > 0.0))
      throw InputError(strprintf("%s: mesh element %zu with corners %s has %s area; use a smaller "
                                 "element size (or smooth the geometry there)",
                                 what.c_str(), e, corners(e).c_str(),
                                 a == 0.0 ? "zero" : (a < 0.0 ? "negative" : "undefined")));
    for (int c = 0; c < 4; ++c) {
      const Vec2 p = node(mesh, e, c);
      const Vec2 u = node(mesh, e, c + 1) - p, v = node(mesh, e, c - 1) - p;
      if (!(cross(u, v) > 1e-12 * norm(u) * norm(v)))
        throw InputError(strprintf("%s: mesh element %zu with corners %s has a reflex or flat "
                                   "corner at (%s, %s) m (its Jacobian changes sign); use a "
                                   "smaller element size (or smooth the geometry there)",
                                   what.c_str(), e, corners(e).c_str(), num(p.x).c_str(),
                                   num(p.y).c_str()));
    }
  }
}

}  // namespace hpmseis::mesher
