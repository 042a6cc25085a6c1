// hpmseis plot: PNG figures of runs (postproc/plots.hpp): hodograms, overlays, record
// sections, snapshot images. Inputs are the run's own files (seismogram CSVs, snapshots).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <tuple>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "postproc/plots.hpp"
#include "postproc/virtual_display.hpp"
#include "postproc/seismogram_csv.hpp"

namespace fs = std::filesystem;

namespace hpmseis::app {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

/// "t1,t2" in s, or the whole common span when absent.
std::pair<double, double> parse_window(const std::optional<std::string>& w, double t_min, double t_max) {
  if (!w) return {t_min, t_max};
  const auto parts = split(*w, ',');
  double a = NAN, b = NAN;
  try {
    if (parts.size() != 2) throw std::invalid_argument("");
    a = std::stod(parts[0]);
    b = std::stod(parts[1]);
  } catch (const std::exception&) {
    throw InputError("--window " + *w + ": expected two times in s, e.g. --window 0.05,0.3");
  }
  if (!std::isfinite(a) || !std::isfinite(b) || !(b > a))
    throw InputError("--window " + *w + ": two finite times, the end after the start");
  return {a, b};
}

postproc::Figure figure(const PlotOptions& o) {
  postproc::Figure fig;
  fig.path = o.output;
  fig.title = o.title;
  if (o.size.empty()) return fig;
  std::smatch m;
  if (!std::regex_match(o.size, m, std::regex("([0-9]{3,4})x([0-9]{3,4})")))
    throw InputError("--size " + o.size + ": expected WIDTHxHEIGHT in pixels, e.g. 1200x800");
  fig.width = std::stoi(m[1]);
  fig.height = std::stoi(m[2]);
  return fig;
}

/// The seismogram files of a run in the scene's receiver order, from its summary.json
/// ("file": "seismograms/NAME.csv" entries); empty when there is none.
std::vector<std::string> scene_order_seismograms(const std::string& run) {
  std::ifstream in(fs::path(run) / "summary.json");
  if (!in) return {};
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  std::vector<std::string> files;
  const std::regex entry("\"file\": *\"(seismograms/[^\"]+\\.csv)\"");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), entry); it != std::sregex_iterator(); ++it) {
    const fs::path f = fs::path(run) / (*it)[1].str();
    if (fs::is_regular_file(f)) files.push_back(f.string());
  }
  return files;
}

/// The seismograms named by the inputs: CSV files, or run directories (their seismograms/
/// *.csv, in the scene's receiver order), filtered by --receivers (in that order).
std::vector<postproc::Seismogram> load_seismograms(const PlotOptions& o) {
  std::vector<std::string> files;
  for (const std::string& in : o.inputs) {
    if (fs::is_directory(in)) {
      const fs::path dir = fs::path(in) / "seismograms";
      if (!fs::is_directory(dir))
        throw InputError(in + ": a run directory has a seismograms/ folder; this one has none");
      std::vector<std::string> found = scene_order_seismograms(in);
      if (found.empty()) {  // no summary.json (e.g. `hpmseis exact` output): name order
        for (const auto& e : fs::directory_iterator(dir))
          if (e.path().extension() == ".csv") found.push_back(e.path().string());
        std::sort(found.begin(), found.end());
      }
      if (found.empty()) throw InputError(dir.string() + ": no seismogram (.csv) files");
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(in)) {
      files.push_back(in);
    } else {
      throw InputError(in + ": no such file or run directory");
    }
  }
  std::vector<postproc::Seismogram> all;
  for (const std::string& f : files) all.push_back(postproc::read_seismogram_csv(f));
  if (o.receivers.empty()) return all;
  std::vector<postproc::Seismogram> picked;
  for (const std::string& name : o.receivers) {
    auto it = std::find_if(all.begin(), all.end(), [&](const postproc::Seismogram& s) {
      return s.comment("receiver").value_or(fs::path(s.path).stem().string()) == name;
    });
    if (it == all.end()) {
      std::string list;
      for (const auto& s : all) list += (list.empty() ? "" : ", ") + s.comment("receiver").value_or("?");
      throw InputError("--receivers: no receiver '" + name + "' among: " + list);
    }
    picked.push_back(*it);
  }
  return picked;
}

std::string receiver_name(const postproc::Seismogram& s) {
  return s.comment("receiver").value_or(fs::path(s.path).stem().string());
}

void check_component(const std::string& c) {
  if (c != "vx" && c != "vy" && c != "ux" && c != "uy")
    throw InputError("--component " + c + ": use vx, vy, ux or uy");
}

int plot_hodogram(const PlotOptions& o) {
  if (o.quantity != "displacement" && o.quantity != "velocity")
    throw InputError("--quantity " + o.quantity + ": use displacement or velocity");
  const auto seis = load_seismograms(o);
  const bool disp = o.quantity == "displacement";
  std::vector<postproc::Hodogram> panels;
  for (const auto& s : seis) {
    const auto [t1, t2] = parse_window(o.window, s.t.front(), s.t.back());
    postproc::Hodogram h;
    h.name = receiver_name(s);
    h.unit = disp ? "m" : "m/s";
    const auto& hx = disp ? s.ux : s.vx;
    const auto& vy = disp ? s.uy : s.vy;
    for (std::size_t k = 0; k < s.t.size(); ++k)
      if (s.t[k] >= t1 && s.t[k] <= t2) {
        h.t.push_back(s.t[k]);
        h.horizontal.push_back(hx[k]);
        h.vertical.push_back(vy[k]);
      }
    const auto src = s.comment_position("source_position_m");
    const auto rec = s.comment_position("used_position_m");
    if (src && rec && rec->x != src->x) h.propagation = rec->x > src->x ? 1 : -1;
    panels.push_back(std::move(h));
  }
  postproc::plot_hodograms(figure(o), panels);
  for (const auto& h : panels) {
    const postproc::RotationSense r = postproc::rotation_sense(h);
    const std::string mode = !r.mode.empty()        ? ", " + r.mode
                             : r.sense == "linear" ? std::string()
                                                   : " (source position unknown)";
    std::printf("%s: %s%s, minor/major axis %.3f, %zu samples in [%.6g, %.6g] s\n", h.name.c_str(),
                r.sense.c_str(), mode.c_str(),
                r.ellipticity, h.t.size(), h.t.front(), h.t.back());
  }
  std::printf("wrote %s\n", o.output.c_str());
  return 0;
}

int plot_overlay(const PlotOptions& o) {
  check_component(o.component);
  if (o.inputs.size() < 2) throw InputError("an overlay needs two or more seismogram CSV files (the first is the reference)");
  std::vector<postproc::Waveform> waves;
  double t_min = -INFINITY, t_max = INFINITY;
  for (std::size_t k = 0; k < o.inputs.size(); ++k) {
    if (!fs::is_regular_file(o.inputs[k])) throw InputError(o.inputs[k] + ": no such seismogram file");
    const postproc::Seismogram s = postproc::read_seismogram_csv(o.inputs[k]);
    postproc::Waveform w;
    w.label = k < o.labels.size() ? o.labels[k] : s.comment("method").value_or(o.inputs[k]);
    w.t = s.t;
    w.v = s.component(o.component);
    t_min = std::max(t_min, s.t.front());
    t_max = std::min(t_max, s.t.back());
    waves.push_back(std::move(w));
  }
  if (o.labels.size() > waves.size()) throw InputError("--labels: more labels than seismograms");
  const auto [t1, t2] = parse_window(o.window, t_min, t_max);
  const std::vector<double> misfit = postproc::plot_overlay(figure(o), waves, o.component, t1, t2);
  for (std::size_t k = 0; k < misfit.size(); ++k)
    std::printf("%s vs %s: relative L2 misfit %.4f %% on [%.6g, %.6g] s\n", waves[k + 1].label.c_str(),
                waves[0].label.c_str(), 100.0 * misfit[k], t1, t2);
  std::printf("wrote %s\n", o.output.c_str());
  return 0;
}

int plot_section(const PlotOptions& o) {
  check_component(o.component);
  const auto seis = load_seismograms(o);
  std::vector<postproc::SectionTrace> traces;
  std::optional<Vec2> source;
  double t_min = -INFINITY, t_max = INFINITY;
  for (const auto& s : seis) {
    const auto rec = s.comment_position("used_position_m");
    if (!rec) throw InputError(s.path + ": no '# used_position_m:' comment; a record section needs receiver positions");
    if (!source) source = s.comment_position("source_position_m");
    postproc::SectionTrace tr;
    tr.label = receiver_name(s);
    tr.offset = o.along == "x" ? rec->x : rec->y;
    tr.t = s.t;
    tr.v = s.component(o.component);
    t_min = std::max(t_min, s.t.front());
    t_max = std::min(t_max, s.t.back());
    traces.push_back(std::move(tr));
  }
  if (o.along != "x" && o.along != "y") throw InputError("--along " + o.along + ": use x or y");
  std::vector<postproc::ArrivalLine> arrivals;
  const auto speeds = split(o.speeds, ',');
  if (!speeds.empty() && !source)
    throw InputError("--speeds: the seismograms do not name the source position (older files); drop --speeds");
  for (const std::string& sp : speeds) {
    double v = NAN;
    try {
      v = std::stod(sp);
    } catch (const std::exception&) {
    }
    if (!(v > 0.0) || !std::isfinite(v)) throw InputError("--speeds " + o.speeds + ": positive speeds in m/s, e.g. 4000,2310,2124");
    arrivals.push_back({strprintf("%g m/s", v), v, o.t0, o.along == "x" ? source->x : source->y});
  }
  const auto [t1, t2] = parse_window(o.window, t_min, t_max);
  postproc::plot_record_section(figure(o), traces, o.component, t1, t2, o.overlap, arrivals);
  std::printf("wrote %s (%zu traces)\n", o.output.c_str(), traces.size());
  return 0;
}

/// The file of a .pvd series closest to time t (s), and its time.
std::pair<std::string, double> series_file(const std::string& pvd, double t) {
  std::ifstream in(pvd);
  if (!in) throw InputError(pvd + ": cannot open");
  const std::regex entry("timestep=\"([^\"]+)\"[^>]*file=\"([^\"]+)\"");
  std::string line, best;
  double best_dt = INFINITY, best_t = 0.0;
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_search(line, m, entry)) continue;
    const double ti = std::stod(m[1]);
    if (std::fabs(ti - t) < best_dt) {
      best_dt = std::fabs(ti - t);
      best_t = ti;
      best = (fs::path(pvd).parent_path() / m[2].str()).string();
    }
  }
  if (best.empty()) throw InputError(pvd + ": lists no snapshot");
  return {best, best_t};
}

/// Particle spacing of the run a snapshot belongs to (DIR/snapshots/X -> DIR/summary.json).
double run_spacing(const std::string& snapshot) {
  const fs::path summary = fs::path(snapshot).parent_path().parent_path() / "summary.json";
  std::ifstream in(summary);
  if (!in) return 0.0;
  std::stringstream text;
  text << in.rdbuf();
  std::smatch m;
  const std::string s = text.str();
  if (std::regex_search(s, m, std::regex("\"spacing\": *([0-9.eE+-]+)"))) return std::stod(m[1]);
  return 0.0;
}

int plot_snapshot(const PlotOptions& o) {
  if (o.inputs.size() != 1) throw InputError("plot snapshot takes one file (.vtp, .vti, .vtu or a .pvd with --time)");
  std::string file = o.inputs.front();
  std::optional<double> time;
  if (fs::path(file).extension() == ".pvd") {
    if (!o.time) throw InputError(file + ": a series; give --time T (s) to pick the snapshot nearest T");
    std::tie(file, time) = series_file(file, *o.time);
  } else if (o.time) {
    throw InputError("--time applies to a .pvd series, not to " + file);
  }
  const double spacing = o.spacing > 0 ? o.spacing : run_spacing(file);
  const std::string component = o.field_component;
  postproc::Raster r = postproc::raster_snapshot(file, o.field, component, spacing);
  double range = o.range.value_or(0.0);
  if (!o.range) {  // symmetric scale from the 99.5th percentile of |value| (a few hot pixels saturate)
    std::vector<double> a;
    for (double v : r.value)
      if (std::isfinite(v)) a.push_back(std::fabs(v));
    if (!a.empty()) {
      const std::size_t k = std::min(a.size() - 1, static_cast<std::size_t>(0.995 * static_cast<double>(a.size())));
      std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(k), a.end());
      range = a[k];
    }
    if (!(range > 0.0))
      throw InputError(file + ": " + o.field + " is zero everywhere; give --range to plot it anyway");
  }
  std::string label = o.field + (component.empty() ? "" : " (" + component + ")");
  postproc::Figure fig = figure(o);
  if (fig.title.empty()) {
    const std::string when = time ? strprintf("t = %.4g s", *time) : fs::path(file).filename().string();
    fig.title = label + " at " + when + strprintf(", colour scale +-%.3g", range);
  }
  postproc::plot_snapshot(fig, r, label, range);
  std::printf("wrote %s from %s (%d x %d pixels of %.3g m, scale +-%.4g)\n", o.output.c_str(),
              file.c_str(), r.nx, r.ny, r.dx, range);
  return 0;
}

}  // namespace

int plot_command(const PlotOptions& o) {
  if (o.output.empty()) throw InputError("--output FILE.png is required");
  postproc::VirtualDisplay display;  // before VTK renders anything; stopped on return
  if (o.kind == "hodogram") return plot_hodogram(o);
  if (o.kind == "overlay") return plot_overlay(o);
  if (o.kind == "section") return plot_section(o);
  if (o.kind == "snapshot") return plot_snapshot(o);
  throw InputError("unknown plot '" + o.kind + "'; use hodogram, overlay, section or snapshot");
}

}  // namespace hpmseis::app
