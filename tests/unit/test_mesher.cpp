// The quadrilateral mesher (gmsh 4.8): exact grids on boxes, transfinite layers under a profile
// (area, nodes on the surface, materials, conformity), gmsh models (.geo recombined, .msh
// quads), the errors, determinism, and throughput.
#include <gmsh.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <utility>

#include "core/error.hpp"
#include "geometry/gmsh_domain.hpp"
#include "geometry/profile.hpp"
#include "mesher/quad_mesh.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;
using mesher::MeshOptions;
using mesher::QuadMesh;

namespace {

std::string write(const std::string& name, const std::string& text) {
  return hpmseis::testing::write_temp_file("mesher", name, text);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

MeshOptions options(double h, std::vector<std::string> materials = {"rock"}) {
  MeshOptions o;
  o.element_size = h;
  o.materials = std::move(materials);
  return o;
}

Vec2 at(const QuadMesh& m, std::int32_t n) {
  return {m.x[static_cast<std::size_t>(n)], m.y[static_cast<std::size_t>(n)]};
}

Vec2 centre(const QuadMesh& m, std::size_t e) {
  Vec2 c;
  for (int k = 0; k < 4; ++k) c = c + 0.25 * at(m, m.quads[4 * e + static_cast<std::size_t>(k)]);
  return c;
}

/// Distance from p to segment ab.
double segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double t = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
  return norm(p - (a + t * ab));
}

double polyline_distance(Vec2 p, const std::vector<Vec2>& l) {
  double d = INFINITY;
  for (std::size_t k = 0; k + 1 < l.size(); ++k) d = std::min(d, segment_distance(p, l[k], l[k + 1]));
  return d;
}

/// Edges (sorted node pairs) with the number of elements using each.
std::map<std::pair<std::int32_t, std::int32_t>, int> edge_use(const QuadMesh& m) {
  std::map<std::pair<std::int32_t, std::int32_t>, int> use;
  for (std::size_t e = 0; e < m.n_elements(); ++e)
    for (int k = 0; k < 4; ++k) {
      std::int32_t a = m.quads[4 * e + static_cast<std::size_t>(k)];
      std::int32_t b = m.quads[4 * e + static_cast<std::size_t>((k + 1) % 4)];
      if (a > b) std::swap(a, b);
      ++use[{a, b}];
    }
  return use;
}

/// Conforming: every edge is used by one or two elements, and the edges used once lie on the
/// domain boundary (a hanging node would leave an interior edge used once). Returns the
/// boundary edges.
std::vector<std::pair<std::int32_t, std::int32_t>> check_conforming(const QuadMesh& m,
                                                                    const geometry::Domain& d,
                                                                    double tol) {
  std::vector<std::pair<std::int32_t, std::int32_t>> boundary;
  for (const auto& [edge, n] : edge_use(m)) {
    EXPECT_TRUE(n == 1 || n == 2) << "edge used by " << n << " elements";
    if (n != 1) continue;
    boundary.push_back(edge);
    const Vec2 mid = 0.5 * (at(m, edge.first) + at(m, edge.second));
    double dist = INFINITY;
    for (const auto& s : d.boundary) dist = std::min(dist, segment_distance(mid, s.a, s.b));
    EXPECT_LT(dist, tol) << "an edge used once lies inside the domain at (" << mid.x << ", "
                         << mid.y << "): a hanging node";
  }
  return boundary;
}

void print_quality(const char* what, const QuadMesh& m) {
  const mesher::MeshQuality q = mesher::mesh_quality(m);
  std::printf("[mesher] %s: %s; %zu nodes, %zu elements; edges %.4g..%.4g m, angles %.2f..%.2f "
              "deg, max aspect %.3f, area %.9g m^2\n",
              what, m.description.c_str(), m.n_nodes(), m.n_elements(), q.min_edge, q.max_edge,
              q.min_angle, q.max_angle, q.max_aspect, q.area);
}

std::string hill_csv() { return std::string(HPMSEIS_SOURCE_DIR) + "/samples/paper_fig7/hill.csv"; }
std::string two_layers_geo() { return std::string(HPMSEIS_SOURCE_DIR) + "/samples/gmsh/two_layers.geo"; }

geometry::Domain hill_domain(double bottom, std::vector<geometry::InterfaceSpec> layers = {}) {
  geometry::ProfileDomainSpec spec;
  spec.file = hill_csv();
  spec.bottom = bottom;
  spec.spacing = 1.0;
  return geometry::make_profile_domain(spec, layers);
}

/// Surface profile points of a profile domain (the outer ring from index 2, reversed).
std::vector<Vec2> surface_of(const geometry::Domain& d) {
  return std::vector<Vec2>(d.outer.rbegin(), d.outer.rend() - 2);
}

}  // namespace

TEST(Mesher, BoxMultipleOfSizeIsTheExactSquareGrid) {
  const geometry::Domain d = geometry::make_box({-100.0, 300.0, -150.0, 50.0, {}});
  const double h = 10.0;
  const QuadMesh m = mesher::mesh_domain(d, options(h));
  print_quality("box 400 x 200 m, h = 10 m", m);
  ASSERT_EQ(m.n_elements(), 40u * 20u);
  ASSERT_EQ(m.n_nodes(), 41u * 21u);
  ASSERT_EQ(m.quads.size(), 4 * m.n_elements());
  EXPECT_TRUE(m.structured);
  EXPECT_NE(m.description.find("1 layer(s), 40 x 20 elements"), std::string::npos) << m.description;
  // Every grid point xmin + i h, ymin + j h exactly once.
  std::set<std::pair<int, int>> seen;
  for (std::size_t n = 0; n < m.n_nodes(); ++n) {
    const double i = (m.x[n] + 100.0) / h, j = (m.y[n] + 150.0) / h;
    EXPECT_NEAR(i, std::round(i), 1e-9);
    EXPECT_NEAR(j, std::round(j), 1e-9);
    seen.insert({static_cast<int>(std::lround(i)), static_cast<int>(std::lround(j))});
  }
  EXPECT_EQ(seen.size(), 41u * 21u);
  EXPECT_EQ(*seen.begin(), std::make_pair(0, 0));
  EXPECT_EQ(*seen.rbegin(), std::make_pair(40, 20));
  // Every element one h x h square, counter-clockwise.
  for (std::size_t e = 0; e < m.n_elements(); ++e)
    for (int k = 0; k < 4; ++k) {
      const Vec2 a = at(m, m.quads[4 * e + static_cast<std::size_t>(k)]);
      const Vec2 b = at(m, m.quads[4 * e + static_cast<std::size_t>((k + 1) % 4)]);
      ASSERT_NEAR(norm(b - a), h, 1e-9);
    }
  const mesher::MeshQuality q = mesher::mesh_quality(m);
  EXPECT_NEAR(q.area, d.area(), 1e-9 * d.area());
  EXPECT_NEAR(q.min_angle, 90.0, 1e-7);
  EXPECT_NEAR(q.max_angle, 90.0, 1e-7);
  EXPECT_NEAR(q.min_edge, h, 1e-9);
  EXPECT_NEAR(q.max_edge, h, 1e-9);
  EXPECT_NEAR(q.max_aspect, 1.0, 1e-9);
  for (const std::int32_t mat : m.material) EXPECT_EQ(mat, 0);
  EXPECT_NO_THROW(mesher::check_mesh(m, "box"));
  check_conforming(m, d, 1e-9);
}

TEST(Mesher, BoxNotAMultipleHasElementsNoLargerThanTheSize) {
  const geometry::Domain d = geometry::make_box({0.0, 103.7, -41.3, 0.0, {}});
  const double h = 10.0;
  const QuadMesh m = mesher::mesh_domain(d, options(h));
  print_quality("box 103.7 x 41.3 m, h = 10 m", m);
  EXPECT_EQ(m.n_elements(), 11u * 5u);
  const mesher::MeshQuality q = mesher::mesh_quality(m);
  EXPECT_LE(q.max_edge, h * (1 + 1e-12));
  EXPECT_GT(q.min_edge, 0.8 * h);
  EXPECT_NEAR(q.area, d.area(), 1e-9 * d.area());
  EXPECT_GT(q.min_angle, 90.0 - 1e-7);
  EXPECT_LT(q.max_angle, 90.0 + 1e-7);
}

TEST(Mesher, GaussianHillFollowsTheProfileAtEveryVertex) {
  // samples/paper_fig7/hill.csv: 700 segments of 2 m and more; h = 2 m puts a node on each.
  const geometry::Domain d = hill_domain(-200.0);
  const QuadMesh m = mesher::mesh_domain(d, options(2.0));
  print_quality("Gaussian hill (paper_fig7), h = 2 m", m);
  const mesher::MeshQuality q = mesher::mesh_quality(m);
  EXPECT_NEAR(q.area, d.area(), 1e-9 * d.area());
  EXPECT_GT(q.min_angle, 30.0);
  EXPECT_LT(q.max_angle, 150.0);
  EXPECT_LT(q.max_edge, 2.0 * 1.2);
  const std::vector<Vec2> surface = surface_of(d);
  ASSERT_EQ(surface.size(), 701u);
  // The top boundary edges: their nodes on the profile, and every profile vertex a node.
  const auto boundary = check_conforming(m, d, 1e-9);
  std::set<std::int32_t> top;
  for (const auto& [a, b] : boundary)
    if (at(m, a).y > -199.0 && at(m, b).y > -199.0 && std::fabs(at(m, a).x - at(m, b).x) > 1e-9) {
      top.insert(a);
      top.insert(b);
    }
  EXPECT_GE(top.size(), surface.size());
  for (const std::int32_t n : top) EXPECT_LT(polyline_distance(at(m, n), surface), 1e-9);
  std::size_t on_vertex = 0;
  for (const Vec2& v : surface)
    for (const std::int32_t n : top)
      if (norm(at(m, n) - v) < 1e-9) {
        ++on_vertex;
        break;
      }
  EXPECT_EQ(on_vertex, surface.size());
}

/// For a profile domain meshed with fewer elements than profile segments: every top node lies
/// on the profile, top edges are at most h long, and the area differs from the domain's by at
/// most the chord bound: the sum over top edges of length x the largest distance of the profile
/// vertices under it from the edge. Returns that bound.
double check_chords(const QuadMesh& m, const geometry::Domain& d, double h, std::size_t min_top) {
  const std::vector<Vec2> surface = surface_of(d);
  const auto boundary = check_conforming(m, d, 0.05 * h);  // top edges are chords
  const double y_below = d.ymin + 1e-6 * (d.ymax - d.ymin);
  double bound = 0.0;
  std::size_t n_top = 0;
  for (const auto& [ia, ib] : boundary) {
    Vec2 a = at(m, ia), b = at(m, ib);
    if (a.y < y_below || b.y < y_below || std::fabs(a.x - b.x) < 1e-9) continue;
    ++n_top;
    if (a.x > b.x) std::swap(a, b);
    EXPECT_LT(polyline_distance(a, surface), 1e-9);
    EXPECT_LT(polyline_distance(b, surface), 1e-9);
    EXPECT_LE(norm(b - a), h * (1 + 1e-9));
    double dev = 0.0;
    for (const Vec2& v : surface)
      if (v.x > a.x && v.x < b.x) dev = std::max(dev, segment_distance(v, a, b));
    bound += norm(b - a) * dev;
  }
  const mesher::MeshQuality q = mesher::mesh_quality(m);
  std::printf("[mesher]   %zu top edges on %zu profile segments, area error %.4g m^2, chord bound "
              "%.4g m^2 (%.2g of the area)\n",
              n_top, surface.size() - 1, std::fabs(q.area - d.area()), bound, bound / d.area());
  EXPECT_GE(n_top, min_top);
  EXPECT_LE(std::fabs(q.area - d.area()), bound + 1e-9 * d.area());
  return bound;
}

TEST(Mesher, CoarseHillCutsVerticesByChordsWithinTheBound) {
  // h = 5 m > the 2 m vertex spacing: the nodes lie on the profile at equal arc-length steps.
  const geometry::Domain d = hill_domain(-100.0);
  const QuadMesh m = mesher::mesh_domain(d, options(5.0));
  print_quality("Gaussian hill (paper_fig7), h = 5 m", m);
  EXPECT_EQ(m.n_elements(), 284u * 30u);  // ceil(arc 1417.6 m / 5), ceil(150 m / 5)
  const double bound = check_chords(m, d, 5.0, 284);
  EXPECT_LT(bound, 1e-4 * d.area());
  EXPECT_GT(mesher::mesh_quality(m).min_angle, 30.0);
}

TEST(Mesher, RealTerrainProfiles) {
  // samples/terrain: 75 m DEM samples, steep escarpment. Linear at h = 25 m: a node on every
  // sample, the area exact; spline resampled at 5 m, h = 10 m: chords.
  geometry::ProfileDomainSpec spec;
  spec.file = std::string(HPMSEIS_SOURCE_DIR) + "/samples/terrain/jacksboro_crossmtn.csv";
  spec.bottom = -1500.0;
  spec.spacing = 10.0;
  const geometry::Domain linear = geometry::make_profile_domain(spec, {});
  const QuadMesh m = mesher::mesh_domain(linear, options(25.0));
  print_quality("jacksboro_crossmtn (linear), h = 25 m", m);
  const mesher::MeshQuality q = mesher::mesh_quality(m);
  EXPECT_NEAR(q.area, linear.area(), 1e-9 * linear.area());
  EXPECT_GT(q.min_angle, 20.0);
  spec.interpolation = geometry::Interpolation::spline;
  const geometry::Domain spline = geometry::make_profile_domain(spec, {});
  const QuadMesh ms = mesher::mesh_domain(spline, options(10.0));
  print_quality("jacksboro_crossmtn (spline at 5 m), h = 10 m", ms);
  EXPECT_LT(check_chords(ms, spline, 10.0, 630), 1e-5 * spline.area());  // ceil(arc / h) top edges
  EXPECT_GT(mesher::mesh_quality(ms).min_angle, 20.0);
}

TEST(Mesher, ProfileWithTwoInterfacesIsThreeConformingLayers) {
  std::string surface = "distance,elevation\n", soil = "x,y\n", clay = "x,y\n";
  for (int k = 0; k <= 60; ++k) {
    const double x = 10.0 * k;
    surface += std::to_string(x) + "," + std::to_string(20.0 * std::sin(M_PI * x / 300.0)) + "\n";
  }
  for (int k = -1; k <= 13; ++k) {  // starts left of the domain: cut at its side
    const double x = 50.0 * k;
    soil += std::to_string(x) + "," + std::to_string(-40.0 + 8.0 * std::cos(M_PI * x / 200.0)) + "\n";
  }
  clay += "0,-120\n230,-90\n600,-140\n";
  geometry::ProfileDomainSpec spec;
  spec.file = write("sine.csv", surface);
  spec.bottom = -250.0;
  spec.spacing = 1.0;
  const geometry::Domain d = geometry::make_profile_domain(
      spec, {{write("soil.csv", soil), {}, "soil"}, {write("clay.csv", clay), {}, "clay"}});
  const std::vector<std::string> mats = {"sediment", "soil", "clay"};
  const QuadMesh m = mesher::mesh_domain(d, options(5.0, mats));
  print_quality("sine profile, two interfaces, h = 5 m", m);
  EXPECT_NE(m.description.find("3 layer(s)"), std::string::npos) << m.description;
  std::vector<std::size_t> count(3, 0);
  for (std::size_t e = 0; e < m.n_elements(); ++e) {
    const std::string name = d.material_at(centre(m, e));
    const std::int32_t expected = name.empty() ? 0 : (name == "soil" ? 1 : 2);
    ASSERT_EQ(m.material[e], expected) << "element " << e << " at " << centre(m, e).x << ", "
                                       << centre(m, e).y;
    ++count[static_cast<std::size_t>(m.material[e])];
  }
  for (std::size_t k = 0; k < 3; ++k) EXPECT_GT(count[k], 100u) << mats[k];
  check_conforming(m, d, 1e-9);
  // Every interface vertex inside the domain is a mesh node (the layers share the curves).
  for (const auto& i : d.interfaces)
    for (const Vec2& v : i.line) {
      if (v.x <= d.xmin || v.x >= d.xmax) continue;
      double best = INFINITY;
      for (std::size_t n = 0; n < m.n_nodes(); ++n) best = std::min(best, norm(at(m, static_cast<std::int32_t>(n)) - v));
      EXPECT_LT(best, 1e-9) << i.origin << " vertex " << v.x;
    }
  const mesher::MeshQuality q = mesher::mesh_quality(m);
  EXPECT_NEAR(q.area, d.area(), 1e-9 * d.area());
  EXPECT_GT(q.min_angle, 30.0);
  // Same mesh every time.
  const QuadMesh again = mesher::mesh_domain(d, options(5.0, mats));
  EXPECT_EQ(again.x, m.x);
  EXPECT_EQ(again.y, m.y);
  EXPECT_EQ(again.quads, m.quads);
  EXPECT_EQ(again.material, m.material);
}

TEST(Mesher, NearVerticalCliffFallsBackToAnUnstructuredMesh) {
  // A 30 m cliff over 0.5 m: the transfinite patch's columns fan out from the many nodes on it
  // and fold, at any element size. The layers are meshed unstructured instead, with the
  // materials and the interface as in the structured mesh.
  geometry::ProfileDomainSpec spec;
  spec.file = write("cliff.csv", "0,0\n200,0\n200.5,30\n400,30\n");
  spec.bottom = -200.0;
  spec.spacing = 1.0;
  const geometry::Domain d =
      geometry::make_profile_domain(spec, {{write("cliff_layer.csv", "0,-60\n400,-80\n"), {}, "rock"}});
  const std::vector<std::string> mats = {"soil", "rock"};
  for (const double h : {4.0, 2.0}) {
    const QuadMesh m = mesher::mesh_domain(d, options(h, mats));
    print_quality(h == 4.0 ? "cliff, h = 4 m" : "cliff, h = 2 m", m);
    EXPECT_EQ(m.description.rfind("unstructured recombined, 2 layer(s)", 0), 0u) << m.description;
    EXPECT_NE(m.description.find("the structured mesh folded near (19"), std::string::npos)
        << m.description;
    EXPECT_TRUE(mesher::mesh_is_valid(m));
    EXPECT_NEAR(mesher::mesh_quality(m).area, d.area(), 1e-9 * d.area());
    check_conforming(m, d, 1e-9);
    for (std::size_t e = 0; e < m.n_elements(); ++e)
      ASSERT_EQ(m.material[e], d.material_at(centre(m, e)).empty() ? 0 : 1) << "element " << e;
    // The cliff's corners are mesh nodes: the free surface is followed exactly.
    for (const Vec2 corner : {Vec2{200.0, 0.0}, Vec2{200.5, 30.0}}) {
      double best = INFINITY;
      for (std::size_t n = 0; n < m.n_nodes(); ++n)
        best = std::min(best, norm(at(m, static_cast<std::int32_t>(n)) - corner));
      EXPECT_LT(best, 1e-9) << corner.x;
    }
    const QuadMesh again = mesher::mesh_domain(d, options(h, mats));
    EXPECT_EQ(again.quads, m.quads);
    EXPECT_EQ(again.x, m.x);
  }
}

TEST(Mesher, GmshModelIsRecombinedIntoQuadsWithItsMaterials) {
  const std::vector<std::string> mats = {"rock", "sediment"};
  const geometry::Domain d = geometry::read_gmsh_domain(two_layers_geo(), mats, 1.0);
  MeshOptions o = options(10.0, mats);
  o.gmsh_file = two_layers_geo();
  const auto t0 = std::chrono::steady_clock::now();
  const QuadMesh m = mesher::mesh_domain(d, o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print_quality("samples/gmsh/two_layers.geo, h = 10 m", m);
  std::printf("[mesher] two_layers.geo: %.3f s, %.3g elements/s\n", s, m.n_elements() / s);
  EXPECT_FALSE(m.structured);
  EXPECT_NE(m.description.find("unstructured"), std::string::npos);
  ASSERT_EQ(m.quads.size(), 4 * m.n_elements());
  EXPECT_GT(m.n_elements(), 3000u);
  // No unused node.
  std::vector<char> used(m.n_nodes(), 0);
  for (const std::int32_t n : m.quads) used[static_cast<std::size_t>(n)] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 1), static_cast<long>(m.n_nodes()));
  // Materials from the physical surface names, matching the domain's regions.
  std::size_t sediment = 0, mismatch = 0;
  for (std::size_t e = 0; e < m.n_elements(); ++e) {
    const std::string name = d.material_at(centre(m, e));
    mismatch += m.material[e] != (name == "sediment" ? 1 : 0);
    sediment += m.material[e] == 1;
  }
  EXPECT_EQ(mismatch, 0u);
  EXPECT_GT(sediment, 200u);
  EXPECT_LT(sediment, m.n_elements() / 5);
  // The splines are meshed with chords: the area agrees to the chord error.
  const mesher::MeshQuality q = mesher::mesh_quality(m);
  std::printf("[mesher] two_layers.geo: area %.6f m^2, domain %.6f m^2, relative difference %.2g\n",
              q.area, d.area(), (q.area - d.area()) / d.area());
  EXPECT_NEAR(q.area, d.area(), 1e-4 * d.area());
  EXPECT_GT(q.min_angle, 20.0);
  EXPECT_LT(q.max_angle, 170.0);
  check_conforming(m, d, 0.5);
  // Same mesh every time.
  const QuadMesh again = mesher::mesh_domain(d, o);
  EXPECT_EQ(again.x, m.x);
  EXPECT_EQ(again.quads, m.quads);
  EXPECT_EQ(again.material, m.material);
}

TEST(Mesher, GmshModelWithAnOddBoundaryIsSubdividedIntoQuads) {
  // 3 x 3 boundary edges: blossom full-quad would throw inside gmsh's OpenMP region (and end the
  // program) on a curve with an odd number of segments, and a quad mesh cannot have an odd
  // number of boundary edges: the mesher meshes coarser and subdivides every element into quads.
  const std::string geo = write("odd.geo",
                                "Point(1) = {0, -100, 0};\nPoint(2) = {120, -100, 0};\n"
                                "Point(3) = {40, 0, 0};\nLine(1) = {1, 2};\nLine(2) = {2, 3};\n"
                                "Line(3) = {3, 1};\nTransfinite Curve{1, 2, 3} = 4;\n"
                                "Curve Loop(1) = {1, 2, 3};\nPlane Surface(1) = {1};\n"
                                "Physical Curve(\"free_surface\") = {2};\n"
                                "Physical Curve(\"absorbing\") = {1, 3};\n"
                                "Physical Surface(\"rock\") = {1};\n");
  const geometry::Domain d = geometry::read_gmsh_domain(geo, {"rock"}, 1.0);
  MeshOptions o = options(20.0);
  o.gmsh_file = geo;
  const QuadMesh m = mesher::mesh_domain(d, o);
  print_quality("odd-boundary triangle .geo, h = 20 m", m);
  EXPECT_NE(m.description.find("subdivided"), std::string::npos) << m.description;
  ASSERT_EQ(m.quads.size(), 4 * m.n_elements());
  EXPECT_GT(m.n_elements(), 10u);
  EXPECT_NEAR(mesher::mesh_quality(m).area, d.area(), 1e-9 * d.area());
  check_conforming(m, d, 1e-9);
}

TEST(Mesher, GmshModelThroughput) {
  const std::vector<std::string> mats = {"rock", "sediment"};
  const geometry::Domain d = geometry::read_gmsh_domain(two_layers_geo(), mats, 1.0);
  MeshOptions o = options(2.5, mats);
  o.gmsh_file = two_layers_geo();
  const auto t0 = std::chrono::steady_clock::now();
  const QuadMesh m = mesher::mesh_domain(d, o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print_quality("samples/gmsh/two_layers.geo, h = 2.5 m", m);
  std::printf("[mesher] two_layers.geo at h = 2.5 m: %.3f s, %.3g elements/s\n", s, m.n_elements() / s);
  const mesher::MeshQuality q = mesher::mesh_quality(m);
  EXPECT_GT(m.n_elements(), 80000u);
  EXPECT_NEAR(q.area, d.area(), 1e-5 * d.area());
  EXPECT_GT(q.min_angle, 30.0);
  EXPECT_LT(q.max_edge, 2.0 * 2.5);
}

TEST(Mesher, MshFileQuadsAreUsedAndTrianglesRefused) {
  // Meshes of two_layers.geo saved by gmsh itself: triangles, and recombined quads.
  const std::string tri = (hpmseis::testing::scratch_dir("mesher") / "tri.msh").string();
  const std::string quad = (hpmseis::testing::scratch_dir("mesher") / "quad.msh").string();
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.NumThreads", 1);
  gmsh::open(two_layers_geo());
  gmsh::option::setNumber("Mesh.MeshSizeMax", 20.0);
  gmsh::option::setNumber("Mesh.Algorithm", 6);
  gmsh::model::mesh::generate(2);
  gmsh::write(tri);
  gmsh::model::mesh::clear();
  gmsh::option::setNumber("Mesh.RecombineAll", 1);
  gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", 1);
  gmsh::model::mesh::generate(2);
  gmsh::write(quad);
  gmsh::finalize();

  geometry::Domain d;
  d.type = "gmsh";
  MeshOptions o = options(20.0, {"rock", "sediment"});
  o.gmsh_file = tri;
  const std::string msg = error_of([&] { mesher::mesh_domain(d, o); });
  EXPECT_NE(msg.find("Triangle"), std::string::npos) << msg;
  EXPECT_NE(msg.find("remesh with recombination"), std::string::npos) << msg;
  o.gmsh_file = quad;
  const QuadMesh m = mesher::mesh_domain(d, o);
  print_quality("two_layers quads from a .msh", m);
  EXPECT_GT(m.n_elements(), 500u);
  EXPECT_GT(std::count(m.material.begin(), m.material.end(), 1), 10);
  const geometry::Domain dg = geometry::read_gmsh_domain(two_layers_geo(), {"rock", "sediment"}, 1.0);
  EXPECT_NEAR(mesher::mesh_quality(m).area, dg.area(), 1e-3 * dg.area());
}

TEST(Mesher, RefusesBadInput) {
  const geometry::Domain box = geometry::make_box({0.0, 100.0, -50.0, 0.0, {}});
  for (const double h : {0.0, -1.0, std::nan("")})
    EXPECT_NE(error_of([&] { mesher::mesh_domain(box, options(h)); }).find("must be a positive"),
              std::string::npos);
  EXPECT_NE(error_of([&] { mesher::mesh_domain(box, options(1e-4)); }).find("use a larger element size"),
            std::string::npos);

  // Crossing and touching interfaces, an interface short of the right side, an unknown material.
  geometry::Domain d = box;
  d.interfaces = {{{{0, -10}, {100, -40}}, "soil", "a.csv"}, {{{0, -30}, {100, -20}}, "soil", "b.csv"}};
  std::string msg = error_of([&] { mesher::mesh_domain(d, options(5.0, {"rock", "soil"})); });
  EXPECT_NE(msg.find("crosses"), std::string::npos) << msg;
  EXPECT_NE(msg.find("a.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("b.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("x = 50 m (y = -25 m)"), std::string::npos) << msg;
  d.interfaces = {{{{0, -10}, {50, -20}, {100, -10}}, "soil", "a.csv"},
                  {{{0, -30}, {50, -20}, {100, -30}}, "soil", "b.csv"}};
  msg = error_of([&] { mesher::mesh_domain(d, options(5.0, {"rock", "soil"})); });
  EXPECT_NE(msg.find("touches"), std::string::npos) << msg;
  d.interfaces = {{{{0, -10}, {60, -10}}, "soil", "short.csv"}};
  msg = error_of([&] { mesher::mesh_domain(d, options(5.0, {"rock", "soil"})); });
  EXPECT_NE(msg.find("short.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("extend it to both ends"), std::string::npos) << msg;
  d.interfaces = {{{{0, -10}, {100, 5}}, "soil", "high.csv"}};
  msg = error_of([&] { mesher::mesh_domain(d, options(5.0, {"rock", "soil"})); });
  EXPECT_NE(msg.find("crosses the top of the domain"), std::string::npos) << msg;
  d.interfaces = {{{{0, -10}, {100, -10}}, "granite", "g.csv"}};
  msg = error_of([&] { mesher::mesh_domain(d, options(5.0, {"rock", "soil"})); });
  EXPECT_NE(msg.find("'granite'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("g.csv"), std::string::npos) << msg;
  EXPECT_NO_THROW(mesher::mesh_domain(d, options(5.0, {"rock", "granite"})));

  // A gmsh physical surface that is not a scene material; a missing file.
  geometry::Domain g;
  g.type = "gmsh";
  MeshOptions o = options(20.0, {"rock"});
  o.gmsh_file = two_layers_geo();
  msg = error_of([&] { mesher::mesh_domain(g, o); });
  EXPECT_NE(msg.find("'sediment'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("surface 2"), std::string::npos) << msg;
  o.gmsh_file = "/nonexistent/model.geo";
  EXPECT_NE(error_of([&] { mesher::mesh_domain(g, o); }).find("cannot open"), std::string::npos);
  o.gmsh_file.clear();
  EXPECT_NE(error_of([&] { mesher::mesh_domain(g, o); }).find("no gmsh_file"), std::string::npos);
}

TEST(Mesher, CheckMeshRefusesInvertedAndReflexElements) {
  QuadMesh m;
  m.x = {0, 1, 1, 0, 0.8};
  m.y = {0, 0, 1, 1, 0.2};
  m.quads = {0, 1, 2, 3};
  m.material = {0};
  EXPECT_NO_THROW(mesher::check_mesh(m, "t"));
  m.quads = {0, 3, 2, 1};  // clockwise
  EXPECT_NE(error_of([&] { mesher::check_mesh(m, "t"); }).find("element 0"), std::string::npos);
  m.quads = {0, 1, 2, 4};  // reflex corner at (0.8, 0.2)
  const std::string msg = error_of([&] { mesher::check_mesh(m, "t"); });
  EXPECT_NE(msg.find("reflex"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(0.8, 0.2)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("smaller element size"), std::string::npos) << msg;
  const mesher::MeshQuality q = mesher::mesh_quality(QuadMesh{{0, 2, 2, 0}, {0, 0, 1, 1}, {0, 1, 2, 3}, {0}, "", false});
  EXPECT_DOUBLE_EQ(q.area, 2.0);
  EXPECT_DOUBLE_EQ(q.max_aspect, 2.0);
  EXPECT_DOUBLE_EQ(q.min_edge, 1.0);
  EXPECT_DOUBLE_EQ(q.max_edge, 2.0);
  EXPECT_NEAR(q.min_angle, 90.0, 1e-12);
}

TEST(Mesher, MillionElementBoxThroughput) {
  const geometry::Domain d = geometry::make_box({0.0, 1000.0, -1000.0, 0.0, {}});
  const auto t0 = std::chrono::steady_clock::now();
  const QuadMesh m = mesher::mesh_domain(d, options(1.0));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(m.n_elements(), 1000000u);
  EXPECT_EQ(m.n_nodes(), 1001u * 1001u);
  const auto t1 = std::chrono::steady_clock::now();
  const mesher::MeshQuality q = mesher::mesh_quality(m);
  const double sq = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::printf("[mesher] 1e6-element box: mesh_domain %.3f s (%.3g elements/s), mesh_quality %.3f s\n",
              s, m.n_elements() / s, sq);
  EXPECT_NEAR(q.area, 1e6, 1e-9 * 1e6);
  EXPECT_NEAR(q.min_edge, 1.0, 1e-9);
  EXPECT_NEAR(q.max_edge, 1.0, 1e-9);
}
