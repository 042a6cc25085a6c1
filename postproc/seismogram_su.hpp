#pragma once
// Seismic Unix (.su) seismograms: one file per component, one trace per receiver, each a
// 240-byte SEG-Y rev 1 trace header (with SU's d1/f1/ntr words) followed by ns float32
// samples, all little-endian (SU's native order on x86). Samples in m/s (velocity) or m
// (displacement); header coordinates in integer mm (scalco = scalel = -1000). SU's sample
// interval is a whole number of microseconds, so other intervals are resampled (docs/formats.md).
#include <cstddef>
#include <string>
#include <vector>

#include "core/vec2.hpp"

namespace hpmseis::postproc {

/// All receivers of one run; the samples of one quantity are passed next to it. Shared by the
/// SU and SAC writers.
struct TraceSet {
  std::string method;               ///< "hpm", "fdm", "fem", "exact"
  Vec2 source;                      ///< position of the first source (m; x right, y up)
  double dt = 0;                    ///< uniform sample interval of the data (s); sample 0 at t = 0
  std::vector<std::string> names;   ///< receiver names
  std::vector<Vec2> positions;      ///< used receiver positions (m)
};

/// The time axis SU gets for `n_samples` samples at `dt` s.
struct SuSampling {
  unsigned interval_us = 0;  ///< whole microseconds, the largest <= dt
  std::size_t n_samples = 0;  ///< samples at interval_us covering [0, (n-1) dt]
  bool resampled = false;     ///< dt is not a whole number of microseconds
};

/// Chooses the SU time axis. Throws InputError, saying what to change, if the interval is
/// outside 1..65535 us or the trace would need more than 65535 samples.
SuSampling su_sampling(double dt, std::size_t n_samples);

/// The samples of `trace` (interval `dt` s, first at t = 0) at t = k * `new_dt`,
/// k = 0..n_out-1, by 4-point Lagrange (cubic) interpolation: error O(dt^4). The stencil is
/// the two samples either side of t, shifted inwards at the ends. (n_out - 1) new_dt must not
/// pass the last sample (no extrapolation).
std::vector<double> resample_cubic(const std::vector<double>& trace, double dt, double new_dt,
                                   std::size_t n_out);

/// Writes `traces[r]` (one per receiver of `set`, all of the same length, at set.dt; m/s or m)
/// to the .su file `path` atomically. Throws InputError as su_sampling does, or for a
/// coordinate beyond the int32 mm range; std::invalid_argument if the sizes do not match.
void write_su(const std::string& path, const TraceSet& set,
              const std::vector<std::vector<double>>& traces);

/// Appends `samples` as float32 in the host's (little-endian) order: the data of SU and SAC.
void append_float32(std::string& bytes, const std::vector<double>& samples);

}  // namespace hpmseis::postproc
