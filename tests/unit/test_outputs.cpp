// Output files read back by independent readers: VTK's own XML reader for the .vtu snapshots
// and the .pvd text, and the strict seismogram CSV reader; JSON text. (meshio reads the same
// files in tests/python/check_series_meshio.py.)
#include <gtest/gtest.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkCell.h>
#include <vtkCellType.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "postproc/json.hpp"
#include "postproc/seismogram_csv.hpp"
#include "postproc/vtk_output.hpp"
#include "tests/support/temp_files.hpp"

using namespace hpmseis;
namespace fs = std::filesystem;

namespace {
// A fresh folder per name inside this process's scratch directory (removed at exit).
fs::path scratch(const std::string& name) {
  const fs::path d = hpmseis::testing::scratch_dir("outputs") / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST(Outputs, SnapshotSeriesIsReadableByVtkAfterEverySnapshot) {
  const fs::path dir = scratch("vtk");
  const std::size_t n = 50;
  std::vector<double> x(n), y(n), ux(n), uy(n), vx(n), vy(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 0.5 + i % 10;
    y[i] = -0.5 - static_cast<double>(i / 10);
    ux[i] = 1e-6 * i;
    uy[i] = -2e-6 * i;
    vx[i] = 3e-3 * i;
    vy[i] = -1e-3;
  }
  postproc::SnapshotSeries series(dir.string(), "particles");
  for (std::size_t k = 0; k < 3; ++k) {
    series.write(k, 0.01 * k, n, x.data(), y.data(),
                 {{"displacement_m", 2, ux.data(), uy.data()},
                  {"velocity_m_per_s", 2, vx.data(), vy.data()}});
    // The .pvd lists exactly the snapshots written so far, with their times.
    std::ifstream pvd(series.pvd_path());
    std::stringstream ss;
    ss << pvd.rdbuf();
    const std::string text = ss.str();
    for (std::size_t j = 0; j <= k; ++j) {
      char entry[96];
      std::snprintf(entry, sizeof entry, "timestep=\"%g\" group=\"\" part=\"0\" file=\"particles_%06zu.vtu\"",
                    0.01 * j, j);
      EXPECT_NE(text.find(entry), std::string::npos) << text;
    }
    EXPECT_EQ(text.find(std::to_string(k + 1) + ".vtu"), std::string::npos);
  }
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName((dir / "particles_000002.vtu").c_str());
  reader->Update();
  vtkUnstructuredGrid* poly = reader->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPoints(), static_cast<vtkIdType>(n));
  ASSERT_EQ(poly->GetNumberOfCells(), static_cast<vtkIdType>(n));
  for (vtkIdType c = 0; c < poly->GetNumberOfCells(); ++c) {
    ASSERT_EQ(poly->GetCellType(c), VTK_VERTEX);
    ASSERT_EQ(poly->GetCell(c)->GetPointId(0), c);
  }
  double p[3];
  poly->GetPoint(37, p);
  EXPECT_DOUBLE_EQ(p[0], x[37]);
  EXPECT_DOUBLE_EQ(p[1], y[37]);
  vtkDataArray* v = poly->GetPointData()->GetArray("velocity_m_per_s");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->GetNumberOfComponents(), 3);
  EXPECT_DOUBLE_EQ(v->GetComponent(37, 0), vx[37]);
  EXPECT_DOUBLE_EQ(v->GetComponent(37, 1), vy[37]);
  vtkDataArray* u = poly->GetPointData()->GetArray("displacement_m");
  ASSERT_NE(u, nullptr);
  EXPECT_DOUBLE_EQ(u->GetComponent(12, 1), uy[12]);
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".tmp");
}

TEST(Outputs, GridSnapshotIsAVtuOfQuadsAtTheGridNodes) {
  // The FDM layout: nx x ny nodes at (x0 + i h, y0 + j h), index i + nx j.
  const fs::path dir = scratch("grid");
  const int nx = 4, ny = 3;
  const double x0 = -10.0, y0 = -200.0, h = 2.5;
  std::vector<double> vx(nx * ny), vy(nx * ny);
  for (int k = 0; k < nx * ny; ++k) {
    vx[k] = k;
    vy[k] = -0.5 * k;
  }
  postproc::SnapshotSeries series(dir.string(), "grid");
  series.write_grid(0, 0.0, nx, ny, x0, y0, h, {{"velocity_m_per_s", 2, vx.data(), vy.data()}});
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName((dir / "grid_000000.vtu").c_str());
  reader->Update();
  vtkUnstructuredGrid* g = reader->GetOutput();
  ASSERT_EQ(g->GetNumberOfPoints(), nx * ny);
  ASSERT_EQ(g->GetNumberOfCells(), (nx - 1) * (ny - 1));
  double p[3];
  g->GetPoint(2 + nx * 1, p);  // node (2, 1)
  EXPECT_DOUBLE_EQ(p[0], x0 + 2 * h);
  EXPECT_DOUBLE_EQ(p[1], y0 + 1 * h);
  // Cell (1, 1): nodes (1,1), (2,1), (2,2), (1,2), counter-clockwise.
  const vtkIdType cell = 1 + (nx - 1) * 1;
  ASSERT_EQ(g->GetCellType(cell), VTK_QUAD);
  const vtkIdType want[4] = {1 + nx, 2 + nx, 2 + 2 * nx, 1 + 2 * nx};
  for (int k = 0; k < 4; ++k) EXPECT_EQ(g->GetCell(cell)->GetPointId(k), want[k]) << k;
  vtkDataArray* v = g->GetPointData()->GetArray("velocity_m_per_s");
  ASSERT_NE(v, nullptr);
  EXPECT_DOUBLE_EQ(v->GetComponent(7, 0), 7.0);
  EXPECT_DOUBLE_EQ(v->GetComponent(7, 1), -3.5);
}

TEST(Outputs, SeismogramCsvRoundTripsAndKeepsOnlyCompleteLines) {
  const fs::path dir = scratch("csv");
  const std::string path = (dir / "R.csv").string();
  {
    postproc::SeismogramInfo info;
    info.receiver = "R";
    info.requested = {1.5, -2.5};
    info.used = {1.5, -2.5};
    info.method = "hpm";
    info.sample_interval = 1e-4;
    postproc::SeismogramCsvWriter w(path, info);
    for (int k = 0; k < 5; ++k) w.append(k * 1e-4, 1e-3 * k, -1e-3 * k, 1e-310 * k, 2e-9 * k);
    w.flush();
    // Before close: everything flushed is complete lines.
    std::ifstream in(path);
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(all.back(), '\n');
  }
  const postproc::Seismogram s = postproc::read_seismogram_csv(path);
  ASSERT_EQ(s.t.size(), 5u);
  EXPECT_DOUBLE_EQ(s.t[3], 3e-4);
  EXPECT_DOUBLE_EQ(s.vy[4], -4e-3);
  EXPECT_GT(s.ux[2], 0.0);  // subnormal values survive
  bool has_receiver = false;
  for (const auto& c : s.comments) has_receiver |= c == " receiver: R";
  EXPECT_TRUE(has_receiver);
  // A truncated last line is a clear error, not a silent drop.
  std::ofstream(path, std::ios::app) << "0.0005,1e-3,";
  EXPECT_THROW(postproc::read_seismogram_csv(path), InputError);
}

TEST(Outputs, JsonPrintsIntegersAndEscapes) {
  postproc::Json j = postproc::Json::object();
  j["n"] = 4000000ul;
  j["dt"] = 2.1857923497e-4;
  j["s"] = "a\"b\n";
  j["bad"] = std::nan("");
  const std::string t = j.dump();
  EXPECT_NE(t.find("\"n\": 4000000,"), std::string::npos) << t;
  EXPECT_NE(t.find("\"dt\": 0.00021857923497"), std::string::npos) << t;
  EXPECT_NE(t.find("\"s\": \"a\\\"b\\n\""), std::string::npos) << t;
  EXPECT_NE(t.find("\"bad\": null"), std::string::npos) << t;
}
