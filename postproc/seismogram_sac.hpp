#pragma once
// SAC binary seismograms (little-endian, header version NVHDR = 6): one file per receiver and
// component, a 632-byte header (70 float32, 40 int32, 192 characters) followed by npts float32
// samples at the exact interval of the data. Samples in m/s (velocity) or m (displacement);
// the station and event coordinates are Cartesian metres, not degrees (docs/formats.md).
#include <cstddef>
#include <string>
#include <vector>

#include "postproc/seismogram_su.hpp"

namespace hpmseis::postproc {

/// Writes `samples` (at set.dt s, first at t = 0) of `component` ("vx", "vy", "ux" or "uy") of
/// receiver `receiver` of `set` to the SAC file `path` atomically. The receiver name becomes
/// KSTNM, truncated to 8 characters. Throws InputError for an unknown component,
/// std::invalid_argument for a receiver out of range, no samples or dt <= 0.
void write_sac(const std::string& path, const TraceSet& set, std::size_t receiver,
               const std::string& component, const std::vector<double>& samples);

}  // namespace hpmseis::postproc
