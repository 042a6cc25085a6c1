#include "postproc/vtk_output.hpp"

#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cstdio>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::postproc {

namespace {

/// Points, vertex-cell connectivity and point-data arrays for n particles.
struct VtkParticles {
  vtkNew<vtkPoints> points;
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  std::vector<vtkSmartPointer<vtkDoubleArray>> data;
};

/// A VTK array of n tuples from a PointArray (vectors get z = 0).
vtkSmartPointer<vtkDoubleArray> make_array(const PointArray& a, std::size_t n) {
  auto arr = vtkSmartPointer<vtkDoubleArray>::New();
  arr->SetName(a.name.c_str());
  const int nc = a.components == 1 ? 1 : 3;
  arr->SetNumberOfComponents(nc);
  arr->SetNumberOfTuples(static_cast<vtkIdType>(n));
  double* v = arr->GetPointer(0);
  for (std::size_t i = 0; i < n; ++i) {
    if (nc == 1) {
      v[i] = a.data[i];
    } else {
      v[3 * i] = a.data_y ? a.data[i] : a.data[2 * i];
      v[3 * i + 1] = a.data_y ? a.data_y[i] : a.data[2 * i + 1];
      v[3 * i + 2] = 0.0;
    }
  }
  return arr;
}

void fill(VtkParticles& out, std::size_t n, const double* x, const double* y,
          const std::vector<PointArray>& arrays) {
  // Fill VTK's arrays through raw pointers: per-tuple calls cost more than the file write.
  const auto nn = static_cast<vtkIdType>(n);
  vtkNew<vtkDoubleArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(nn);
  double* c = coords->GetPointer(0);
  for (std::size_t i = 0; i < n; ++i) {
    c[3 * i] = x[i];
    c[3 * i + 1] = y[i];
    c[3 * i + 2] = 0.0;
  }
  out.points->SetData(coords);
  // One vertex cell per particle.
  out.offsets->SetNumberOfTuples(nn + 1);
  out.connectivity->SetNumberOfTuples(nn);
  vtkIdType* off = out.offsets->GetPointer(0);
  vtkIdType* con = out.connectivity->GetPointer(0);
  for (vtkIdType i = 0; i <= nn; ++i) off[i] = i;
  for (vtkIdType i = 0; i < nn; ++i) con[i] = i;
  for (const PointArray& a : arrays) out.data.push_back(make_array(a, n));
}

/// Writes `tmp` with the configured writer and renames it to `path`.
void write_then_rename(vtkXMLWriter* writer, const std::string& path) {
  const std::string tmp = path + ".tmp";
  writer->SetFileName(tmp.c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  if (writer->Write() != 1)
    throw RuntimeFailure("cannot write '" + tmp + "'; check the output directory and disk space");
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw RuntimeFailure("cannot rename '" + tmp + "' to '" + path + "'");
}

}  // namespace

void write_particles_vtp(const std::string& path, std::size_t n, const double* x,
                         const double* y, const std::vector<PointArray>& arrays) {
  VtkParticles vp;
  fill(vp, n, x, y, arrays);
  vtkNew<vtkCellArray> verts;
  verts->SetData(vp.offsets, vp.connectivity);
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(vp.points);
  poly->SetVerts(verts);
  for (auto& a : vp.data) poly->GetPointData()->AddArray(a);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(poly);
  writer->SetCompressorTypeToLZ4();  // zlib would dominate the run time of large snapshots
  write_then_rename(writer, path);
}

void write_particles_vtu(const std::string& path, std::size_t n, const double* x,
                         const double* y, const std::vector<PointArray>& arrays) {
  VtkParticles vp;
  fill(vp, n, x, y, arrays);
  vtkNew<vtkCellArray> cells;
  cells->SetData(vp.offsets, vp.connectivity);
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(vp.points);
  grid->SetCells(VTK_VERTEX, cells);
  for (auto& a : vp.data) grid->GetPointData()->AddArray(a);
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetCompressorTypeToZLib();  // meshio reads zlib- and lzma-compressed data, not LZ4
  write_then_rename(writer, path);
}

void write_grid_vti(const std::string& path, int nx, int ny, double x0, double y0, double h,
                    const std::vector<PointArray>& arrays) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(nx, ny, 1);
  image->SetOrigin(x0, y0, 0.0);
  image->SetSpacing(h, h, h);
  const std::size_t n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  for (const PointArray& a : arrays) image->GetPointData()->AddArray(make_array(a, n));
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetCompressorTypeToZLib();  // readable by meshio and every ParaView
  write_then_rename(writer, path);
}

void write_quads_vtu(const std::string& path, std::size_t n, const double* x, const double* y,
                     const std::int32_t* cells, std::size_t n_cells,
                     const std::vector<PointArray>& arrays) {
  VtkParticles vp;
  fill(vp, n, x, y, arrays);
  const auto nc = static_cast<vtkIdType>(n_cells);
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfTuples(nc + 1);
  connectivity->SetNumberOfTuples(4 * nc);
  vtkIdType* off = offsets->GetPointer(0);
  vtkIdType* con = connectivity->GetPointer(0);
  for (vtkIdType e = 0; e <= nc; ++e) off[e] = 4 * e;
  for (vtkIdType k = 0; k < 4 * nc; ++k) con[k] = cells[k];
  vtkNew<vtkCellArray> quads;
  quads->SetData(offsets, connectivity);
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(vp.points);
  grid->SetCells(VTK_QUAD, quads);
  for (auto& a : vp.data) grid->GetPointData()->AddArray(a);
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetCompressorTypeToZLib();  // meshio reads zlib- and lzma-compressed data, not LZ4
  write_then_rename(writer, path);
}

SnapshotSeries::SnapshotSeries(std::string directory, std::string name)
    : directory_(std::move(directory)), name_(std::move(name)) {}

std::string SnapshotSeries::file_name(std::size_t index, const char* ext) const {
  return strprintf("%s_%06zu.%s", name_.c_str(), index, ext);
}

void SnapshotSeries::write(std::size_t index, double t, std::size_t n, const double* x,
                           const double* y, const std::vector<PointArray>& arrays) {
  const std::string file = file_name(index, "vtp");
  write_particles_vtp(directory_ + "/" + file, n, x, y, arrays);
  add(t, file);
}

void SnapshotSeries::write_grid(std::size_t index, double t, int nx, int ny, double x0, double y0,
                                double h, const std::vector<PointArray>& arrays) {
  const std::string file = file_name(index, "vti");
  write_grid_vti(directory_ + "/" + file, nx, ny, x0, y0, h, arrays);
  add(t, file);
}

void SnapshotSeries::write_quads(std::size_t index, double t, std::size_t n, const double* x,
                                 const double* y, const std::int32_t* cells, std::size_t n_cells,
                                 const std::vector<PointArray>& arrays) {
  const std::string file = file_name(index, "vtu");
  write_quads_vtu(directory_ + "/" + file, n, x, y, cells, n_cells, arrays);
  add(t, file);
}

void SnapshotSeries::add(double t, const std::string& file) {
  entries_.emplace_back(t, file);
  write_pvd();
}

void SnapshotSeries::restore(std::vector<std::pair<double, std::string>> entries) {
  entries_ = std::move(entries);
  write_pvd();
}

void SnapshotSeries::write_pvd() const {
  std::string pvd =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const auto& [time, f] : entries_)
    pvd += strprintf("    <DataSet timestep=\"%.12g\" group=\"\" part=\"0\" file=\"%s\"/>\n",
                     time, f.c_str());
  pvd += "  </Collection>\n</VTKFile>\n";
  write_file_atomically(pvd_path(), pvd);
}

}  // namespace hpmseis::postproc
