#include "cli/time_dispersion_output.hpp"

#include <cmath>
#include <filesystem>
#include <optional>

#include "core/error.hpp"
#include "core/format.hpp"

namespace fs = std::filesystem;

namespace hpmseis::app {

postproc::SourceTimeFunction source_time_function(const std::vector<solver::PointSource>& sources) {
  postproc::SourceTimeFunction s;
  if (sources.empty()) return s;
  const solver::Wavelet w = sources.front().wavelet;
  s.value = [w](double t) { return w.value(t); };
  if (w.type == solver::WaveletType::sampled) {
    s.t_begin = w.t0 + w.samples->t.front();
    s.t_end = w.t0 + w.samples->t.back();
    for (double t : w.samples->t) s.breaks.push_back(w.t0 + t);  // the cubic pieces' ends
  } else {
    // |s| < 3e-18 of its peak beyond pi^2 f0^2 (t - t0)^2 = 45 (Ricker, Gaussian and its
    // derivative alike).
    const double half = std::sqrt(45.0) / (M_PI * w.f0);
    s.t_begin = w.t0 - half;
    s.t_end = w.t0 + half;
  }
  // The force and moment sources act from the opening half kick of the first step (weight 1/2
  // of s(0)), the velocity injection from step 1 on (weight 0); s(0) is negligible for any
  // wavelet that starts at rest, so a mix takes 1/2.
  bool all_velocity = true;
  for (const solver::PointSource& src : sources)
    all_velocity = all_velocity && src.type == solver::SourceType::velocity;
  s.first_weight = all_velocity ? 0.0 : 0.5;
  return s;
}

TimeDispersionOutput write_time_dispersion_removed(const std::string& seismogram_dir,
                                                   const std::vector<postproc::SeismogramInfo>& infos,
                                                   const std::vector<solver::PointSource>& sources,
                                                   double dt, int sample_every) {
  TimeDispersionOutput out;
  if (infos.empty()) return out;
  const postproc::SourceTimeFunction stf = source_time_function(sources);
  std::optional<postproc::TimeDispersionFilter> filter;
  const double interval = sample_every * dt;
  for (const postproc::SeismogramInfo& info : infos) {
    const std::string raw = (fs::path(seismogram_dir) / (info.receiver + ".csv")).string();
    postproc::Seismogram s;
    try {
      s = postproc::read_seismogram_csv(raw);
    } catch (const InputError& e) {
      throw RuntimeFailure(std::string("time-dispersion removal: cannot read back ") + e.what());
    }
    // The samples must be the run's: t_k = k * interval from 0.
    for (std::size_t k = 0; k < s.t.size(); ++k)
      if (std::fabs(s.t[k] - static_cast<double>(k) * interval) > 1e-9 * interval * (1.0 + k))
        throw RuntimeFailure(strprintf(
            "time-dispersion removal: %s: sample %zu is at t = %s s, not at %zu x %s s as the run "
            "wrote it; the file was changed",
            raw.c_str(), k, num(s.t[k]).c_str(), k, num(interval).c_str()));
    if (!filter)
      filter.emplace(postproc::TimeDispersionFilter::for_source(dt, sample_every, s.t.size(), stf));
    if (s.t.size() != filter->n_samples())
      throw RuntimeFailure(strprintf("time-dispersion removal: %s has %zu samples, the other "
                                     "receivers %zu; the file was changed",
                                     raw.c_str(), s.t.size(), filter->n_samples()));
    std::vector<const std::vector<double>*> columns{&s.vx, &s.vy, &s.ux, &s.uy};
    std::vector<postproc::TraceKind> kinds{postproc::TraceKind::velocity,
                                           postproc::TraceKind::velocity,
                                           postproc::TraceKind::displacement,
                                           postproc::TraceKind::displacement};
    for (const auto& e : s.extra) {  // acceleration, strain, pressure: linear in u^n
      columns.push_back(&e);
      kinds.push_back(postproc::TraceKind::displacement);
    }
    const std::vector<std::vector<double>> c = filter->apply(columns, kinds);
    postproc::SeismogramInfo tdc = info;
    tdc.notes.push_back("time_dispersion: removed; " + filter->describe() +
                        " (docs/postproc.md); the raw trace is " + info.receiver + ".csv");
    postproc::SeismogramCsvWriter w((fs::path(seismogram_dir) / (info.receiver + ".tdc.csv")).string(), tdc);
    std::vector<double> extra(c.size() - 4);
    for (std::size_t k = 0; k < s.t.size(); ++k) {
      for (std::size_t e = 4; e < c.size(); ++e) extra[e - 4] = c[e][k];
      w.append(s.t[k], c[0][k], c[1][k], c[2][k], c[3][k], extra.data(), extra.size());
    }
    w.close();
    ++out.files;
  }
  out.description = filter->describe();
  out.band_hz = filter->band().end / (2.0 * M_PI);
  out.taper_start_hz = filter->band().taper_start / (2.0 * M_PI);
  out.clipped = filter->band().clipped;
  return out;
}

}  // namespace hpmseis::app
