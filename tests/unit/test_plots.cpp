// The figure logic that does not need a display: the sense of a hodogram, the arrival lines and
// the trace scaling of a record section, and how a snapshot is rastered (which component, which
// pixel size). The pictures themselves: tests/cli/plots_headless.sh.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "postproc/plots.hpp"
#include "postproc/vtk_output.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;
namespace fs = std::filesystem;

namespace {
// A fresh folder per name inside this process's scratch directory (removed at exit).
fs::path scratch(const std::string& name) {
  const fs::path d = hpmseis::testing::scratch_dir("plots") / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

postproc::SectionTrace trace(const std::string& name, double x, double y, double peak) {
  postproc::SectionTrace s;
  s.label = name;
  s.offset = x;
  s.position = {x, y};
  for (int k = 0; k < 100; ++k) {
    s.t.push_back(1e-3 * k);
    s.v.push_back(peak * std::sin(0.1 * k));
  }
  return s;
}
}  // namespace

TEST(Plots, AnAllZeroHodogramIsNoMotionNotLinear) {
  postproc::Hodogram h;
  h.t = {0.0, 0.1, 0.2, 0.3};
  h.horizontal = {0.0, 0.0, 0.0, 0.0};
  h.vertical = {0.0, 0.0, 0.0, 0.0};
  h.propagation = 1;
  const postproc::RotationSense r = postproc::rotation_sense(h);
  EXPECT_EQ(r.sense, "no motion");
  EXPECT_TRUE(r.mode.empty());
  // A straight line is still "linear".
  h.horizontal = {0.0, 1.0, 2.0, 3.0};
  h.vertical = {0.0, 2.0, 4.0, 6.0};
  EXPECT_EQ(postproc::rotation_sense(h).sense, "linear");
}

TEST(Plots, ArrivalLinesStartAtTheSourceItselfDepthIncluded) {
  // Surface receivers at y = 0 from x = 0 to 800 m, a source 300 m deep under x = 200 m.
  std::vector<postproc::SectionTrace> traces;
  for (int k = 0; k <= 8; ++k) traces.push_back(trace("R" + std::to_string(k), 100.0 * k, 0.0, 1.0));
  const postproc::ArrivalLine p{"P", 4000.0, 0.02, {200.0, -300.0}};
  // At x = 600 m: distance sqrt(400^2 + 300^2) = 500 m, not the 400 m along the surface.
  EXPECT_NEAR(postproc::arrival_time(p, traces, 600.0), 500.0 / 4000.0 + 0.02, 1e-12);
  // Right above the source the wave needs the depth: 300 m.
  EXPECT_NEAR(postproc::arrival_time(p, traces, 200.0), 300.0 / 4000.0 + 0.02, 1e-12);
  // Between receivers and beyond the last one the line is followed straight.
  EXPECT_NEAR(postproc::arrival_time(p, traces, 250.0), std::hypot(50.0, 300.0) / 4000.0 + 0.02, 1e-12);
  EXPECT_NEAR(postproc::arrival_time(p, traces, 1000.0), std::hypot(800.0, 300.0) / 4000.0 + 0.02, 1e-12);
  // A sloping receiver line (a hillside: y = 0.5 x): the points of that line.
  std::vector<postproc::SectionTrace> slope;
  for (int k = 0; k <= 4; ++k) slope.push_back(trace("S" + std::to_string(k), 100.0 * k, 50.0 * k, 1.0));
  const postproc::ArrivalLine s{"S", 2000.0, 0.0, {0.0, 0.0}};
  EXPECT_NEAR(postproc::arrival_time(s, slope, 300.0), std::hypot(300.0, 150.0) / 2000.0, 1e-12);
}

TEST(Plots, SectionScalesAllTracesAlikeByDefaultOrEachToItsOwnPeak) {
  // One trace near the source is 100 times larger than the others.
  std::vector<postproc::SectionTrace> traces = {trace("near", 0.0, 0.0, 1.0), trace("a", 50.0, 0.0, 0.01),
                                                trace("b", 100.0, 0.0, 0.02)};
  auto peak = [](const postproc::SectionTrace& s) {
    double m = 0.0;
    for (double v : s.v) m = std::max(m, std::fabs(v));
    return m;
  };
  const auto one = postproc::section_gains(traces, 0.0, 1.0, 0.8, postproc::SectionScaling::section);
  ASSERT_EQ(one.size(), 3u);
  EXPECT_DOUBLE_EQ(one[0], one[1]);
  EXPECT_DOUBLE_EQ(one[1], one[2]);
  EXPECT_NEAR(one[0] * peak(traces[0]), 0.8 * 50.0, 1e-9);  // the largest peak: 0.8 steps
  const auto each = postproc::section_gains(traces, 0.0, 1.0, 0.8, postproc::SectionScaling::trace);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(each[k] * peak(traces[k]), 0.8 * 50.0, 1e-9) << k;
}

TEST(Plots, SnapshotRasterNeedsNoComponentForAScalarAndUsesTheGridSpacing) {
  const fs::path dir = scratch("raster");
  // An FDM-like grid of 5 x 4 nodes, h = 2 m, a scalar and a vector array.
  const int nx = 5, ny = 4;
  std::vector<double> div(nx * ny), vx(nx * ny), vy(nx * ny);
  for (int k = 0; k < nx * ny; ++k) {
    div[k] = k - 10.0;
    vx[k] = 3.0;
    vy[k] = -4.0;
  }
  const std::string grid = (dir / "grid.vtu").string();
  postproc::write_grid_vtu(grid, nx, ny, 0.0, -6.0, 2.0,
                           {{"divergence_velocity_1_per_s", 1, div.data(), nullptr},
                            {"velocity_m_per_s", 2, vx.data(), vy.data()}});
  const postproc::Raster s = postproc::raster_snapshot(grid, "divergence_velocity_1_per_s", "", 0.0);
  EXPECT_EQ(s.component, "");
  // One pixel per node at the grid's own spacing, none empty.
  ASSERT_EQ(s.nx, nx);
  ASSERT_EQ(s.ny, ny);
  EXPECT_DOUBLE_EQ(s.dx, 2.0);
  for (int k = 0; k < nx * ny; ++k) EXPECT_DOUBLE_EQ(s.value[static_cast<std::size_t>(k)], div[k]) << k;
  // A component for a scalar array is a mistake said as such.
  try {
    postproc::raster_snapshot(grid, "divergence_velocity_1_per_s", "y", 0.0);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a scalar array; drop --component"), std::string::npos) << e.what();
  }
  // A vector array: y by default, magnitude as asked.
  EXPECT_EQ(postproc::raster_snapshot(grid, "velocity_m_per_s", "", 0.0).component, "y");
  EXPECT_DOUBLE_EQ(postproc::raster_snapshot(grid, "velocity_m_per_s", "", 0.0).value[3], -4.0);
  const postproc::Raster m = postproc::raster_snapshot(grid, "velocity_m_per_s", "magnitude", 0.0);
  EXPECT_EQ(m.component, "magnitude");
  EXPECT_DOUBLE_EQ(m.value[7], 5.0);
  fs::remove_all(dir);
}
