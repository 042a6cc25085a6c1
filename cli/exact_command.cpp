#include <cmath>
#include <filesystem>

#include "cli/commands.hpp"
#include "cli/pipeline.hpp"
#include "cli/run_log.hpp"
#include "cli/scene.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "postproc/green2d.hpp"
#include "postproc/seismogram_csv.hpp"

namespace fs = std::filesystem;

namespace hpmseis::app {

int exact_command(const ExactOptions& options) {
  RunLog log(options.quiet);
  const Scene scene = load_scene(options.scene, options.sets);
  const Discretisation disc = discretise(scene);
  if (scene.receivers.empty()) throw InputError(scene.path + ": the scene has no [[receiver]]");
  for (std::size_t k = 0; k < scene.sources.size(); ++k)
    if (scene.sources[k].type != solver::SourceType::force)
      throw InputError(strprintf("%s: source.%zu.type: the exact solution exists for \"force\" "
                                 "sources only",
                                 scene.where(strprintf("source.%zu.type", k)).c_str(), k));
  const solver::Material& m = scene.materials[0];
  double f0_max = 0.0;
  for (const auto& s : scene.sources) f0_max = std::max(f0_max, s.wavelet.f0);
  const double dt = options.sample_interval.value_or(1.0 / (100.0 * f0_max));
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw InputError("--sample-interval " + num(dt) + ": must be a positive number of seconds");
  const double n_samples = std::floor(scene.time.duration / dt + 1e-9) + 1.0;
  if (n_samples > 1e7)
    throw InputError(strprintf("--sample-interval %s s gives %.3g samples over %s s; use at most "
                               "1e7 samples (a larger interval)",
                               num(dt).c_str(), n_samples, num(scene.time.duration).c_str()));
  const auto n = static_cast<std::size_t>(n_samples);
  std::vector<double> times(n);
  for (std::size_t k = 0; k < n; ++k) times[k] = static_cast<double>(k) * dt;

  const fs::path dir = fs::path(output_directory(options, scene.output_directory)) / "exact";
  create_output_directory(dir.string());
  log.line("hpmseis " HPMSEIS_VERSION ": exact 2D full-space seismograms for \"" + scene.title + "\"");
  log.line(strprintf("  medium       vp %s m/s, vs %s m/s, rho %s kg/m^3 (homogeneous, unbounded)",
                     num(m.vp).c_str(), num(m.vs).c_str(), num(m.rho).c_str()));
  for (std::size_t r = 0; r < scene.receivers.size(); ++r) {
    const solver::Receiver& rec = scene.receivers[r];
    postproc::ExactSeismogram total;
    total.t = times;
    total.ux.assign(n, 0.0);
    total.uy.assign(n, 0.0);
    total.vx.assign(n, 0.0);
    total.vy.assign(n, 0.0);
    double first_reflection = INFINITY;
    for (const auto& s : scene.sources) {
      const postproc::ExactSeismogram e = postproc::full_space_line_force(
          {m.vp, m.vs, m.rho},
          {s.position, s.direction, s.amplitude, s.wavelet.f0, s.wavelet.t0}, rec.position, times);
      for (std::size_t k = 0; k < n; ++k) {
        total.ux[k] += e.ux[k];
        total.uy[k] += e.uy[k];
        total.vx[k] += e.vx[k];
        total.vy[k] += e.vy[k];
      }
      // Earliest P reflection from the box sides (image sources), minus the wavelet's lead.
      const auto& b = disc.domain;
      const Vec2 images[4] = {{2 * b.xmin - s.position.x, s.position.y},
                              {2 * b.xmax - s.position.x, s.position.y},
                              {s.position.x, 2 * b.ymin - s.position.y},
                              {s.position.x, 2 * b.ymax - s.position.y}};
      for (const Vec2& img : images)
        first_reflection = std::min(first_reflection, norm(img - rec.position) / m.vp +
                                                          s.wavelet.t0 - 1.0 / s.wavelet.f0);
    }
    postproc::SeismogramInfo info;
    info.receiver = rec.name;
    info.requested = rec.position;
    info.used = rec.position;
    if (!scene.sources.empty()) info.source = scene.sources.front().position;
    info.method = "exact 2D full-space line force (Hankel-function Green's tensor)";
    info.scene = scene.path;
    info.sample_interval = dt;
    info.notes.push_back(strprintf("box reflections (absent here) would reach this receiver from "
                                   "t = %.4f s",
                                   first_reflection));
    postproc::SeismogramCsvWriter w((dir / (rec.name + ".csv")).string(), info);
    for (std::size_t k = 0; k < n; ++k) w.append(times[k], total.vx[k], total.vy[k], total.ux[k], total.uy[k]);
    w.close();
    log.line(strprintf("  %-12s %s (box reflections would arrive from t = %.4f s)", rec.name.c_str(),
                       (dir / (rec.name + ".csv")).string().c_str(), first_reflection));
  }
  return 0;
}

}  // namespace hpmseis::app
