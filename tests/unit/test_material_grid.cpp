// Gridded models: the "x y vp vs rho" reader, bilinear interpolation, its errors, and a
// constant grid giving bitwise the run of the equivalent homogeneous material in all methods.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"
#include "solver/common/material.hpp"
#include "tests/support/scene_run.hpp"

using namespace hpmseis;
using hpmseis::testing::write_temp_file;

namespace {

// vp, vs, rho linear in x and y: bilinear interpolation reproduces them exactly.
double vp_of(double x, double y) { return 3000.0 + 2.0 * x - 3.0 * y; }
double vs_of(double x, double y) { return 1500.0 + 1.0 * x - 1.0 * y; }
double rho_of(double x, double y) { return 2000.0 + 0.5 * x + 0.25 * y; }

std::string linear_grid(int nx, int ny, double dx, double dy, double x0, double y0) {
  std::string text = "# x y vp vs rho\nx,y,vp,vs,rho\n";
  // Rows in reverse order: the reader must not rely on the order.
  for (int j = ny - 1; j >= 0; --j)
    for (int i = nx - 1; i >= 0; --i) {
      const double x = x0 + i * dx, y = y0 + j * dy;
      text += strprintf("%.17g %.17g %.17g %.17g %.17g\n", x, y, vp_of(x, y), vs_of(x, y), rho_of(x, y));
    }
  return text;
}

std::string error_of(const std::string& text) {
  try {
    solver::read_material_grid(write_temp_file("grid", "bad.txt", text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MaterialGrid, ReadsARegularGridInAnyOrderAndInterpolatesLinearFieldsExactly) {
  const solver::MaterialGrid g =
      solver::read_material_grid(write_temp_file("grid", "ok.txt", linear_grid(4, 3, 10.0, 5.0, -5.0, -10.0)));
  EXPECT_EQ(g.nx, 4);
  EXPECT_EQ(g.ny, 3);
  EXPECT_DOUBLE_EQ(g.dx, 10.0);
  EXPECT_DOUBLE_EQ(g.dy, 5.0);
  EXPECT_DOUBLE_EQ(g.x0, -5.0);
  EXPECT_DOUBLE_EQ(g.ymax(), 0.0);
  EXPECT_DOUBLE_EQ(g.vp_max, vp_of(25.0, -10.0));
  EXPECT_DOUBLE_EQ(g.vs_min, vs_of(-5.0, 0.0));
  solver::Material m;
  m.name = "gridded";
  m.grid = std::make_shared<solver::MaterialGrid>(g);
  for (double x : {-5.0, -1.3, 7.0, 24.99, 25.0})
    for (double y : {-10.0, -7.7, -2.5, 0.0}) {
      const solver::Material local = m.at(x, y);
      EXPECT_NEAR(local.vp, vp_of(x, y), 1e-9) << x << " " << y;
      EXPECT_NEAR(local.vs, vs_of(x, y), 1e-9) << x << " " << y;
      EXPECT_NEAR(local.rho, rho_of(x, y), 1e-9) << x << " " << y;
      EXPECT_EQ(local.name, "gridded");
    }
  // Not linear: a bump at one node is seen with the bilinear weights around it.
  std::string text = linear_grid(3, 3, 1.0, 1.0, 0.0, 0.0);
  const std::string node = strprintf("%.17g %.17g %.17g", 1.0, 1.0, vp_of(1.0, 1.0));
  text.replace(text.find(node), node.size(), strprintf("%.17g %.17g %.17g", 1.0, 1.0, vp_of(1.0, 1.0) + 100.0));
  m.grid = std::make_shared<solver::MaterialGrid>(
      solver::read_material_grid(write_temp_file("grid", "bump.txt", text)));
  EXPECT_NEAR(m.at(0.5, 0.75).vp, vp_of(0.5, 0.75) + 100.0 * 0.5 * 0.75, 1e-9);
  EXPECT_NEAR(m.at(1.0, 1.0).vp, vp_of(1.0, 1.0) + 100.0, 1e-9);
  EXPECT_NEAR(m.at(2.0, 2.0).vp, vp_of(2.0, 2.0), 1e-9);
}

TEST(MaterialGrid, PointsOutsideTheGridAreAnErrorNamingTheFileAndItsExtent) {
  solver::Material m;
  m.grid = std::make_shared<solver::MaterialGrid>(
      solver::read_material_grid(write_temp_file("grid", "ok.txt", linear_grid(4, 3, 10.0, 5.0, 0.0, -10.0))));
  EXPECT_NO_THROW(m.at(30.0 + 1e-7, -10.0 - 1e-7));  // on the edge, to rounding
  try {
    m.at(31.0, -5.0);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("ok.txt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("x in [0, 30] m and y in [-10, 0] m"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(31, -5) m"), std::string::npos) << msg;
  }
  EXPECT_THROW(m.at(5.0, 0.5), InputError);
}

TEST(MaterialGrid, BadFilesGetOneClearErrorWithTheLine) {
  EXPECT_NE(error_of("0 0 3000 1500 2000\n1 0 3000 1500\n").find("bad.txt:2: expected five numbers"),
            std::string::npos);
  EXPECT_NE(error_of("0 0 3000 1500 2000\n1 0 3000 3500 2000\n").find("bad.txt:2: vs = 3500"),
            std::string::npos)
      << error_of("0 0 3000 1500 2000\n1 0 3000 3500 2000\n");
  EXPECT_NE(error_of("0 0 3000 1500 2000\n1 0 3000 1500 -1\n").find("bad.txt:2: rho = -1"),
            std::string::npos);
  // A missing node, a node twice, uneven spacing, a single line of nodes, no rows.
  std::string missing = linear_grid(3, 2, 1.0, 1.0, 0.0, 0.0);
  missing.erase(missing.rfind("\n", missing.size() - 2) + 1);
  EXPECT_NE(error_of(missing).find("node (0, 0) m of the 3 x 2 grid"), std::string::npos) << error_of(missing);
  EXPECT_NE(error_of(linear_grid(2, 2, 1.0, 1.0, 0.0, 0.0) + "1 1 3000 1500 2000\n").find("is given twice"),
            std::string::npos);
  EXPECT_NE(error_of("0 0 3000 1500 2000\n1 0 3000 1500 2000\n3 0 3000 1500 2000\n"
                     "0 1 3000 1500 2000\n1 1 3000 1500 2000\n3 1 3000 1500 2000\n")
                .find("the x values are not evenly spaced"),
            std::string::npos);
  EXPECT_NE(error_of("0 0 3000 1500 2000\n1 0 3000 1500 2000\n").find("1 distinct y value"),
            std::string::npos);
  EXPECT_NE(error_of("# nothing\n").find("no model rows"), std::string::npos);
}

namespace {

std::string scene(const std::string& material) {
  return R"(
[domain]
type = "box"
xmin = 0.0
xmax = 120.0
ymin = -100.0
ymax = 0.0
[[material]]
)" + material + R"(
[particles]
spacing = 2.0
[time]
duration = 0.06
[[source]]
position = [50.0, -40.0]
direction = [0.6, 0.8]
f0 = 50.0
[[receiver]]
name = "R"
position = [80.0, -20.0]
)";
}

}  // namespace

TEST(MaterialGrid, AConstantGridRunsBitwiseLikeTheHomogeneousMaterialInEveryMethod) {
  std::string rows;
  for (int j = 0; j <= 4; ++j)
    for (int i = 0; i <= 6; ++i) rows += strprintf("%d %d 4000 2310 2700\n", 20 * i, -25 * j);
  const std::string grid = write_temp_file("grid_run", "constant.txt", rows);
  for (const char* method : {"hpm", "fdm", "fem"}) {
    const auto a = hpmseis::testing::run_scene_text(method, "homogeneous", scene("vp = 4000.0\nvs = 2310.0\nrho = 2700.0"));
    const auto b = hpmseis::testing::run_scene_text(method, "gridded", scene("grid = \"" + grid + "\""));
    ASSERT_EQ(a[0].vx.size(), b[0].vx.size()) << method;
    double peak = 0.0;
    for (std::size_t k = 0; k < a[0].vx.size(); ++k) {
      EXPECT_EQ(a[0].vx[k], b[0].vx[k]) << method << " sample " << k;
      EXPECT_EQ(a[0].vy[k], b[0].vy[k]) << method << " sample " << k;
      peak = std::max(peak, std::fabs(a[0].vx[k]));
    }
    EXPECT_GT(peak, 0.0) << method;
  }
}
