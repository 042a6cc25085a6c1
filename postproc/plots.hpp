#pragma once
// PNG figures through VTK's 2D charts: particle-motion hodograms, waveform overlays with misfits,
// record sections and snapshot images. Rendering needs an X display: create a VirtualDisplay
// (postproc/virtual_display.hpp) first, so no caller crashes on a headless machine.
#include <string>
#include <vector>

#include "core/vec2.hpp"

namespace hpmseis::postproc {

struct Figure {
  std::string path;        ///< .png written atomically
  int width = 0, height = 0;  ///< pixels; 0 = the plot's default (snapshots: the domain's aspect)
  std::string title;
};

/// One receiver's particle motion: horizontal h(t) against vertical v(t).
struct Hodogram {
  std::string name;
  std::vector<double> t, horizontal, vertical;
  std::string unit;  ///< "m" (displacement) or "m/s" (velocity)
  /// +1 when the wave travels in +x at this receiver (source to its left), -1 in -x, 0 unknown.
  int propagation = 0;
};

/// Sense of rotation of a particle-motion path: the signed area it sweeps, and its name.
struct RotationSense {
  double signed_area = 0.0;  ///< (1/2) sum (h dv - v dh) (unit^2); > 0 counter-clockwise
  double ellipticity = 0.0;  ///< minor / major axis of the best-fit ellipse (0 linear, 1 circle)
  std::string sense;         ///< "counter-clockwise", "clockwise" (x right, y up) or "linear"
  /// "retrograde" or "prograde" relative to the propagation direction (empty when unknown).
  std::string mode;
};
RotationSense rotation_sense(const Hodogram& h);

/// One panel per receiver (up to 4 per row), equal axes, the path coloured by time (blue to
/// red), a square at the start and an arrow at the largest motion showing the sense of rotation.
void plot_hodograms(const Figure& fig, const std::vector<Hodogram>& panels);

struct Waveform {
  std::string label;
  std::vector<double> t, v;  ///< s, unit
};

/// Waveforms on [t1, t2]: the first is the reference (black, dotted), the others solid with
/// their relative L2 misfit against it in the legend; below, each minus the reference.
/// Returns the misfits (one per non-reference waveform).
std::vector<double> plot_overlay(const Figure& fig, const std::vector<Waveform>& waves,
                                 const std::string& quantity, double t1, double t2);

struct SectionTrace {
  std::string label;
  double offset = 0.0;       ///< m, position along the line (vertical axis)
  std::vector<double> t, v;  ///< s, unit
};

/// Traces drawn at their offsets, all scaled by one factor so the largest peak spans
/// `overlap` times the median offset step; optional arrival lines offset / speed + t_shift.
struct ArrivalLine {
  std::string label;
  double speed = 0.0;     ///< m/s
  double t_shift = 0.0;   ///< s (e.g. the source's t0)
  double origin = 0.0;    ///< offset of the source (m)
};
void plot_record_section(const Figure& fig, const std::vector<SectionTrace>& traces,
                         const std::string& quantity, double t1, double t2, double overlap,
                         const std::vector<ArrivalLine>& arrivals);

/// A field sampled on a regular raster (NaN outside the domain) and the domain outline.
struct Raster {
  int nx = 0, ny = 0;
  double x0 = 0.0, y0 = 0.0, dx = 1.0, dy = 1.0;  ///< pixel centres x0 + i dx, y0 + j dy (m)
  std::vector<double> value;                      ///< nx * ny, index i + nx j
  std::vector<std::vector<Vec2>> outline;         ///< polylines (m)
};

/// The image with a symmetric blue-white-red scale [-range, range] and its colour bar.
void plot_snapshot(const Figure& fig, const Raster& raster, const std::string& field_label,
                   double range);

/// Reads a snapshot file (.vtp, .vti, .vtu) and rasters one component ("x", "y", "magnitude"
/// or "" for a scalar) of a point array at pixel size `spacing` (m; 0: the file's own grid
/// spacing, or sqrt(bounding-box area / points)). Pixels with no point are NaN.
Raster raster_snapshot(const std::string& path, const std::string& array,
                       const std::string& component, double spacing);

/// Names of the point arrays of a snapshot file (for error messages).
std::vector<std::string> snapshot_arrays(const std::string& path);

}  // namespace hpmseis::postproc
