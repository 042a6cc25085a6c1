// Writes known traces with the SU and SAC writers for the independent reader read_su_sac.py:
// Ricker wavelets of known amplitude and delay at three receivers, as vx.su ... uy.su (vx, vy
// at 21.739 us, so resampled to 21 us; ux, uy at 50 us, written as they are) and
// NAME.COMPONENT.sac (21.739 us), plus manifest.json with everything the reader needs to
// derive each header value and sample on its own.
//   su_sac_fixture DIR
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "postproc/json.hpp"
#include "postproc/ricker.hpp"
#include "postproc/seismogram_sac.hpp"
#include "postproc/seismogram_su.hpp"

using namespace hpmseis;
using postproc::Json;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kF0 = 50.0;  // Hz
const char* const kComponents[] = {"vx", "vy", "ux", "uy"};

struct Wavelet {
  double amplitude;  // m/s or m
  double t0;         // s
};

/// A different wavelet for every receiver and component, so that a swapped trace shows.
Wavelet wavelet(std::size_t receiver, std::size_t component) {
  const double scale = component < 2 ? 1e-3 : 1e-6;  // velocity, displacement
  const double sign = component % 2 == 0 ? 1.0 : -1.0;
  return {sign * scale * static_cast<double>(receiver + 1),
          0.03 + 0.004 * static_cast<double>(receiver) + 0.001 * static_cast<double>(component)};
}

std::vector<double> trace(const Wavelet& w, double dt, std::size_t n) {
  const postproc::Ricker r{kPi * kPi * kF0 * kF0, w.t0};
  std::vector<double> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = w.amplitude * r.value(static_cast<double>(k) * dt);
  return v;
}

/// The manifest entry of one file: its format, component, sampling and wavelets.
Json entry(const std::string& file, const std::string& format, std::size_t component,
           double dt, std::size_t n, const std::vector<std::size_t>& receivers) {
  Json e = Json::object();
  e["file"] = file;
  e["format"] = format;
  e["component"] = kComponents[component];
  e["dt"] = dt;
  e["n_samples"] = n;
  Json traces = Json::array();
  for (std::size_t r : receivers) {
    const Wavelet w = wavelet(r, component);
    Json t = Json::object();
    t["receiver"] = r;
    t["amplitude"] = w.amplitude;
    t["t0"] = w.t0;
    traces.push_back(t);
  }
  e["traces"] = traces;
  return e;
}

void write_fixture(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  postproc::TraceSet set;
  set.method = "fdm";
  set.source = {12.3456, -50.25};
  set.names = {"R1", "R2", "SURFACE_LONGNAME"};
  set.positions = {{0.0, 0.0}, {-37.5, -3.2}, {125.0004, 1.75}};
  const std::vector<std::size_t> all = {0, 1, 2};
  const double fine_dt = 21.739e-6, whole_dt = 50e-6;  // s
  const std::size_t fine_n = 4601, whole_n = 2001;    // 0.1 s

  Json files = Json::array();
  for (std::size_t c = 0; c < 4; ++c) {
    set.dt = c < 2 ? fine_dt : whole_dt;
    const std::size_t n = c < 2 ? fine_n : whole_n;
    std::vector<std::vector<double>> traces;
    for (std::size_t r : all) traces.push_back(trace(wavelet(r, c), set.dt, n));
    const std::string su = std::string(kComponents[c]) + ".su";
    postproc::write_su((dir / su).string(), set, traces);
    files.push_back(entry(su, "su", c, set.dt, n, all));
  }
  set.dt = fine_dt;
  for (std::size_t r : all)
    for (std::size_t c = 0; c < 4; ++c) {
      const std::string sac = set.names[r] + "." + kComponents[c] + ".sac";
      postproc::write_sac((dir / sac).string(), set, r, kComponents[c],
                          trace(wavelet(r, c), set.dt, fine_n));
      files.push_back(entry(sac, "sac", c, set.dt, fine_n, {r}));
    }

  Json manifest = Json::object();
  manifest["method"] = set.method;
  manifest["f0"] = kF0;
  manifest["source"] = Json::Array{set.source.x, set.source.y};
  Json receivers = Json::array();
  for (std::size_t r : all) {
    Json rec = Json::object();
    rec["name"] = set.names[r];
    rec["position"] = Json::Array{set.positions[r].x, set.positions[r].y};
    receivers.push_back(rec);
  }
  manifest["receivers"] = receivers;
  manifest["files"] = files;
  write_file_atomically((dir / "manifest.json").string(), manifest.dump() + "\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: su_sac_fixture DIR\n");
    return 2;
  }
  try {
    write_fixture(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "su_sac_fixture: %s\n", e.what());
    return 1;
  }
  return 0;
}
