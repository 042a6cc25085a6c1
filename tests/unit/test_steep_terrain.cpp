// Steep terrain the user brings (particlizer/representation.hpp): features thinner than h are
// approximated in every surface mode, the ground no particle represents is measured (checked
// here against an independent sampling of the polygon), the tips of one-particle-wide
// features are removed so that no particle is left with a singular A_i or isolated, and a
// model that cannot be represented is refused with one error.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "geometry/domain.hpp"
#include "geometry/profile.hpp"
#include "geometry/validate.hpp"
#include "particlizer/conforming.hpp"
#include "particlizer/lattice_fill.hpp"
#include "particlizer/representation.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;
using particles::SurfaceMode;

namespace {

const SurfaceMode kModes[] = {SurfaceMode::staircase, SurfaceMode::fitted, SurfaceMode::conforming};

std::string fixture(const std::string& name) {
  return std::string(HPMSEIS_SOURCE_DIR) + "/tests/cli/scenes/" + name;
}

geometry::Domain profile_domain(const std::string& file, double bottom, double h) {
  geometry::ProfileDomainSpec spec;
  spec.file = file;
  spec.bottom = bottom;
  spec.spacing = h;
  return geometry::make_profile_domain(spec, {});
}

particles::LatticeSpec spec_for(double h, SurfaceMode mode) {
  particles::LatticeSpec s(h, 0);
  s.surface = mode;
  s.material_names = {"rock", "soil"};
  return s;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

/// A domain from a counter-clockwise ring, every edge free.
geometry::Domain polygon(geometry::Ring ring) {
  geometry::Domain d;
  d.type = "polygon";
  d.outer = std::move(ring);
  d.update_bounds();
  geometry::tag_boundary(d, [](std::size_t, std::size_t) {
    geometry::BoundarySegment s;
    s.origin = "test polygon";
    return s;
  });
  geometry::validate(d);
  return d;
}

/// Independent measure of the ground farther than 1.5 h from every particle: the points of a
/// grid of step `step` inside the ring (even-odd test written here), each with a brute-force
/// nearest particle over a bucket map, weighted step^2. Only boxes `where` are sampled finely;
/// `coarse_lost` gets the lost area found by a 4x coarser sampling of the whole bounding box
/// outside them (it must be zero: nothing lost elsewhere).
struct Sampled {
  double fine = 0.0, coarse_lost_elsewhere = 0.0;
};
Sampled sample_lost(const geometry::Ring& ring, const particles::ParticleSet& ps, double h,
                    const std::vector<particles::LostGround>& where, double step) {
  const double radius = 1.5 * h;
  std::map<std::pair<long, long>, std::vector<std::size_t>> bucket;
  for (std::size_t i = 0; i < ps.size(); ++i)
    bucket[{std::lround(std::floor(ps.x[i] / h)), std::lround(std::floor(ps.y[i] / h))}].push_back(i);
  auto lost_at = [&](double x, double y) {
    bool in = false;
    for (std::size_t k = 0, j = ring.size() - 1; k < ring.size(); j = k++)
      if ((ring[k].y > y) != (ring[j].y > y) &&
          x < ring[k].x + (y - ring[k].y) / (ring[j].y - ring[k].y) * (ring[j].x - ring[k].x))
        in = !in;
    if (!in) return false;
    const long cx = std::lround(std::floor(x / h)), cy = std::lround(std::floor(y / h));
    for (long dy = -2; dy <= 2; ++dy)
      for (long dx = -2; dx <= 2; ++dx) {
        const auto it = bucket.find({cx + dx, cy + dy});
        if (it == bucket.end()) continue;
        for (std::size_t i : it->second)
          if (std::hypot(ps.x[i] - x, ps.y[i] - y) <= radius) return false;
      }
    return true;
  };
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const Vec2& v : ring) {
    x0 = std::min(x0, v.x);
    x1 = std::max(x1, v.x);
    y0 = std::min(y0, v.y);
    y1 = std::max(y1, v.y);
  }
  auto in_boxes = [&](double x, double y) {
    for (const auto& g : where)
      if (x >= g.xmin - 2 * h && x <= g.xmax + 2 * h && y >= g.ymin - 2 * h && y <= g.ymax + 2 * h)
        return true;
    return false;
  };
  Sampled s;
  for (const auto& g : where)
    for (double y = g.ymin - 2 * h + 0.5 * step; y < g.ymax + 2 * h; y += step)
      for (double x = g.xmin - 2 * h + 0.5 * step; x < g.xmax + 2 * h; x += step) {
        // A point in two overlapping boxes counts once: for the first box that holds it.
        bool first = true;
        for (const auto& o : where) {
          if (&o == &g) break;
          if (x >= o.xmin - 2 * h && x <= o.xmax + 2 * h && y >= o.ymin - 2 * h && y <= o.ymax + 2 * h)
            first = false;
        }
        if (first && lost_at(x, y)) s.fine += step * step;
      }
  const double coarse = 4.0 * step;
  for (double y = y0 + 0.5 * coarse; y < y1; y += coarse)
    for (double x = x0 + 0.5 * coarse; x < x1; x += coarse)
      if (!in_boxes(x, y) && lost_at(x, y)) s.coarse_lost_elsewhere += coarse * coarse;
  return s;
}

struct SteepCase {
  const char* file;
  double bottom;
};
const SteepCase kCases[] = {{"steep_wavy65.csv", -40.0}, {"steep_wavy80.csv", -60.0},
                            {"steep_peaks.csv", -40.0}, {"steep_cliff_ends.csv", -40.0}};

}  // namespace

TEST(SteepTerrain, LostGroundMatchesAnIndependentSamplingInEveryMode) {
  // h = 2 m; the fill measures on clipped sub-cells resolved to h/64 where a 1.5 h circle
  // crosses them, the test samples points every h/80 (measured: they differ by at most 0.09 %
  // of the lost area, on 1.4 to 17.8 m^2).
  const double h = 2.0;
  for (const SteepCase& c : kCases)
    for (SurfaceMode mode : kModes) {
      const geometry::Domain d = profile_domain(fixture(c.file), c.bottom, h);
      particles::FillReport rep;
      const particles::ParticleSet ps = particles::fill_lattice(d, spec_for(h, mode), &rep);
      const std::string what = std::string(c.file) + " " + particles::surface_mode_name(mode);
      ASSERT_FALSE(rep.lost.empty()) << what;
      double sum = 0.0;
      for (const auto& g : rep.lost) sum += g.area;
      EXPECT_NEAR(sum, rep.lost_area, 1e-9 * rep.lost_area) << what;
      const Sampled s = sample_lost(d.outer, ps, h, rep.lost, h / 80.0);
      EXPECT_NEAR(rep.lost_area, s.fine, 0.002 * s.fine) << what;
      EXPECT_EQ(s.coarse_lost_elsewhere, 0.0) << what;
      // Conforming volumes are Voronoi cells clipped to the domain and cut at 1.5 h around the
      // site (by a 16-gon just outside that circle): they hold all the ground but the lost
      // one, and a little of that (measured: 0.24-0.54 % of it).
      if (mode == SurfaceMode::conforming) {
        const double unrepresented = d.area() - ps.total_volume();
        EXPECT_LE(unrepresented, rep.lost_area) << what;
        EXPECT_GE(unrepresented, 0.99 * rep.lost_area) << what;
      }
    }
}

TEST(SteepTerrain, WhereTheGroundIsLost) {
  // The peaks fixture at h = 2 m: the spike (79.5..80.5 m, 30 m high, no lattice point in it)
  // and the top of the one-particle peak (50..52 m, 10 m high), whose particles above the base
  // row are removed (singular A_i): at (51, 3), (51, 5), (51, 7), (51, 9) m.
  const double h = 2.0;
  const geometry::Domain d = profile_domain(fixture("steep_peaks.csv"), -40.0, h);
  particles::FillReport rep;
  const particles::ParticleSet ps =
      particles::fill_lattice(d, spec_for(h, SurfaceMode::staircase), &rep);
  ASSERT_EQ(rep.lost.size(), 2u);
  EXPECT_NEAR(rep.lost_area, 16.7848, 1e-4);  // the figure of docs/geometry.md's example
  EXPECT_DOUBLE_EQ(rep.lost[0].xmin, 79.5);
  EXPECT_DOUBLE_EQ(rep.lost[0].xmax, 80.5);
  EXPECT_DOUBLE_EQ(rep.lost[0].ymax, 30.0);
  EXPECT_GE(rep.lost[1].xmin, 50.0);
  EXPECT_LE(rep.lost[1].xmax, 52.0);
  EXPECT_DOUBLE_EQ(rep.lost[1].ymax, 10.0);
  ASSERT_EQ(rep.n_unsupported, 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ(rep.unsupported_at[static_cast<std::size_t>(k)].x, 51.0);
    EXPECT_DOUBLE_EQ(rep.unsupported_at[static_cast<std::size_t>(k)].y, 3.0 + 2.0 * k);
  }
  // The staircase keeps V = h^2: the volumes lack the spike and the peak's top entirely, the
  // lost ground is their part farther than 1.5 h from the base row (y = -1 m) and peak base
  // particle (51, 1) m, so it is less than the area the volumes lack.
  const double missing = d.area() - ps.total_volume();
  EXPECT_NEAR(missing, 0.5 * 1.0 * 30.0 + 0.5 * 2.0 * 10.0 - 4.0, 1e-9);  // spike + peak - (51, 1)
  EXPECT_LT(rep.lost_area, missing);
  // The conforming surface puts particles on the spike's flanks: only its top is lost.
  particles::FillReport conforming;
  particles::fill_lattice(d, spec_for(h, SurfaceMode::conforming), &conforming);
  ASSERT_EQ(conforming.lost.size(), 1u);
  EXPECT_NEAR(conforming.lost_area, 1.3896, 1e-4);
  EXPECT_GE(conforming.lost[0].ymin, 20.0);
}

TEST(SteepTerrain, NoParticleIsLeftWithABadMomentMatrixOrIsolated) {
  // After the fill every particle has >= 3 neighbours and cond(A_i) <= 1e3 (the solver's own
  // check), and the solver accepts the set.
  const double h = 2.0;
  for (const SteepCase& c : kCases)
    for (SurfaceMode mode : kModes) {
      const geometry::Domain d = profile_domain(fixture(c.file), c.bottom, h);
      const particles::LatticeSpec spec = spec_for(h, mode);
      const particles::ParticleSet ps = particles::fill_lattice(d, spec);
      std::vector<int> count;
      std::vector<double> cond;
      particles::neighbourhood_quality(ps, spec.influence_radius * h, spec.weight, count, cond);
      for (std::size_t i = 0; i < ps.size(); ++i) {
        ASSERT_GE(count[i], 3) << c.file << " particle " << i;
        ASSERT_LE(cond[i], spec.max_condition_number) << c.file << " particle " << i;
      }
      solver::HpmParameters hp;
      EXPECT_NO_THROW(solver::HpmModel(ps, {solver::Material{"rock", 4000.0, 2310.0, 2700.0}}, hp))
          << c.file;
    }
}

TEST(SteepTerrain, OneParticleWideColumnGoesDownToItsBase) {
  // A block 20 x 10 m with a column one particle wide and 4 tall on top (h = 1 m): the three
  // particles above the column's base have fewer than 3 neighbours, the base one has 3.
  const geometry::Domain d = polygon(
      {{0, 0}, {20, 0}, {20, 10}, {11, 10}, {11, 14}, {10, 14}, {10, 10}, {0, 10}});
  for (SurfaceMode mode : {SurfaceMode::staircase, SurfaceMode::fitted}) {
    particles::FillReport rep;
    const particles::ParticleSet ps = particles::fill_lattice(d, spec_for(1.0, mode), &rep);
    EXPECT_EQ(ps.size(), 200u + 1u);
    EXPECT_EQ(rep.n_unsupported, 3u);
    // Lost: the column [10, 11] x [10, 14] m above the circle of 1.5 m around the base
    // particle (10.5, 10.5): 3.5 - (0.5 sqrt(2) + 2.25 asin(1/3)) = 2.02825 m^2 (the block's
    // particles are farther); the sub-cells of h/8 resolve the circle to 0.3 %.
    const double exact = 3.5 - (0.5 * std::sqrt(2.0) + 2.25 * std::asin(1.0 / 3.0));
    EXPECT_NEAR(rep.lost_area, exact, 0.003 * exact);
  }
}

TEST(SteepTerrain, ModelsThatCannotBeRepresentedAreRefused) {
  const double h = 2.0;
  // Two blocks joined by a neck 0.5 m wide: the particles fall apart into two pieces.
  const geometry::Domain neck = polygon({{0, 0}, {20, 0}, {20, 9.5}, {40, 9.5}, {40, 0}, {60, 0},
                                         {60, 20}, {40, 20}, {40, 10}, {20, 10}, {20, 20}, {0, 20}});
  for (SurfaceMode mode : {SurfaceMode::staircase, SurfaceMode::fitted})
    EXPECT_NE(error_of([&] { particles::fill_lattice(neck, spec_for(h, mode)); })
                  .find("particles.spacing = 2 m: the particles fall apart into 2 pieces that no "
                        "neighbour (within the influence radius 3.8 m) links: 100 particle(s) at "
                        "x = 1..19 m, y = 1..19 m are joined to the rest only through ground "
                        "thinner than the spacing"),
              std::string::npos)
        << particles::surface_mode_name(mode);
  // The conforming surface puts particles on both sides of the neck: a ladder that links the
  // blocks (and holds the neck's ground in its cells).
  {
    particles::FillReport rep;
    const particles::ParticleSet ps =
        particles::fill_lattice(neck, spec_for(h, SurfaceMode::conforming), &rep);
    EXPECT_NEAR(ps.total_volume(), neck.area(), 1e-9 * neck.area());
    EXPECT_TRUE(rep.lost.empty());
  }
  // A strip 1 m high holds one row of particles at h = 1 m, all on one line: none has a
  // well-defined A_i.
  // (A sliver 0.3 m wide, with no lattice point, makes the bounding box 5 cells tall.)
  const geometry::Domain strip =
      polygon({{0, 0}, {40, 0}, {40, 1}, {20.3, 1}, {20.3, 5}, {20, 5}, {20, 1}, {0, 1}});
  EXPECT_NE(error_of([&] { particles::fill_lattice(strip, spec_for(1.0, SurfaceMode::staircase)); })
                .find("no particle of the domain has the 3 or more neighbours"),
            std::string::npos);
  // A material region 0.5 m thick holds no particle.
  geometry::Domain layered = polygon({{0, 0}, {40, 0}, {40, 20}, {0, 20}});
  layered.regions.push_back({"rock", {{0, 0}, {40, 0}, {40, 19.5}, {0, 19.5}}, {}, "two.geo: surface 1"});
  layered.regions.push_back({"soil", {{0, 19.5}, {40, 19.5}, {40, 20}, {0, 20}}, {}, "two.geo: surface 2"});
  geometry::validate(layered);
  for (SurfaceMode mode : {SurfaceMode::staircase, SurfaceMode::fitted})
    EXPECT_NE(error_of([&] { particles::fill_lattice(layered, spec_for(h, mode)); })
                  .find("particles.spacing = 2 m: the region of material 'soil' (two.geo: surface "
                        "2, 20 m^2 at x = 0..40 m, y = 19.5..20 m) holds no particle"),
              std::string::npos);
  // A layer between two interfaces 0.5 m apart holds no particle.
  geometry::Domain box = geometry::make_box({0.0, 40.0, 0.0, 20.0, {}});
  box.interfaces.push_back({{{0, 10}, {40, 10}}, "soil", "upper.csv"});
  box.interfaces.push_back({{{0, 9.5}, {40, 9.5}}, "rock", "lower.csv"});
  EXPECT_NE(error_of([&] { particles::fill_lattice(box, spec_for(h, SurfaceMode::staircase)); })
                .find("particles.spacing = 2 m: the layer of material 'soil' under the interface "
                      "upper.csv is at most 0.5 m thick"),
            std::string::npos);
}
