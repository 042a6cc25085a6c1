#include "postproc/seismogram_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::postproc {

SeismogramCsvWriter::SeismogramCsvWriter(const std::string& path, const SeismogramInfo& info)
    : file_(path) {
  file_.line("# hpmseis " HPMSEIS_VERSION " seismogram");
  file_.line("# receiver: " + info.receiver);
  file_.line(strprintf("# requested_position_m: %.10g, %.10g", info.requested.x, info.requested.y));
  file_.line(strprintf("# used_position_m: %.10g, %.10g", info.used.x, info.used.y));
  if (info.source)
    file_.line(strprintf("# source_position_m: %.10g, %.10g", info.source->x, info.source->y));
  file_.line("# method: " + info.method);
  if (!info.scene.empty()) file_.line("# scene: " + info.scene);
  file_.line("# columns: t (s, exact sample time), vx vy (particle velocity, m/s), "
             "ux uy (displacement, m); x right, y up");
  file_.line(strprintf("# sample_interval_s: %.10g", info.sample_interval));
  for (const std::string& n : info.notes) file_.line("# " + n);
  file_.line("t,vx,vy,ux,uy");
  file_.flush();
}

void SeismogramCsvWriter::append(double t, double vx, double vy, double ux, double uy) {
  file_.line(strprintf("%.12g,%.9e,%.9e,%.9e,%.9e", t, vx, vy, ux, uy));
}

std::optional<std::string> Seismogram::comment(const std::string& key) const {
  for (const std::string& c : comments) {
    const std::size_t start = c.find_first_not_of(' ');
    if (start == std::string::npos || c.compare(start, key.size(), key) != 0) continue;
    const std::size_t colon = start + key.size();
    if (colon >= c.size() || c[colon] != ':') continue;
    const std::size_t b = c.find_first_not_of(' ', colon + 1), e = c.find_last_not_of(' ');
    return b == std::string::npos ? std::string() : c.substr(b, e - b + 1);
  }
  return std::nullopt;
}

std::optional<Vec2> Seismogram::comment_position(const std::string& key) const {
  const auto value = comment(key);
  if (!value) return std::nullopt;
  char* end = nullptr;
  const double x = std::strtod(value->c_str(), &end);
  if (end == value->c_str() || *end != ',') return std::nullopt;
  const char* rest = end + 1;
  const double y = std::strtod(rest, &end);
  if (end == rest || !std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
  return Vec2{x, y};
}

const std::vector<double>& Seismogram::component(const std::string& name) const {
  if (name == "vx") return vx;
  if (name == "vy") return vy;
  if (name == "ux") return ux;
  if (name == "uy") return uy;
  throw InputError("unknown seismogram component '" + name + "'; use vx, vy, ux or uy");
}

Seismogram read_seismogram_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open seismogram '" + path + "'");
  Seismogram s;
  s.path = path;
  std::string line;
  std::size_t line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    if (line[0] == '#') {
      s.comments.push_back(line.substr(1));
      continue;
    }
    if (!header_seen) {
      if (line != "t,vx,vy,ux,uy")
        throw InputError(strprintf("%s:%zu: expected the header 't,vx,vy,ux,uy', found '%s'",
                                   path.c_str(), line_no, line.c_str()));
      header_seen = true;
      continue;
    }
    double v[5];
    const char* p = line.c_str();
    for (int k = 0; k < 5; ++k) {
      char* end = nullptr;
      errno = 0;
      v[k] = std::strtod(p, &end);
      // ERANGE on underflow only means a subnormal value (the leading edge of a wave).
      const bool overflow = errno == ERANGE && std::fabs(v[k]) > 1.0;
      if (end == p || overflow || !std::isfinite(v[k]))
        throw InputError(strprintf("%s:%zu: column %d is not a finite number", path.c_str(),
                                   line_no, k + 1));
      p = end;
      if (k < 4) {
        if (*p != ',')
          throw InputError(strprintf("%s:%zu: expected 5 comma-separated numbers", path.c_str(),
                                     line_no));
        ++p;
      }
    }
    if (*p != '\0')
      throw InputError(strprintf("%s:%zu: trailing characters after 5 numbers", path.c_str(),
                                 line_no));
    if (!s.t.empty() && !(v[0] > s.t.back()))
      throw InputError(strprintf("%s:%zu: times must increase", path.c_str(), line_no));
    s.t.push_back(v[0]);
    s.vx.push_back(v[1]);
    s.vy.push_back(v[2]);
    s.ux.push_back(v[3]);
    s.uy.push_back(v[4]);
  }
  if (!header_seen) throw InputError(path + ": no 't,vx,vy,ux,uy' header line; not a seismogram");
  if (s.t.size() < 2) throw InputError(path + ": fewer than 2 samples");
  return s;
}

}  // namespace hpmseis::postproc
