#include "postproc/vtk_output.hpp"

#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <cstdio>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::postproc {

namespace {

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

/// Writes an unstructured grid of n points and n_cells cells of one type with `per_cell` nodes
/// each (node(e, k) gives the k-th node of cell e) to `path`: written to `path`.tmp, renamed.
/// VTK's arrays are filled through raw pointers: per-tuple calls cost more than the file write.
/// zlib at level 1: meshio reads zlib and lzma only (not LZ4). Measured on 1e6 particles with
/// velocity: 0.34-0.37 s and 5-7 MB per snapshot (LZ4: 0.14 s and 16 MB).
template <class NodeOf>
void write_unstructured(const std::string& path, std::size_t n, const double* x, const double* y,
                        int cell_type, std::size_t n_cells, int per_cell, NodeOf node,
                        const std::vector<PointArray>& arrays) {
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
  vtkNew<vtkPoints> points;
  points->SetData(coords);
  const auto nc = static_cast<vtkIdType>(n_cells);
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfTuples(nc + 1);
  connectivity->SetNumberOfTuples(per_cell * nc);
  vtkIdType* off = offsets->GetPointer(0);
  vtkIdType* con = connectivity->GetPointer(0);
  for (vtkIdType e = 0; e <= nc; ++e) off[e] = per_cell * e;
  for (vtkIdType e = 0; e < nc; ++e)
    for (int k = 0; k < per_cell; ++k) con[per_cell * e + k] = node(e, k);
  vtkNew<vtkCellArray> cells;
  cells->SetData(offsets, connectivity);
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->SetCells(cell_type, cells);
  for (const PointArray& a : arrays) grid->GetPointData()->AddArray(make_array(a, n));
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetCompressorTypeToZLib();
  writer->SetCompressionLevel(1);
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

void write_particles_vtu(const std::string& path, std::size_t n, const double* x,
                         const double* y, const std::vector<PointArray>& arrays) {
  write_unstructured(path, n, x, y, VTK_VERTEX, n, 1,
                     [](vtkIdType e, int) { return e; }, arrays);
}

void write_grid_vtu(const std::string& path, int nx, int ny, double x0, double y0, double h,
                    const std::vector<PointArray>& arrays) {
  const std::size_t n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  std::vector<double> x(n), y(n);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      x[static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j] = x0 + i * h;
      y[static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j] = y0 + j * h;
    }
  // Cell (i, j), i < nx - 1 fastest: its corners counter-clockwise from (i, j).
  const vtkIdType cx = nx - 1;
  const std::size_t n_cells = static_cast<std::size_t>(std::max(nx - 1, 0)) *
                              static_cast<std::size_t>(std::max(ny - 1, 0));
  write_unstructured(path, n, x.data(), y.data(), VTK_QUAD, n_cells, 4,
                     [cx, nx](vtkIdType e, int k) {
                       const vtkIdType i = e % cx, j = e / cx;
                       const vtkIdType base = i + static_cast<vtkIdType>(nx) * j;
                       switch (k) {
                         case 0: return base;
                         case 1: return base + 1;
                         case 2: return base + 1 + nx;
                         default: return base + nx;
                       }
                     },
                     arrays);
}

void write_quads_vtu(const std::string& path, std::size_t n, const double* x, const double* y,
                     const std::int32_t* cells, std::size_t n_cells,
                     const std::vector<PointArray>& arrays) {
  write_unstructured(path, n, x, y, VTK_QUAD, n_cells, 4,
                     [cells](vtkIdType e, int k) {
                       return static_cast<vtkIdType>(cells[4 * e + k]);
                     },
                     arrays);
}

SnapshotSeries::SnapshotSeries(std::string directory, std::string name)
    : directory_(std::move(directory)), name_(std::move(name)) {}

std::string SnapshotSeries::file_name(std::size_t index) const {
  return strprintf("%s_%06zu.vtu", name_.c_str(), index);
}

void SnapshotSeries::write(std::size_t index, double t, std::size_t n, const double* x,
                           const double* y, const std::vector<PointArray>& arrays) {
  const std::string file = file_name(index);
  write_particles_vtu(directory_ + "/" + file, n, x, y, arrays);
  add(t, file);
}

void SnapshotSeries::write_grid(std::size_t index, double t, int nx, int ny, double x0, double y0,
                                double h, const std::vector<PointArray>& arrays) {
  const std::string file = file_name(index);
  write_grid_vtu(directory_ + "/" + file, nx, ny, x0, y0, h, arrays);
  add(t, file);
}

void SnapshotSeries::write_quads(std::size_t index, double t, std::size_t n, const double* x,
                                 const double* y, const std::int32_t* cells, std::size_t n_cells,
                                 const std::vector<PointArray>& arrays) {
  const std::string file = file_name(index);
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
