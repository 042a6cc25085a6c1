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
  /// "counter-clockwise", "clockwise" (x right, y up), "linear", or "no motion" (all zero)
  std::string sense;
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
  Vec2 position;             ///< m, the receiver's (used) position
  std::vector<double> t, v;  ///< s, unit
};

/// An arrival line: t = |p(offset) - source| / speed + t_shift, where p(offset) is the point of
/// the receiver line at that offset (linear between the receivers' positions, extended
/// straight beyond the first and last), so a buried source gives the hyperbola it should.
struct ArrivalLine {
  std::string label;
  double speed = 0.0;     ///< m/s
  double t_shift = 0.0;   ///< s (e.g. the source's t0)
  Vec2 source;            ///< m, the source position
};
/// The arrival time of `a` at `offset` along the line of `traces` (at least one).
double arrival_time(const ArrivalLine& a, const std::vector<SectionTrace>& traces, double offset);

/// How traces are scaled: one factor for all (true relative amplitudes; the largest peak spans
/// `overlap` offset steps), or each trace to its own peak (every peak spans `overlap` steps).
enum class SectionScaling { section, trace };
/// The gain of each trace (offset units per trace unit) on [t1, t2].
std::vector<double> section_gains(const std::vector<SectionTrace>& traces, double t1, double t2,
                                  double overlap, SectionScaling scaling);

/// Traces drawn at their offsets with their names on the offset axis, scaled as `scaling`
/// says; optional arrival lines.
void plot_record_section(const Figure& fig, const std::vector<SectionTrace>& traces,
                         const std::string& quantity, double t1, double t2, double overlap,
                         SectionScaling scaling, const std::vector<ArrivalLine>& arrivals);

/// A field sampled on a regular raster (NaN outside the domain) and the domain outline.
struct Raster {
  std::string component;  ///< what was rastered: "x", "y", "magnitude", or "" (a scalar array)
  int nx = 0, ny = 0;
  double x0 = 0.0, y0 = 0.0, dx = 1.0, dy = 1.0;  ///< pixel centres x0 + i dx, y0 + j dy (m)
  std::vector<double> value;                      ///< nx * ny, index i + nx j
  std::vector<std::vector<Vec2>> outline;         ///< polylines (m)
};

/// The image and its colour bar: a symmetric blue-white-red scale [-range, range] for a signed
/// field, or a sequential white-yellow-red scale [0, range] for a magnitude (never negative).
void plot_snapshot(const Figure& fig, const Raster& raster, const std::string& field_label,
                   double range, bool sequential = false);

/// Reads a snapshot file (.vtu; .vtp and .vti of older runs too) and rasters one component of a
/// point array: "x", "y" or "magnitude" of a vector array, or the value of a scalar array;
/// "" picks "y" for a vector and the value for a scalar (a component given for a scalar array
/// is an InputError). Pixel size `spacing` (m; 0: the file's own grid spacing when its points
/// form a regular grid, else sqrt(bounding-box area / points)). Pixels with no point are NaN.
Raster raster_snapshot(const std::string& path, const std::string& array,
                       const std::string& component, double spacing);

/// Names of the point arrays of a snapshot file (for error messages).
std::vector<std::string> snapshot_arrays(const std::string& path);

}  // namespace hpmseis::postproc
