// Geometry and particlizer: profile and gmsh readers, CGAL validation, the lattice fill (area,
// inside, surface flags), the conforming surface, and the equivalence profile = .geo.
#include <gmsh.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "core/error.hpp"
#include "geometry/gmsh_domain.hpp"
#include "geometry/profile.hpp"
#include "geometry/validate.hpp"
#include "particlizer/conforming.hpp"
#include "particlizer/fitted_surface.hpp"
#include "particlizer/lattice_fill.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;
using geometry::BoundaryKind;

namespace {

std::string write(const std::string& name, const std::string& text) {
  return hpmseis::testing::write_temp_file("geometry", name, text);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

/// A hill with steep flanks (up to 60 degrees) on a 400 m wide profile.
std::string steep_profile() {
  std::string s = "# steep test profile\ndistance,elevation\n";
  for (int k = 0; k <= 80; ++k) {
    const double x = 5.0 * k;
    const double y = x < 150 || x > 250 ? 0.0 : 80.0 * std::sin(M_PI * (x - 150) / 100.0);
    s += std::to_string(x) + "," + std::to_string(y) + "\n";
  }
  return s;
}

geometry::Domain profile_domain(const std::string& file, double bottom, double h) {
  geometry::ProfileDomainSpec spec;
  spec.file = file;
  spec.bottom = bottom;
  spec.spacing = h;
  return geometry::make_profile_domain(spec, {});
}

particles::LatticeSpec spec_for(double h, particles::SurfaceMode mode) {
  particles::LatticeSpec s(h, 0);
  s.surface = mode;
  s.material_names = {"rock", "soil"};
  return s;
}

}  // namespace

TEST(Profile, ReadsCsvWhitespaceHeadersCommentsColumnsAndKilometres) {
  const std::string csv = write("p1.csv", "# a comment\ndistance,elevation\n0,10\n5.5,12 # tail\n\n11,9\n");
  const auto p = geometry::read_profile(csv, {});
  ASSERT_EQ(p.points.size(), 3u);
  EXPECT_DOUBLE_EQ(p.points[1].x, 5.5);
  EXPECT_DOUBLE_EQ(p.points[1].y, 12.0);
  EXPECT_EQ(p.lines[2], 6u);
  // gmt project | gmt grdtrack: lon lat distance(km) z, whitespace separated
  const std::string gmt = write("p2.txt", "-84.1 36.2 0 310\n-84.09 36.2 0.9 320.5\n-84.08 36.2 1.8 300\n");
  geometry::ProfileFormat f;
  f.distance_column = 3;
  f.elevation_column = 4;
  f.distance_scale = 1000.0;
  const auto q = geometry::read_profile(gmt, f);
  ASSERT_EQ(q.points.size(), 3u);
  EXPECT_DOUBLE_EQ(q.points[2].x, 1800.0);
  EXPECT_DOUBLE_EQ(q.points[1].y, 320.5);
}

TEST(Profile, BadProfilesNameTheFileAndLine) {
  auto err = [&](const std::string& name, const std::string& text) {
    const std::string f = write(name, text);
    return error_of([&] { geometry::read_profile(f, {}); });
  };
  EXPECT_NE(err("b1.csv", "0,1\n1,nan\n2,3\n").find("b1.csv:2: distance 1 and elevation nan must be finite"), std::string::npos);
  EXPECT_NE(err("b2.csv", "0,1\n1,2\n1,3\n").find("b2.csv:3: distance 1 m is equal to the previous"), std::string::npos);
  EXPECT_NE(err("b3.csv", "0,1\n2,2\n1,3\n").find("b3.csv:3: distance 1 m is smaller than the previous"), std::string::npos);
  EXPECT_NE(err("b4.csv", "distance,elevation\n0,1\n").find("1 data point(s); a profile needs at least 2"), std::string::npos);
  EXPECT_NE(err("b5.csv", "0,1\n1,abc\n").find("b5.csv:2: 'abc' is not a number"), std::string::npos);
  EXPECT_NE(err("b6.csv", "0,1\n1\n").find("b6.csv:2: 1 column(s), but column 2 is needed"), std::string::npos);
  EXPECT_NE(err("b7.csv", "0,1\n1,inf\n").find("must be finite"), std::string::npos);
  EXPECT_NE(error_of([] { geometry::read_profile("/nonexistent/x.csv", {}); }).find("cannot open"), std::string::npos);
}

TEST(Profile, DomainChecksBottomResolutionAndInterfaces) {
  const std::string f = write("d1.csv", steep_profile());
  EXPECT_NE(error_of([&] { profile_domain(f, 10.0, 1.0); }).find("domain.bottom = 10 m is not below the terrain"),
            std::string::npos);
  EXPECT_NE(error_of([&] { profile_domain(f, -5.0, 4.0); }).find("particles.spacing = 4 m is too coarse"),
            std::string::npos);
  // An interface that rises through the hill crosses the free surface.
  const std::string bad = write("i1.csv", "0,-20\n200,60\n400,-20\n");
  geometry::ProfileDomainSpec spec;
  spec.file = f;
  spec.bottom = -100.0;
  spec.spacing = 2.0;
  const std::string msg = error_of([&] { geometry::make_profile_domain(spec, {{bad, {}, "soil"}}); });
  EXPECT_NE(msg.find("i1.csv: the interface segment from (0, -20) to (200, 60) m crosses the free surface at "),
            std::string::npos) << msg;
  // A vertex above the terrain is named by its line.
  const std::string above = write("i2.csv", "0,-20\n180,-20\n200,90\n220,-20\n400,-20\n");
  EXPECT_NE(error_of([&] { geometry::make_profile_domain(spec, {{above, {}, "soil"}}); })
                .find("i2.csv:3: the interface at distance 200 m is at 90 m, not below the free surface (80 m there)"),
            std::string::npos);
  const std::string short_if = write("i3.csv", "10,-20\n400,-20\n");
  EXPECT_NE(error_of([&] { geometry::make_profile_domain(spec, {{short_if, {}, "soil"}}); })
                .find("extend it to both ends"),
            std::string::npos);
}

TEST(Validate, RejectsSelfIntersectionsOverlapsAndGaps) {
  geometry::Domain d;
  d.outer = {{0, 0}, {10, 0}, {0, 10}, {10, 10}};  // a bow tie
  geometry::tag_boundary(d, [](std::size_t k, std::size_t) {
    geometry::BoundarySegment s;
    s.origin = "edge " + std::to_string(k);
    return s;
  });
  EXPECT_NE(error_of([&] { geometry::validate(d); }).find("is not a simple polygon: the edge at edge 1 crosses the edge at edge 3"),
            std::string::npos);
  d.outer = {{0, 0}, {0, 10}, {10, 10}, {10, 0}};  // clockwise
  EXPECT_NE(error_of([&] { geometry::validate(d); }).find("oriented clockwise"), std::string::npos);
  d.outer = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  d.holes = {{{2, 2}, {2, 11}, {4, 4}}};  // pokes out
  geometry::tag_boundary(d, [](std::size_t, std::size_t) { return geometry::BoundarySegment{}; });
  EXPECT_NE(error_of([&] { geometry::validate(d); }).find("touches or crosses"), std::string::npos);
  d.holes.clear();
  geometry::tag_boundary(d, [](std::size_t, std::size_t) { return geometry::BoundarySegment{}; });
  d.regions = {{"rock", {{0, 0}, {10, 0}, {10, 6}, {0, 6}}, {}, "region A"},
               {"soil", {{0, 5}, {10, 5}, {10, 10}, {0, 10}}, {}, "region B"}};
  EXPECT_NE(error_of([&] { geometry::validate(d); }).find("region A and region B overlap (10 m^2 in common)"),
            std::string::npos);
  d.regions[1].outer = {{0, 6}, {10, 6}, {10, 9}, {0, 9}};
  EXPECT_NE(error_of([&] { geometry::validate(d); }).find("cover 90 m^2 of the 100 m^2 domain"),
            std::string::npos);
  d.regions[1].outer = {{0, 6}, {10, 6}, {10, 10}, {0, 10}};
  EXPECT_NO_THROW(geometry::validate(d));
}

TEST(Fill, FittedSurfacePutsEveryColumnTopHalfASpacingBelowTheSurface) {
  const double h = 1.0;
  const geometry::Domain d = profile_domain(write("fit1.csv", steep_profile()), -40.0, h);
  particles::FillReport rep;
  const particles::ParticleSet stair = particles::fill_lattice(d, spec_for(h, particles::SurfaceMode::staircase));
  const particles::ParticleSet fit = particles::fill_lattice(d, spec_for(h, particles::SurfaceMode::fitted), &rep);
  ASSERT_EQ(fit.size(), stair.size()) << "the fit moves particles, it neither adds nor removes any";
  std::map<long, std::vector<std::size_t>> columns;
  for (std::size_t i = 0; i < fit.size(); ++i) {
    ASSERT_EQ(fit.x[i], stair.x[i]) << "particles move vertically only";
    columns[std::lround(fit.x[i] / h - 0.5)].push_back(i);
  }
  double largest_move = 0;
  for (const auto& [c, m] : columns) {
    double s;
    ASSERT_TRUE(d.free_surface_height(fit.x[m.back()], s));
    EXPECT_NEAR(fit.y[m.back()], s - 0.5 * h, 1e-9 * h) << "column " << c;
    // Bottom-up order kept; the top kRigidRows keep the lattice spacing, and below them it
    // stays within h -+ h / (2 (kFitRows - kRigidRows + 1)).
    const double fade = 0.5 / (particles::kFitRows - particles::kRigidRows + 1);
    for (std::size_t k = 1; k < m.size(); ++k) {
      const double gap = fit.y[m[k]] - fit.y[m[k - 1]];
      if (k + particles::kRigidRows > m.size()) {  // between two of the top kRigidRows
        ASSERT_NEAR(gap, h, 1e-9 * h) << "column " << c;
        continue;
      }
      ASSERT_GE(gap, h * (1.0 - fade) - 1e-12) << "column " << c;
      ASSERT_LE(gap, h * (1.0 + fade) + 1e-12) << "column " << c;
    }
    // Deeper than kFitRows below the top nothing moved.
    for (std::size_t k = 0; k + particles::kFitRows < m.size(); ++k)
      ASSERT_EQ(fit.y[m[k]], stair.y[m[k]]) << "column " << c;
    for (std::size_t i : m) largest_move = std::max(largest_move, std::fabs(fit.y[i] - stair.y[i]));
  }
  EXPECT_GT(largest_move, 0.4 * h) << "the flanks cross the lattice rows at every height";
  EXPECT_LE(largest_move, 0.5 * h);
  EXPECT_DOUBLE_EQ(rep.max_fit_shift, largest_move);

  // A box's top lies on the lattice: the fit changes nothing, to the last bit.
  const geometry::Domain box = geometry::make_box({0.0, 40.0, -30.0, 0.0, {"left", "right", "bottom"}});
  const particles::ParticleSet b0 = particles::fill_lattice(box, spec_for(h, particles::SurfaceMode::staircase));
  particles::FillReport brep;
  const particles::ParticleSet b1 = particles::fill_lattice(box, spec_for(h, particles::SurfaceMode::fitted), &brep);
  ASSERT_EQ(b0.size(), b1.size());
  EXPECT_EQ(brep.n_fitted_columns, 0u);
  for (std::size_t i = 0; i < b0.size(); ++i) {
    ASSERT_EQ(b0.x[i], b1.x[i]);
    ASSERT_EQ(b0.y[i], b1.y[i]);
    ASSERT_EQ(b0.volume[i], b1.volume[i]);
    ASSERT_EQ(b0.flags[i], b1.flags[i]);
  }
}

TEST(Fill, StaircaseAndConformingAreasInsideAndSurfaceFlags) {
  const double h = 1.0;
  const geometry::Domain d = profile_domain(write("f1.csv", steep_profile()), -40.0, h);
  const double area = d.area();
  const double perimeter = d.boundary_length(BoundaryKind::free) + d.boundary_length(BoundaryKind::absorbing);
  for (auto mode : {particles::SurfaceMode::staircase, particles::SurfaceMode::conforming,
                    particles::SurfaceMode::fitted}) {
    particles::FillReport rep;
    const particles::ParticleSet ps = particles::fill_lattice(d, spec_for(h, mode), &rep);
    const double err = std::fabs(ps.total_volume() - area) / area;
    if (mode == particles::SurfaceMode::conforming) {
      EXPECT_LT(err, 1e-3) << "conforming";
      EXPECT_LT(err, 1e-9) << "conforming: the clipped Voronoi cells tile the domain";
      EXPECT_GT(rep.n_surface_particles, 200u);
    } else if (mode == particles::SurfaceMode::fitted) {
      // Column strips from the bottom up to the surface: they tile the domain (400 m wide, a
      // whole number of spacings).
      EXPECT_LT(err, 1e-9) << "fitted";
      EXPECT_GT(rep.n_fitted_columns, 80u) << "the two flanks (100 columns) are off the lattice";
    } else {
      // Each cell the boundary crosses is at most h^2 wrong, and there are at most
      // ~2 perimeter / h of them: |N h^2 - A| <= 2 perimeter h.
      EXPECT_LT(std::fabs(ps.total_volume() - area), 2.0 * perimeter * h) << "staircase";
      std::printf("staircase area error %.4f %% (bound %.2f %%)\n", 100 * err, 100 * 2 * perimeter * h / area);
    }
    // Every particle inside the solid; surface particles on its boundary (to round-off).
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (ps.flags[i] & particles::kOnSurface)
        ASSERT_LT(d.nearest_boundary(ps.position(i), BoundaryKind::free).distance, 1e-9) << i;
      else
        ASSERT_TRUE(d.contains(ps.position(i))) << i;
    }
    // Surface flags: exactly the particles within one spacing of the free surface.
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const double dist = d.nearest_boundary(ps.position(i), BoundaryKind::free).distance;
      ASSERT_EQ(bool(ps.flags[i] & particles::kFreeSurface), dist <= h) << i << " at distance " << dist;
      if (dist <= h) {
        EXPECT_NEAR(ps.surface_distance[i], dist, 1e-9);
        EXPECT_NEAR(std::hypot(ps.normal_x[i], ps.normal_y[i]), 1.0, 1e-9);
      }
    }
    // Neighbourhoods are sound (the solver would reject A_i with cond > 1e3).
    std::vector<int> count;
    std::vector<double> cond;
    particles::neighbourhood_quality(ps, 1.9 * h, WeightFunction::mps, count, cond);
    for (std::size_t i = 0; i < ps.size(); ++i) ASSERT_LE(cond[i], 1e3) << i;
  }
  // None outside: the staircase fill keeps every lattice point inside, and only those.
  const particles::ParticleSet ps = particles::fill_lattice(d, spec_for(h, particles::SurfaceMode::staircase));
  std::size_t inside = 0;
  for (double y = d.ymin + 0.5 * h; y < d.ymax; y += h)
    for (double x = d.xmin + 0.5 * h; x < d.xmax; x += h) inside += d.contains({x, y}) ? 1 : 0;
  EXPECT_EQ(ps.size(), inside);
}

TEST(Fill, LayersAssignMaterialsBelowInterfaces) {
  const std::string f = write("l1.csv", "0,0\n100,0\n");
  const std::string i = write("l1i.csv", "0,-30\n100,-10\n");
  geometry::ProfileDomainSpec spec;
  spec.file = f;
  spec.bottom = -60.0;
  spec.spacing = 1.0;
  const geometry::Domain d = geometry::make_profile_domain(spec, {{i, {}, "soil"}});
  const particles::ParticleSet ps = particles::fill_lattice(d, spec_for(1.0, particles::SurfaceMode::staircase));
  std::size_t soil = 0;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const double yi = -30.0 + 0.2 * ps.x[k];
    ASSERT_EQ(ps.material[k], ps.y[k] < yi ? 1 : 0) << k;
    soil += ps.material[k] == 1;
  }
  EXPECT_NEAR(static_cast<double>(soil), 100.0 * (60.0 - 20.0), 100.0);
}

TEST(Gmsh, GeoModelEqualsTheSameProfile) {
  // The profile's polygon written as a .geo with straight lines gives the same particles.
  const std::string prof = write("g1.csv", steep_profile());
  const geometry::Domain dp = profile_domain(prof, -40.0, 1.0);
  std::string geo;
  for (std::size_t k = 0; k < dp.outer.size(); ++k)
    geo += "Point(" + std::to_string(k + 1) + ") = {" + std::to_string(dp.outer[k].x) + ", " +
           std::to_string(dp.outer[k].y) + ", 0};\n";
  std::string loop, free_c, abs_c;
  for (std::size_t k = 0; k < dp.outer.size(); ++k) {
    geo += "Line(" + std::to_string(k + 1) + ") = {" + std::to_string(k + 1) + ", " +
           std::to_string((k + 1) % dp.outer.size() + 1) + "};\n";
    loop += (k ? ", " : "") + std::to_string(k + 1);
    std::string& group = dp.boundary[k].kind == BoundaryKind::free ? free_c : abs_c;
    group += (group.empty() ? "" : ", ") + std::to_string(k + 1);
  }
  geo += "Curve Loop(1) = {" + loop + "};\nPlane Surface(1) = {1};\n";
  geo += "Physical Curve(\"free_surface\") = {" + free_c + "};\n";
  geo += "Physical Curve(\"absorbing\") = {" + abs_c + "};\n";
  geo += "Physical Surface(\"rock\") = {1};\n";
  const geometry::Domain dg = geometry::read_gmsh_domain(write("g1.geo", geo), {"rock", "soil"}, 1.0);
  EXPECT_NEAR(dg.area(), dp.area(), 1e-6 * dp.area());
  for (auto mode : {particles::SurfaceMode::staircase, particles::SurfaceMode::conforming}) {
    const particles::ParticleSet a = particles::fill_lattice(dp, spec_for(1.0, mode));
    const particles::ParticleSet b = particles::fill_lattice(dg, spec_for(1.0, mode));
    ASSERT_EQ(a.size(), b.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k)
      worst = std::max({worst, std::fabs(a.x[k] - b.x[k]), std::fabs(a.y[k] - b.y[k]),
                        std::fabs(a.volume[k] - b.volume[k])});
    EXPECT_LT(worst, 1e-6);
  }
}

TEST(Gmsh, TwoMaterialsAndItsErrors) {
  const std::string geo =
      "Point(1) = {0, -100, 0};\nPoint(2) = {200, -100, 0};\nPoint(3) = {200, -50, 0};\n"
      "Point(4) = {200, 0, 0};\nPoint(5) = {100, 20, 0};\nPoint(6) = {0, 0, 0};\nPoint(7) = {0, -50, 0};\n"
      "Line(1) = {1, 2};\nLine(2) = {2, 3};\nLine(3) = {3, 4};\nSpline(4) = {4, 5, 6};\n"
      "Line(5) = {6, 7};\nLine(6) = {7, 1};\nLine(7) = {7, 3};\n"
      "Curve Loop(1) = {1, 2, -7, 6};\nPlane Surface(1) = {1};\n"
      "Curve Loop(2) = {7, 3, 4, 5};\nPlane Surface(2) = {2};\n";
  const std::string groups =
      "Physical Curve(\"free_surface\") = {4};\nPhysical Curve(\"absorbing\") = {1, 2, 3, 5, 6};\n"
      "Physical Surface(\"rock\") = {1};\nPhysical Surface(\"soil\") = {2};\n";
  const geometry::Domain d = geometry::read_gmsh_domain(write("m1.geo", geo + groups), {"rock", "soil"}, 1.0);
  EXPECT_EQ(d.regions.size(), 2u);
  EXPECT_GT(d.boundary_length(BoundaryKind::free), 200.0);  // the spline arch
  for (auto mode : {particles::SurfaceMode::staircase, particles::SurfaceMode::conforming}) {
    particles::FillReport rep;
    const particles::ParticleSet ps = particles::fill_lattice(d, spec_for(1.0, mode), &rep);
    for (std::size_t k = 0; k < ps.size(); ++k)
      ASSERT_EQ(ps.material[k], ps.y[k] < -50.0 ? 0 : 1) << k;
    if (mode == particles::SurfaceMode::conforming) {
      EXPECT_LT(std::fabs(rep.total_volume - d.area()) / d.area(), 1e-3);
    }
  }
  auto err = [&](const std::string& name, const std::string& g) {
    return error_of([&] { geometry::read_gmsh_domain(write(name, geo + g), {"rock", "soil"}, 1.0); });
  };
  EXPECT_NE(err("m2.geo", "Physical Curve(\"free_surface\") = {4};\nPhysical Curve(\"absorbing\") = {1, 2, 3, 5};\n"
                          "Physical Surface(\"rock\") = {1};\nPhysical Surface(\"soil\") = {2};\n")
                .find("curve 6 lies on the domain boundary but is in neither physical curve group"),
            std::string::npos);
  EXPECT_NE(err("m3.geo", "Physical Curve(\"free_surface\") = {4};\nPhysical Curve(\"absorbing\") = {1, 2, 3, 5, 6};\n"
                          "Physical Surface(\"rock\") = {1};\n")
                .find("surface 2 is in no physical surface group"),
            std::string::npos);
  EXPECT_NE(err("m4.geo", "Physical Curve(\"free_surface\") = {4};\nPhysical Curve(\"absorbing\") = {1, 2, 3, 5, 6};\n"
                          "Physical Surface(\"granite\") = {1};\nPhysical Surface(\"soil\") = {2};\n")
                .find("is named 'granite', which is not a scene material (rock, soil)"),
            std::string::npos);
  EXPECT_NE(err("m5.geo", "Physical Curve(\"top\") = {4};\n").find("name boundary curve groups"),
            std::string::npos);
  EXPECT_NE(err("m6.geo", "Physical Curve(\"free_surface\") = {4, 7};\nPhysical Curve(\"absorbing\") = {1, 2, 3, 5, 6};\n"
                          "Physical Surface(\"rock\") = {1};\nPhysical Surface(\"soil\") = {2};\n")
                .find("curve 7 separates two surfaces"),
            std::string::npos);
  const std::string broken = write("m7.geo", "Point(1) = {0, 0, 0};\nLine(1) = {1, 2};\n");
  EXPECT_NE(error_of([&] { geometry::read_gmsh_domain(broken, {"rock"}, 1.0); }).find("gmsh cannot read it"),
            std::string::npos);
}

TEST(Gmsh, MeshFileGivesTheDomainOfItsGeo) {
  // A .msh file (curves as line elements): mesh samples/gmsh/two_layers.geo with gmsh and read
  // the mesh back; the domain must match the .geo's to the accuracy of the curve meshing.
  const std::string geo = std::string(HPMSEIS_SOURCE_DIR) + "/samples/gmsh/two_layers.geo";
  const std::string msh = hpmseis::testing::scratch_dir("geometry").string() + "/two_layers.msh";
  {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::open(geo);
    gmsh::option::setNumber("Mesh.MeshSizeMax", 5.0);
    gmsh::model::mesh::generate(2);
    gmsh::write(msh + ".physical_only.msh");  // the default: no elements on curve 9
    gmsh::option::setNumber("Mesh.SaveAll", 1);
    gmsh::write(msh);
    gmsh::finalize();
  }
  EXPECT_NE(error_of([&] { geometry::read_gmsh_domain(msh + ".physical_only.msh", {"rock", "sediment"}, 1.0); })
                .find("curve 9 has no mesh elements"),
            std::string::npos);
  const geometry::Domain from_geo = geometry::read_gmsh_domain(geo, {"rock", "sediment"}, 1.0);
  const geometry::Domain from_msh = geometry::read_gmsh_domain(msh, {"rock", "sediment"}, 1.0);
  EXPECT_EQ(from_msh.regions.size(), 2u);
  EXPECT_NEAR(from_msh.area(), from_geo.area(), 1e-4 * from_geo.area());
  EXPECT_NEAR(from_msh.boundary_length(BoundaryKind::free), from_geo.boundary_length(BoundaryKind::free), 1e-3 * 1200);
  EXPECT_NEAR(from_msh.boundary_length(BoundaryKind::absorbing), from_geo.boundary_length(BoundaryKind::absorbing), 1e-9 * 1200);
  particles::LatticeSpec s = spec_for(1.0, particles::SurfaceMode::staircase);
  s.material_names = {"rock", "sediment"};
  const particles::ParticleSet b = particles::fill_lattice(from_msh, s);
  const particles::ParticleSet a2 = particles::fill_lattice(from_geo, s);
  EXPECT_NEAR(static_cast<double>(b.size()), static_cast<double>(a2.size()), 1e-3 * static_cast<double>(a2.size()));
  std::size_t sediment_a = 0, sediment_b = 0;
  for (int m : a2.material) sediment_a += m == 1;
  for (int m : b.material) sediment_b += m == 1;
  EXPECT_NEAR(static_cast<double>(sediment_b), static_cast<double>(sediment_a), 0.01 * static_cast<double>(sediment_a));
}

// ---- Regressions from review ----

TEST(Layers, BoxAndProfileWithFreeSidesAcceptSpanningInterfaces) {
  // An interface ends on the sides; free sides must not count as "crossing the surface".
  const std::string flat = write("r1i.csv", "0,-50\n100,-40\n");
  geometry::Domain box = geometry::make_box({0.0, 100.0, -100.0, 0.0, {}});
  geometry::add_interfaces(box, {{flat, {}, "soil"}});
  EXPECT_NO_THROW(geometry::validate(box));
  const particles::ParticleSet ps = particles::fill_lattice(box, spec_for(1.0, particles::SurfaceMode::staircase));
  for (std::size_t k = 0; k < ps.size(); ++k)
    ASSERT_EQ(ps.material[k], ps.y[k] < -50.0 + 0.1 * ps.x[k] ? 1 : 0) << k;
  geometry::ProfileDomainSpec spec;
  spec.file = write("r1p.csv", "0,0\n100,0\n");
  spec.bottom = -100.0;
  spec.spacing = 1.0;
  spec.absorbing = {"bottom"};  // free left and right sides
  EXPECT_NO_THROW(geometry::make_profile_domain(spec, {{flat, {}, "soil"}}));
  // Still refused: one that really crosses the surface, and one below the bottom.
  const std::string up = write("r1u.csv", "0,-50\n50,10\n100,-50\n");
  EXPECT_NE(error_of([&] { geometry::make_profile_domain(spec, {{up, {}, "soil"}}); }).find("not below the free surface"),
            std::string::npos);
  const std::string deep = write("r1d.csv", "0,-120\n100,-130\n");
  EXPECT_NE(error_of([&] { geometry::make_profile_domain(spec, {{deep, {}, "soil"}}); }).find("claims no ground"),
            std::string::npos);
}

TEST(Profile, ByteOrderMarkHexAndQuotes) {
  const auto p = geometry::read_profile(write("bom.csv", "\xEF\xBB\xBF" "0,5\n50,6\n100,7\n"), {});
  ASSERT_EQ(p.points.size(), 3u);  // the first line is data, not a header
  EXPECT_DOUBLE_EQ(p.points[0].y, 5.0);
  const auto q = geometry::read_profile(write("quoted.csv", "\"distance\",\"elevation\"\n\"0\",\"1\"\n\"10\",\"2\"\n"), {});
  EXPECT_DOUBLE_EQ(q.points[1].x, 10.0);
  EXPECT_NE(error_of([&] { geometry::read_profile(write("hex.csv", "0,1\n0x10,2\n"), {}); }).find("'0x10' is not a number"),
            std::string::npos);
}

TEST(Profile, SplineDoesNotOvershoot) {
  // A natural spline through these points dips to -104 m; the monotone cubic stays in [0, 50].
  const geometry::Profile p = geometry::read_profile(write("sp.csv", "0,0\n10,50\n20,0\n100,0\n"), {});
  const geometry::Profile s = geometry::resample_profile(p, 0.5, geometry::Interpolation::spline);
  double lo = INFINITY, hi = -INFINITY;
  for (const Vec2& v : s.points) {
    lo = std::min(lo, v.y);
    hi = std::max(hi, v.y);
  }
  EXPECT_GE(lo, -1e-12);
  EXPECT_LE(hi, 50.0 + 1e-12);
  EXPECT_NEAR(s.points[20].y, 50.0, 1e-12);  // passes through the data (x = 10)
  EXPECT_GT(s.points[10].y, 25.0);           // and is not linear in between (smooth rise)
}

TEST(Fill, MirrorImageProfilesGiveMirrorImageParticles) {
  // Lattice centres exactly on a 45-degree boundary are kept on both sides alike.
  const std::string asc = write("asc.csv", "0,0\n100,100\n");
  const std::string desc = write("desc.csv", "0,100\n100,0\n");
  std::size_t n[2];
  int k = 0;
  for (const std::string& f : {asc, desc}) {
    geometry::ProfileDomainSpec spec;
    spec.file = f;
    spec.bottom = -10.0;
    spec.spacing = 1.0;
    n[k++] = particles::fill_lattice(geometry::make_profile_domain(spec, {}),
                                     spec_for(1.0, particles::SurfaceMode::staircase)).size();
  }
  EXPECT_EQ(n[0], n[1]);
}

TEST(Fill, ThinFeaturesAreReportedAndCavitiesTiled) {
  // A spike 1 m wide at spacing 2 m holds no particle: approximated, its ground reported as
  // not represented where it lies (tests/unit/test_steep_terrain.cpp checks the figure).
  const std::string spike = write("spike.csv", "0,0\n49.5,0\n50,30\n50.5,0\n100,0\n");
  geometry::ProfileDomainSpec spec;
  spec.file = spike;
  spec.bottom = -40.0;
  spec.spacing = 2.0;
  const geometry::Domain d = geometry::make_profile_domain(spec, {});
  particles::FillReport spike_report;
  particles::fill_lattice(d, spec_for(2.0, particles::SurfaceMode::staircase), &spike_report);
  ASSERT_EQ(spike_report.lost.size(), 1u);
  EXPECT_DOUBLE_EQ(spike_report.lost[0].xmin, 49.5);
  EXPECT_DOUBLE_EQ(spike_report.lost[0].xmax, 50.5);
  EXPECT_GT(spike_report.lost_area, 0.5 * 15.0);  // of the spike's 15 m^2
  // A circular cavity (a hole, free surface all round) in a block: conforming volumes tile it.
  geometry::Domain c = geometry::make_box({0.0, 100.0, -100.0, 0.0, {}});
  geometry::Ring hole;
  for (int k2 = 0; k2 < 64; ++k2) {
    const double a = -2.0 * M_PI * k2 / 64.0;  // clockwise
    hole.push_back({50.0 + 15.0 * std::cos(a), -50.0 + 15.0 * std::sin(a)});
  }
  c.holes.push_back(hole);
  geometry::tag_boundary(c, [](std::size_t, std::size_t) { return geometry::BoundarySegment{}; });
  geometry::validate(c);
  particles::FillReport rep;
  const particles::ParticleSet ps = particles::fill_lattice(c, spec_for(1.0, particles::SurfaceMode::conforming), &rep);
  EXPECT_NEAR(rep.total_volume, c.area(), 1e-9 * c.area());
  EXPECT_GT(rep.n_surface_particles, 90u + 400u);  // the cavity wall and the box edges
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!(ps.flags[i] & particles::kOnSurface)) {
      ASSERT_TRUE(c.contains(ps.position(i))) << i;
    }
  }
}

TEST(Gmsh, RefusesScriptsThatRunCommandsMsh2AndNonPlanarModels) {
  const std::string base =
      "Point(1) = {0, 0, 0};\nPoint(2) = {10, 0, 0};\nPoint(3) = {10, 10, Z};\nPoint(4) = {0, 10, 0};\n"
      "Line(1) = {1, 2};\nLine(2) = {2, 3};\nLine(3) = {3, 4};\nLine(4) = {4, 1};\n"
      "Curve Loop(1) = {1, 2, 3, 4};\nPlane Surface(1) = {1};\n"
      "Physical Curve(\"free_surface\") = {1, 2, 3, 4};\nPhysical Surface(\"rock\") = {1};\n";
  auto geo = [&](const std::string& name, const std::string& z, const std::string& extra) {
    std::string t = base;
    t.replace(t.find('Z'), 1, z);
    return write(name, t + extra);
  };
  EXPECT_NO_THROW(geometry::read_gmsh_domain(geo("ok.geo", "0", ""), {"rock"}, 1.0));
  EXPECT_NE(error_of([&] { geometry::read_gmsh_domain(geo("exit.geo", "0", "Exit;\n"), {"rock"}, 1.0); })
                .find("uses 'Exit'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { geometry::read_gmsh_domain(geo("sys.geo", "0", "SystemCall \"touch /tmp/x\";\n"), {"rock"}, 1.0); })
                .find("uses 'SystemCall'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { geometry::read_gmsh_domain(geo("tilt.geo", "5", ""), {"rock"}, 1.0); })
                .find("point 3 has z = 5"),
            std::string::npos);
  EXPECT_NE(error_of([&] { geometry::read_gmsh_domain(write("model.txt", base), {"rock"}, 1.0); })
                .find("must be a .geo or .msh file"),
            std::string::npos);
  const std::string msh2 = write("old.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
  EXPECT_NE(error_of([&] { geometry::read_gmsh_domain(msh2, {"rock"}, 1.0); }).find("MSH format 2.2 has no geometric entities"),
            std::string::npos);
}

TEST(Gmsh, ClosedMeshedCurveKeepsAllItsVertices) {
  // A cavity bounded by one closed circle curve, meshed: the hole has one vertex per element.
  const std::string geo = write("circ.geo",
      "SetFactory(\"OpenCASCADE\");\nRectangle(1) = {0, -100, 0, 100, 100};\nDisk(2) = {50, -50, 0, 20};\n"
      "BooleanDifference(3) = { Surface{1}; Delete; }{ Surface{2}; Delete; };\n"
      "Physical Curve(\"free_surface\") = {1, 2, 3, 4, 5};\nPhysical Surface(\"rock\") = {3};\n");
  const std::string msh = hpmseis::testing::scratch_dir("geometry").string() + "/circ.msh";
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::open(geo);
  gmsh::option::setNumber("Mesh.MeshSizeMax", 2.0);
  gmsh::model::mesh::generate(2);
  gmsh::option::setNumber("Mesh.SaveAll", 1);
  gmsh::write(msh);
  std::size_t circle_elements = 0;
  {
    gmsh::vectorpair curves;
    gmsh::model::getEntities(curves, 1);
    for (const auto& c : curves) {
      gmsh::vectorpair ends;
      gmsh::model::getBoundary({c}, ends, false, true, false);
      std::vector<double> a0, a1;
      gmsh::model::getValue(0, std::abs(ends.front().second), {}, a0);
      gmsh::model::getValue(0, std::abs(ends.back().second), {}, a1);
      if (ends.size() > 1 && (a0[0] != a1[0] || a0[1] != a1[1])) continue;  // not closed
      std::vector<int> et;
      std::vector<std::vector<std::size_t>> tags, nodes;
      gmsh::model::mesh::getElements(et, tags, nodes, 1, c.second);
      circle_elements += tags[0].size();
    }
  }
  gmsh::finalize();
  const geometry::Domain d = geometry::read_gmsh_domain(msh, {"rock"}, 1.0);
  ASSERT_EQ(d.holes.size(), 1u);
  EXPECT_EQ(d.holes[0].size(), circle_elements);
  EXPECT_NEAR(d.area(), 100.0 * 100.0 - M_PI * 400.0, 0.01 * M_PI * 400.0);
}
