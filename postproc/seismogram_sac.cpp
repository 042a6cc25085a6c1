#include "postproc/seismogram_sac.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace hpmseis::postproc {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "SAC files are written in the host's byte order, meant to be little-endian");

// Word numbers (4-byte words from the start of the file) of the header variables set, from the
// SAC manual's header table: floats are words 0-69, integers and logicals 70-109.
enum FloatWord : std::size_t {
  kDelta = 0, kDepmin = 1, kDepmax = 2, kB = 5, kE = 6, kStla = 31, kStlo = 32, kStel = 33,
  kEvla = 35, kEvlo = 36, kEvdp = 38, kUser0 = 40, kUser1 = 41, kDist = 50, kDepmen = 56,
  kCmpaz = 57, kCmpinc = 58,
};
enum IntWord : std::size_t {
  kNzyear = 70, kNzjday = 71, kNzhour = 72, kNzmin = 73, kNzsec = 74, kNzmsec = 75, kNvhdr = 76,
  kNpts = 79, kIftype = 85, kIdep = 86, kIztype = 87, kLeven = 105, kLpspol = 106,
  kLovrok = 107, kLcalda = 108,
};
// Byte offsets of the text variables set (8 characters each, KEVNM 16), from word 110 on.
enum TextByte : std::size_t {
  kKstnm = 440, kKuser0 = 576, kKuser1 = 584, kKcmpnm = 600, kKinst = 624,
};

// Enumerated values of the SAC manual.
constexpr std::int32_t kItime = 1, kIdisp = 6, kIvel = 7, kIb = 9;
constexpr std::int32_t kNvhdrValue = 6;

constexpr std::size_t kFloatWords = 70, kIntWords = 40, kTextBytes = 192;

struct Component {
  const char* name;
  const char* sac_name;  ///< KCMPNM
  std::int32_t quantity; ///< IDEP
  float azimuth;         ///< CMPAZ: degrees clockwise from north; x taken as east
  float inclination;     ///< CMPINC: degrees from vertical up
};
constexpr Component kComponents[] = {
    {"vx", "VX", kIvel, 90.0f, 90.0f},
    {"vy", "VY", kIvel, 0.0f, 0.0f},
    {"ux", "UX", kIdisp, 90.0f, 90.0f},
    {"uy", "UY", kIdisp, 0.0f, 0.0f},
};

const Component& find_component(const std::string& name) {
  for (const Component& c : kComponents)
    if (name == c.name) return c;
  throw InputError("unknown seismogram component '" + name + "'; use vx, vy, ux or uy");
}

/// A header with every variable undefined (-12345) until set.
class SacHeader {
 public:
  SacHeader() {
    floats_.fill(-12345.0f);
    ints_.fill(-12345);
    for (std::size_t b = 0; b < kTextBytes; b += 8) std::memcpy(&text_[b], "-12345  ", 8);
  }
  void set(FloatWord word, double value) { floats_[word] = static_cast<float>(value); }
  void set(IntWord word, std::int32_t value) { ints_[word - kFloatWords] = value; }
  /// Blank-padded, truncated to the 8 characters of the field.
  void set(TextByte byte, const std::string& value) {
    char* field = &text_[byte - 4 * (kFloatWords + kIntWords)];
    std::memset(field, ' ', 8);
    std::memcpy(field, value.data(), std::min<std::size_t>(value.size(), 8));
  }
  std::string bytes() const {
    std::string b(reinterpret_cast<const char*>(floats_.data()), sizeof floats_);
    b.append(reinterpret_cast<const char*>(ints_.data()), sizeof ints_);
    b.append(text_.data(), text_.size());
    return b;
  }

 private:
  std::array<float, kFloatWords> floats_;
  std::array<std::int32_t, kIntWords> ints_;
  std::array<char, kTextBytes> text_;
};

}  // namespace

void write_sac(const std::string& path, const TraceSet& set, std::size_t receiver,
               const std::string& component, const std::vector<double>& samples) {
  const Component& c = find_component(component);
  if (receiver >= set.names.size() || receiver >= set.positions.size() || samples.empty() ||
      samples.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) ||
      !(set.dt > 0.0) || !std::isfinite(set.dt))
    throw std::invalid_argument("write_sac: needs a receiver of the set, samples and dt > 0");
  const Vec2 station = set.positions[receiver];
  const Vec2 event = set.source;

  // Extremes and mean of the values as stored (float32), so that they match the data.
  float lowest = std::numeric_limits<float>::max(), highest = -lowest;
  double sum = 0.0;
  for (const double v : samples) {
    const float f = static_cast<float>(v);
    lowest = std::min(lowest, f);
    highest = std::max(highest, f);
    sum += f;
  }

  SacHeader h;
  h.set(kDelta, set.dt);
  h.set(kB, 0.0);
  h.set(kE, static_cast<double>(samples.size() - 1) * set.dt);
  h.set(kNpts, static_cast<std::int32_t>(samples.size()));
  h.set(kDepmin, lowest);
  h.set(kDepmax, highest);
  h.set(kDepmen, sum / static_cast<double>(samples.size()));
  h.set(kIftype, kItime);
  h.set(kLeven, 1);
  h.set(kIdep, c.quantity);
  h.set(kIztype, kIb);
  // Synthetic reference time 1970-01-01 00:00:00.000 (day 1); the data start there (b = 0).
  h.set(kNzyear, 1970);
  h.set(kNzjday, 1);
  for (IntWord w : {kNzhour, kNzmin, kNzsec, kNzmsec}) h.set(w, 0);
  h.set(kNvhdr, kNvhdrValue);
  h.set(kKstnm, set.names[receiver]);
  h.set(kKcmpnm, c.sac_name);
  h.set(kCmpaz, c.azimuth);
  h.set(kCmpinc, c.inclination);
  h.set(kKinst, set.method);
  // Cartesian coordinates in m (not degrees); LCALDA false keeps SAC from deriving distances.
  h.set(kStlo, station.x);
  h.set(kStla, station.y);
  h.set(kStel, station.y);
  h.set(kUser0, station.x);
  h.set(kUser1, station.y);
  h.set(kKuser0, "x_m");
  h.set(kKuser1, "y_m");
  h.set(kEvlo, event.x);
  h.set(kEvla, event.y);
  h.set(kEvdp, -event.y);
  h.set(kDist, norm(station - event) / 1000.0);  // km
  h.set(kLcalda, 0);
  h.set(kLpspol, 0);
  h.set(kLovrok, 1);

  std::string bytes = h.bytes();
  bytes.reserve(bytes.size() + sizeof(float) * samples.size());
  append_float32(bytes, samples);
  write_file_atomically(path, bytes);
}

}  // namespace hpmseis::postproc
