#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "postproc/json.hpp"
#include "postproc/misfit.hpp"
#include "postproc/seismogram_csv.hpp"

namespace hpmseis::app {
namespace {

/// Positions in the headers (written with 10 digits) that agree to a millimetre are the same.
bool same_place(std::optional<Vec2> p, std::optional<Vec2> q) {
  return p && q && norm(*p - *q) <= 1e-3;
}

std::string place(std::optional<Vec2> p) {
  return p ? strprintf("(%s, %s) m", num(p->x).c_str(), num(p->y).c_str()) : std::string("?");
}

/// Refuses two traces whose headers say they are of different receivers or sources (a
/// receiver is the same when its requested or its used positions agree: FEM may move a
/// surface receiver onto a mesh edge, on_surface ones are moved by each method alike).
void check_same_setup(const postproc::Seismogram& a, const postproc::Seismogram& b) {
  const std::string advice = "; compare the same receiver of two runs of one scene (or give "
                             "--force to compare anyway)";
  const auto ra = a.comment_position("requested_position_m"), rb = b.comment_position("requested_position_m");
  const auto ua = a.comment_position("used_position_m"), ub = b.comment_position("used_position_m");
  if ((ra || ua) && (rb || ub) && !same_place(ra, rb) && !same_place(ua, ub))
    throw InputError(strprintf(
        "%s is receiver '%s' at %s, %s is receiver '%s' at %s: not the same receiver%s",
        a.path.c_str(), a.comment("receiver").value_or("?").c_str(), place(ua ? ua : ra).c_str(),
        b.path.c_str(), b.comment("receiver").value_or("?").c_str(), place(ub ? ub : rb).c_str(),
        advice.c_str()));
  const auto sa = a.comment_position("source_position_m"), sb = b.comment_position("source_position_m");
  if (sa && sb && !same_place(sa, sb))
    throw InputError(strprintf("%s has its source at %s, %s at %s: not the same source%s",
                               a.path.c_str(), place(sa).c_str(), b.path.c_str(),
                               place(sb).c_str(), advice.c_str()));
}

}  // namespace

int compare_command(const CompareOptions& o) {
  const postproc::Seismogram a = postproc::read_seismogram_csv(o.trace);
  const postproc::Seismogram b = postproc::read_seismogram_csv(o.reference);
  if (!o.force) check_same_setup(a, b);
  double t1 = std::max(a.t.front(), b.t.front()), t2 = std::min(a.t.back(), b.t.back());
  if (!o.window) {
    // The common span: refused when it is a small part of the shorter trace (the traces are
    // of different runs or cut differently; a window says which part is meant).
    const double shorter = std::min(a.t.back() - a.t.front(), b.t.back() - b.t.front());
    if (!(t2 > t1))
      throw InputError(strprintf("%s spans %s to %s s and %s spans %s to %s s: their times do not "
                                 "overlap",
                                 a.path.c_str(), num(a.t.front()).c_str(), num(a.t.back()).c_str(),
                                 b.path.c_str(), num(b.t.front()).c_str(), num(b.t.back()).c_str()));
    if (t2 - t1 < 0.5 * shorter && !o.force)
      throw InputError(strprintf(
          "%s spans %s to %s s and %s spans %s to %s s: they share only [%s, %s] s, %.0f %% of "
          "the shorter one; give the window to compare with --window t1,t2 (or --force)",
          a.path.c_str(), num(a.t.front()).c_str(), num(a.t.back()).c_str(), b.path.c_str(),
          num(b.t.front()).c_str(), num(b.t.back()).c_str(), num(t1).c_str(), num(t2).c_str(),
          100.0 * (t2 - t1) / shorter));
  }
  if (o.window) {
    const std::size_t comma = o.window->find(',');
    try {
      if (comma == std::string::npos) throw std::invalid_argument("");
      t1 = std::stod(o.window->substr(0, comma));
      t2 = std::stod(o.window->substr(comma + 1));
    } catch (const std::exception&) {
      throw InputError("--window " + *o.window + ": expected two times in s, e.g. --window 0.05,0.2");
    }
    if (!std::isfinite(t1) || !std::isfinite(t2) || !(t2 > t1))
      throw InputError("--window " + *o.window + ": two finite times, the end after the start");
  }
  if (!(o.max_shift >= 0.0) || !(o.max_shift <= t2 - t1))
    throw InputError(strprintf("--max-shift %s: must lie between 0 and the window length %s s",
                               num(o.max_shift).c_str(), num(t2 - t1).c_str()));
  std::stringstream check(o.components);
  for (std::string c; std::getline(check, c, ',');) (void)a.component(c);  // unknown name: error
  postproc::Json out = postproc::Json::object();
  out["trace"] = o.trace;
  out["reference"] = o.reference;
  out["window"] = postproc::Json::array();
  out["window"].push_back(t1);
  out["window"].push_back(t2);
  // What is compared: without --window the whole common span, every arrival in it.
  std::vector<std::string> notes;
  if (!o.window)
    notes.push_back("the whole common span of the two traces is compared: every arrival in it, "
                    "reflections from the model's sides included; give --window t1,t2 to "
                    "compare one phase");
  const auto da = a.comment("sample_interval_s"), db = b.comment("sample_interval_s");
  if (da && db && std::fabs(std::atof(da->c_str()) - std::atof(db->c_str())) >
                      1e-9 * std::fabs(std::atof(db->c_str())))
    notes.push_back("the trace (sampled every " + *da + " s) is interpolated linearly onto the "
                    "reference's samples (every " + *db + " s)");
  const auto na = a.comment("receiver"), nb = b.comment("receiver");
  if (na && nb && *na != *nb)
    notes.push_back("the receivers are named '" + *na + "' and '" + *nb + "'" +
                    (o.force ? std::string(" (--force: their positions were not checked)")
                             : std::string(" (same position)")));
  out["window_is_whole_trace"] = !o.window;
  out["notes"] = postproc::Json::array();
  for (const std::string& n : notes) out["notes"].push_back(n);
  if (!o.json) {
    std::printf("%s vs reference %s, window [%.6g, %.6g] s\n", o.trace.c_str(),
                o.reference.c_str(), t1, t2);
    for (const std::string& n : notes) std::printf("note: %s\n", n.c_str());
    std::printf("%-4s %12s %12s %14s %12s %14s\n", "comp", "rel_L2", "rel_max", "shift_s",
                "amp_ratio", "rel_L2_shifted");
  }
  std::stringstream comps(o.components);
  std::string c;
  while (std::getline(comps, c, ',')) {
    const postproc::WaveformFit f = postproc::compare_waveforms(
        {&a.t, &a.component(c)}, {&b.t, &b.component(c)}, t1, t2, o.max_shift);
    postproc::Json cj = postproc::Json::object();
    cj["relative_l2"] = f.relative_l2;
    cj["relative_max"] = f.relative_max;
    cj["time_shift"] = f.time_shift;
    cj["amplitude_ratio"] = f.amplitude_ratio;
    cj["relative_l2_shifted"] = f.relative_l2_shifted;
    out[c] = cj;
    if (!o.json)
      std::printf("%-4s %12.4e %12.4e %14.6e %12.6f %14.4e\n", c.c_str(), f.relative_l2,
                  f.relative_max, f.time_shift, f.amplitude_ratio, f.relative_l2_shifted);
  }
  if (o.json) std::fputs(out.dump().c_str(), stdout);
  return 0;
}

}  // namespace hpmseis::app
