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
  std::string header = "t,vx,vy,ux,uy";
  for (const auto& [name, meaning] : info.extra_columns) {
    file_.line("# column " + name + ": " + meaning);
    header += "," + name;
  }
  file_.line(header);
  file_.flush();
}

void SeismogramCsvWriter::append(double t, double vx, double vy, double ux, double uy,
                                 const double* extra, std::size_t n_extra) {
  std::string row = strprintf("%.12g,%.9e,%.9e,%.9e,%.9e", t, vx, vy, ux, uy);
  for (std::size_t k = 0; k < n_extra; ++k) row += strprintf(",%.9e", extra[k]);
  file_.line(row);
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
  for (std::size_t k = 0; k < extra_names.size(); ++k)
    if (extra_names[k] == name) return extra[k];
  std::string list = "vx, vy, ux, uy";
  for (const std::string& e : extra_names) list += ", " + e;
  throw InputError(path + ": no seismogram component '" + name + "'; it has " + list);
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
      const std::string base = "t,vx,vy,ux,uy";
      if (line.compare(0, base.size(), base) != 0 || (line.size() > base.size() && line[base.size()] != ','))
        throw InputError(strprintf("%s:%zu: expected the header 't,vx,vy,ux,uy', found '%s'",
                                   path.c_str(), line_no, line.c_str()));
      std::stringstream names(line.substr(base.size()));
      for (std::string name; std::getline(names, name, ',');)
        if (!name.empty()) s.extra_names.push_back(name);
      s.extra.assign(s.extra_names.size(), {});
      header_seen = true;
      continue;
    }
    const int columns = 5 + static_cast<int>(s.extra_names.size());
    std::vector<double> v(static_cast<std::size_t>(columns));
    const char* p = line.c_str();
    for (int k = 0; k < columns; ++k) {
      char* end = nullptr;
      errno = 0;
      v[k] = std::strtod(p, &end);
      // ERANGE on underflow only means a subnormal value (the leading edge of a wave).
      const bool overflow = errno == ERANGE && std::fabs(v[k]) > 1.0;
      if (end == p || overflow || !std::isfinite(v[k]))
        throw InputError(strprintf("%s:%zu: column %d is not a finite number", path.c_str(),
                                   line_no, k + 1));
      p = end;
      if (k < columns - 1) {
        if (*p != ',')
          throw InputError(strprintf("%s:%zu: expected %d comma-separated numbers", path.c_str(),
                                     line_no, columns));
        ++p;
      }
    }
    if (*p != '\0')
      throw InputError(strprintf("%s:%zu: trailing characters after %d numbers", path.c_str(),
                                 line_no, columns));
    if (!s.t.empty() && !(v[0] > s.t.back()))
      throw InputError(strprintf("%s:%zu: times must increase", path.c_str(), line_no));
    s.t.push_back(v[0]);
    s.vx.push_back(v[1]);
    s.vy.push_back(v[2]);
    s.ux.push_back(v[3]);
    s.uy.push_back(v[4]);
    for (std::size_t k = 0; k < s.extra.size(); ++k) s.extra[k].push_back(v[5 + k]);
  }
  if (!header_seen) throw InputError(path + ": no 't,vx,vy,ux,uy' header line; not a seismogram");
  if (s.t.size() < 2) throw InputError(path + ": fewer than 2 samples");
  return s;
}

}  // namespace hpmseis::postproc
