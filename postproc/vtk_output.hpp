#pragma once
// ParaView output through VTK: particle sets, grids and meshes as .vtu files (unstructured grids:
// one vertex cell per particle, one quad per grid or mesh cell, zlib-compressed) that ParaView
// and meshio both read, and time series indexed by a .pvd collection that is rewritten
// atomically after every snapshot, so a run that dies leaves a loadable series up to its last
// completed snapshot.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hpmseis::postproc {

/// A per-particle array: 1 component (scalar) or 2 (vector; written with z = 0).
struct PointArray {
  std::string name;  ///< shown in ParaView; carries the unit, e.g. "velocity_m_per_s"
  int components = 1;
  const double* data = nullptr;  ///< n * components values, interleaved for vectors...
  const double* data_y = nullptr;  ///< ...or, for vectors, x in data and y in data_y (SoA)
};

/// Writes particles at positions (x, y) (m) with the given arrays to a .vtu file (an
/// unstructured grid of VTK_VERTEX cells, one per particle), atomically.
void write_particles_vtu(const std::string& path, std::size_t n, const double* x,
                         const double* y, const std::vector<PointArray>& arrays);

/// Writes a regular grid of nx x ny nodes at (x0 + i h, y0 + j h) (m), arrays per node with
/// index i + nx j, to a .vtu file ((nx - 1) (ny - 1) VTK_QUAD cells), atomically.
void write_grid_vtu(const std::string& path, int nx, int ny, double x0, double y0, double h,
                    const std::vector<PointArray>& arrays);

/// Writes a quadrilateral mesh (n nodes at (x, y), n_cells x 4 counter-clockwise node indices)
/// with per-node arrays to a .vtu file (VTK_QUAD cells), atomically.
void write_quads_vtu(const std::string& path, std::size_t n, const double* x, const double* y,
                     const std::int32_t* cells, std::size_t n_cells,
                     const std::vector<PointArray>& arrays);

/// A ParaView time series: DIR/NAME.pvd listing DIR/NAME_000000.vtu, ... The .pvd is rewritten
/// atomically after every file, so it always lists complete files only.
class SnapshotSeries {
 public:
  SnapshotSeries(std::string directory, std::string name);
  /// Particles (.vtu of vertex cells) at time t (s).
  void write(std::size_t index, double t, std::size_t n, const double* x, const double* y,
             const std::vector<PointArray>& arrays);
  /// A regular grid (.vtu of quads) at time t (s).
  void write_grid(std::size_t index, double t, int nx, int ny, double x0, double y0, double h,
                  const std::vector<PointArray>& arrays);
  /// A quadrilateral mesh (.vtu) at time t (s).
  void write_quads(std::size_t index, double t, std::size_t n, const double* x, const double* y,
                   const std::int32_t* cells, std::size_t n_cells,
                   const std::vector<PointArray>& arrays);
  std::string pvd_path() const { return directory_ + "/" + name_ + ".pvd"; }
  std::size_t count() const { return entries_.size(); }
  /// The listed snapshots (time in s, file name), and a resumed run's restore of them: the
  /// .pvd is rewritten to list exactly these (later files are rewritten as the run proceeds).
  const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }
  void restore(std::vector<std::pair<double, std::string>> entries);

 private:
  std::string file_name(std::size_t index) const;
  void add(double t, const std::string& file);
  void write_pvd() const;
  std::string directory_, name_;
  std::vector<std::pair<double, std::string>> entries_;  // (time, file name)
};

}  // namespace hpmseis::postproc
