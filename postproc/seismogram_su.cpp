#include "postproc/seismogram_su.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::postproc {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "SU and SAC files are written in the host's byte order, meant to be little-endian");

constexpr std::size_t kTraceHeaderBytes = 240;
constexpr std::size_t kMaxSamples = 65535;  // ns is a uint16
constexpr double kMaxIntervalUs = 65535;    // dt is a uint16 (us)
constexpr std::int16_t kMillimetreScalar = -1000;  // scalco, scalel: stored value / 1000 = m

// Byte offsets (from 0) of the words set: SEG-Y rev 1 trace header and SU's segy.h.
enum TraceHeaderByte : std::size_t {
  kTracl = 0, kTracr = 4, kFldr = 8, kTracf = 12, kTrid = 28, kOffset = 36, kGelev = 40,
  kSelev = 44, kSdepth = 48, kScalel = 68, kScalco = 70, kSx = 72, kSy = 76, kGx = 80, kGy = 84,
  kCounit = 88, kNs = 114, kDt = 116, kD1 = 180, kF1 = 184, kNtr = 204,
};

template <typename T>
void put(std::string& header, TraceHeaderByte offset, T value) {
  std::memcpy(&header[offset], &value, sizeof value);
}

/// Metres as integer millimetres (the scaled coordinates of the header).
std::int32_t millimetres(double metres, const char* what) {
  const double mm = std::round(metres * 1000.0);
  if (!(std::fabs(mm) <= std::numeric_limits<std::int32_t>::max()))
    throw InputError(strprintf("SU seismograms: %s = %s m is beyond the +-2147 km that SU "
                               "headers hold in mm; move the model nearer the origin",
                               what, num(metres).c_str()));
  return static_cast<std::int32_t>(mm);
}

std::string trace_header(const TraceSet& set, std::size_t receiver, const SuSampling& sampling) {
  const Vec2 g = set.positions[receiver];
  const Vec2 s = set.source;
  const auto sequence = static_cast<std::int32_t>(receiver + 1);
  std::string h(kTraceHeaderBytes, '\0');
  put(h, kTracl, sequence);
  put(h, kTracr, sequence);
  put(h, kFldr, std::int32_t{1});
  put(h, kTracf, sequence);
  put(h, kTrid, std::int16_t{1});  // seismic data
  put(h, kOffset, static_cast<std::int32_t>(std::lround(g.x - s.x)));  // m, not scaled
  put(h, kGelev, millimetres(g.y, "receiver y"));
  put(h, kSelev, millimetres(s.y, "source y"));
  put(h, kSdepth, millimetres(-s.y, "source depth"));
  put(h, kScalel, kMillimetreScalar);
  put(h, kScalco, kMillimetreScalar);
  put(h, kSx, millimetres(s.x, "source x"));
  put(h, kSy, millimetres(s.y, "source y"));
  put(h, kGx, millimetres(g.x, "receiver x"));
  put(h, kGy, millimetres(g.y, "receiver y"));
  put(h, kCounit, std::int16_t{1});  // length
  put(h, kNs, static_cast<std::uint16_t>(sampling.n_samples));
  put(h, kDt, static_cast<std::uint16_t>(sampling.interval_us));
  put(h, kD1, static_cast<float>(sampling.interval_us * 1e-6));
  put(h, kF1, 0.0f);
  put(h, kNtr, static_cast<std::int32_t>(set.names.size()));
  return h;
}

}  // namespace

SuSampling su_sampling(double dt, std::size_t n_samples) {
  if (!(dt > 0.0) || !std::isfinite(dt) || n_samples == 0)
    throw std::invalid_argument("su_sampling: needs dt > 0 and at least one sample");
  // An interval within 1e-9 of whole microseconds is taken as exact (rounding of dt itself).
  const double us = dt * 1e6;
  const double nearest = std::round(us);
  const bool whole = std::fabs(us - nearest) <= 1e-9 * nearest;
  const double interval = whole ? nearest : std::floor(us);
  if (interval < 1.0)
    throw InputError(strprintf("SU seismograms: the sample interval %s s is below SU's 1 us; "
                               "set output.sample_interval to at least 1e-06 s",
                               num(dt).c_str()));
  if (interval > kMaxIntervalUs)
    throw InputError(strprintf("SU seismograms: the sample interval %s s is above SU's "
                               "65535 us; set output.sample_interval to at most 0.065535 s",
                               num(dt).c_str()));
  SuSampling s;
  s.interval_us = static_cast<unsigned>(interval);
  s.resampled = !whole;
  const double span = static_cast<double>(n_samples - 1) * dt;
  s.n_samples = whole ? n_samples
                      : static_cast<std::size_t>(std::floor(span / (interval * 1e-6) + 1e-9)) + 1;
  if (s.n_samples > kMaxSamples) {
    const double min_interval_us = std::ceil(span * 1e6 / static_cast<double>(kMaxSamples - 1));
    throw InputError(strprintf(
        "SU seismograms: %zu samples of %u us over %s s exceed the %zu samples of an SU trace; "
        "set output.sample_interval to at least %.9g s, or shorten time.duration",
        s.n_samples, s.interval_us, num(span).c_str(), kMaxSamples, min_interval_us * 1e-6));
  }
  return s;
}

std::vector<double> resample_cubic(const std::vector<double>& trace, double dt, double new_dt,
                                   std::size_t n_out) {
  const std::size_t n = trace.size();
  const double span = n > 0 ? static_cast<double>(n - 1) * dt : 0.0;
  if (n == 0 || (n_out > 0 && static_cast<double>(n_out - 1) * new_dt > span * (1 + 1e-9)))
    throw std::invalid_argument("resample_cubic: the output passes the last input sample");
  const std::size_t points = std::min<std::size_t>(4, n);
  std::vector<double> out(n_out);
  for (std::size_t k = 0; k < n_out; ++k) {
    const double u = static_cast<double>(k) * new_dt / dt;  // time in input samples
    const std::size_t left = std::min(static_cast<std::size_t>(u), n - 1);
    const std::size_t first = std::min(left > 0 ? left - 1 : 0, n - points);
    double value = 0.0;
    for (std::size_t i = 0; i < points; ++i) {
      double weight = 1.0;  // Lagrange basis polynomial of node first + i
      for (std::size_t j = 0; j < points; ++j)
        if (j != i)
          weight *= (u - static_cast<double>(first + j)) /
                    (static_cast<double>(i) - static_cast<double>(j));
      value += weight * trace[first + i];
    }
    out[k] = value;
  }
  return out;
}

void append_float32(std::string& bytes, const std::vector<double>& samples) {
  for (const double v : samples) {
    const float f = static_cast<float>(v);
    bytes.append(reinterpret_cast<const char*>(&f), sizeof f);
  }
}

void write_su(const std::string& path, const TraceSet& set,
              const std::vector<std::vector<double>>& traces) {
  const std::size_t n = traces.empty() ? 0 : traces.front().size();
  const bool same_lengths = std::all_of(
      traces.begin(), traces.end(), [n](const std::vector<double>& t) { return t.size() == n; });
  if (traces.empty() || traces.size() != set.names.size() ||
      set.positions.size() != set.names.size() || !same_lengths)
    throw std::invalid_argument("write_su: needs one trace per receiver name and position, "
                                "all of the same length");
  const SuSampling sampling = su_sampling(set.dt, n);
  const double new_dt = sampling.interval_us * 1e-6;
  std::string bytes;
  bytes.reserve(traces.size() * (kTraceHeaderBytes + sizeof(float) * sampling.n_samples));
  for (std::size_t r = 0; r < traces.size(); ++r) {
    bytes += trace_header(set, r, sampling);
    append_float32(bytes, sampling.resampled
                              ? resample_cubic(traces[r], set.dt, new_dt, sampling.n_samples)
                              : traces[r]);
  }
  write_file_atomically(path, bytes);
}

}  // namespace hpmseis::postproc
