#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cli/commands.hpp"
#include "cli/pipeline.hpp"
#include "cli/run_log.hpp"
#include "cli/scene.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "postproc/green2d.hpp"
#include "postproc/lamb2d.hpp"
#include "postproc/seismogram_csv.hpp"

namespace fs = std::filesystem;

namespace hpmseis::app {

namespace {

/// Refuses a scene that is not Lamb's problem: a box whose top is the surface, receivers on it,
/// sources at or below it. Returns the surface's y.
double check_half_space(const Scene& scene, const Discretisation& disc) {
  const auto& b = disc.domain;
  if (b.type != "box")
    throw InputError(scene.where("domain.type") + ": --half-space needs a \"box\" domain (its "
                     "top is the free surface of the half-space), not \"" + b.type + "\"");
  const double tol = 1e-9 * std::max(1.0, b.xmax - b.xmin);
  for (std::size_t r = 0; r < disc.receivers.size(); ++r)
    if (std::fabs(disc.receivers[r].position.y - b.ymax) > tol)
      throw InputError(strprintf("%s: receiver '%s' at y = %s m is not on the surface y = %s m; "
                                 "the exact half-space solution is for surface receivers "
                                 "(set on_surface = true)",
                                 scene.where(strprintf("receiver.%zu.position", r)).c_str(),
                                 disc.receivers[r].name.c_str(),
                                 num(disc.receivers[r].position.y).c_str(), num(b.ymax).c_str()));
  for (std::size_t k = 0; k < disc.sources.size(); ++k)
    if (disc.sources[k].position.y > b.ymax + tol)
      throw InputError(strprintf("%s: the source lies above the surface y = %s m",
                                 scene.where(strprintf("source.%zu.position", k)).c_str(),
                                 num(b.ymax).c_str()));
  return b.ymax;
}

}  // namespace

int exact_command(const ExactOptions& options) {
  RunLog log(options.quiet);
  const Scene scene = load_scene(options.scene, options.sets);
  // The exact solutions are of an unbounded medium: a box approximates it until its sides
  // reflect; a terrain profile or a gmsh model does not (its free surface would be ignored).
  // (--half-space checks for a box below.)
  if (!options.half_space && scene.domain_type != "box")
    throw InputError(strprintf(
        "%s: domain.type = \"%s\": `hpmseis exact` computes the exact solution of an unbounded "
        "homogeneous medium (or, with --half-space, of a half-space under the flat top of a "
        "box), which a %s domain is not: its free surface would be ignored. Use a box domain, or "
        "compare with a finer run of another method (--method fem)",
        scene.where("domain.type").c_str(), scene.domain_type.c_str(),
        scene.domain_type.c_str()));
  const Discretisation disc = place_points(scene);  // used positions; no particles needed
  if (scene.receivers.empty()) throw InputError(scene.path + ": the scene has no [[receiver]]");
  if (scene.initial_wave)
    throw InputError(scene.where("initial_wave") + ": [initial_wave]: `hpmseis exact` computes "
                     "the response to sources; an initial wave's exact motion is the wave itself");
  for (std::size_t k = 0; k < scene.sources.size(); ++k) {
    const auto& s = scene.sources[k];
    const bool ok = s.type == solver::SourceType::force ||
                    (s.type == solver::SourceType::moment && !options.half_space);
    if (!ok)
      throw InputError(strprintf("%s: source.%zu.type: the exact %s solution exists for %s only",
                                 scene.where(strprintf("source.%zu.type", k)).c_str(), k,
                                 options.half_space ? "half-space" : "full-space",
                                 options.half_space ? "\"force\" sources"
                                                    : "\"force\" and moment-tensor sources"));
    if (s.wavelet.type != solver::WaveletType::ricker)
      throw InputError(strprintf("%s: source.%zu.wavelet: the exact solutions are implemented for "
                                 "the Ricker wavelet only, not \"%s\"",
                                 scene.where(strprintf("source.%zu.wavelet", k)).c_str(), k,
                                 solver::wavelet_name(s.wavelet.type)));
  }
  if (scene.materials.size() != 1)
    throw InputError(scene.path + ": the exact solution is for one homogeneous [[material]]; the "
                     "scene has " + std::to_string(scene.materials.size()));
  const double surface_y = options.half_space ? check_half_space(scene, disc) : 0.0;
  const solver::Material& m = scene.materials[0];
  if (m.grid)
    throw InputError(scene.where("material.0.grid") + ": material.0.grid: the exact solution is for "
                     "a homogeneous medium, not a gridded model");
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

  // The solution at each receiver from each source, over two samples: a receiver it cannot
  // be evaluated at (on a source) is an error that names it before anything is written.
  auto exact_at = [&](std::size_t r, const solver::PointSource& s, const std::vector<double>& t) {
    const Vec2 p = disc.receivers[r].position;
    try {
      return options.half_space
                 ? postproc::lamb_line_force({m.vp, m.vs, m.rho, surface_y},
                                             {s.position.x, surface_y - s.position.y, s.direction,
                                              s.amplitude, s.wavelet.f0, s.wavelet.t0},
                                             p.x, t)
             : s.type == solver::SourceType::moment
                 ? postproc::full_space_moment({m.vp, m.vs, m.rho},
                                               {s.position, s.moment.xx, s.moment.yy, s.moment.xy,
                                                s.wavelet.f0, s.wavelet.t0},
                                               p, t)
                 : postproc::full_space_line_force(
                       {m.vp, m.vs, m.rho},
                       {s.position, s.direction, s.amplitude, s.wavelet.f0, s.wavelet.t0}, p, t);
    } catch (const InputError& e) {
      throw InputError(strprintf("%s: receiver '%s' at (%s, %s) m: %s",
                                 scene.where(strprintf("receiver.%zu.position", r)).c_str(),
                                 disc.receivers[r].name.c_str(), num(p.x).c_str(),
                                 num(p.y).c_str(), e.what()));
    }
  };
  const std::vector<double> probe = {times.front(), times.back()};
  for (std::size_t r = 0; r < disc.receivers.size(); ++r)
    for (const auto& s : disc.sources) (void)exact_at(r, s, probe);

  const std::string base = output_directory(options, scene.output_directory);
  check_output_directory(base, output_option(options));
  const fs::path dir = fs::path(base) / "exact";
  create_output_directory(dir.string(), output_option(options));
  const char* what = options.half_space ? "half-space (Lamb's problem)" : "full-space";
  log.line("hpmseis " HPMSEIS_VERSION ": exact 2D " + std::string(what) + " seismograms for \"" +
           scene.title + "\"");
  log.line(strprintf("  medium       vp %s m/s, vs %s m/s, rho %s kg/m^3 (homogeneous, %s)",
                     num(m.vp).c_str(), num(m.vs).c_str(), num(m.rho).c_str(),
                     options.half_space
                         ? ("free surface y = " + num(surface_y) + " m, unbounded below").c_str()
                         : "unbounded"));
  for (std::size_t r = 0; r < disc.receivers.size(); ++r) {
    const solver::Receiver& rec = disc.receivers[r];
    postproc::ExactSeismogram total;
    total.t = times;
    total.ux.assign(n, 0.0);
    total.uy.assign(n, 0.0);
    total.vx.assign(n, 0.0);
    total.vy.assign(n, 0.0);
    double first_reflection = INFINITY;
    for (const auto& s : disc.sources) {
      const postproc::ExactSeismogram e = exact_at(r, s, times);
      for (std::size_t k = 0; k < n; ++k) {
        total.ux[k] += e.ux[k];
        total.uy[k] += e.uy[k];
        total.vx[k] += e.vx[k];
        total.vy[k] += e.vy[k];
      }
      // Earliest P reflection from the box sides that the exact medium does not have (image
      // sources; the top is the surface itself in the half-space), minus the wavelet's lead.
      const auto& b = disc.domain;
      const Vec2 images[4] = {{2 * b.xmin - s.position.x, s.position.y},
                              {2 * b.xmax - s.position.x, s.position.y},
                              {s.position.x, 2 * b.ymin - s.position.y},
                              {s.position.x, 2 * b.ymax - s.position.y}};
      for (int side = 0; side < (options.half_space ? 3 : 4); ++side)
        first_reflection = std::min(first_reflection, norm(images[side] - rec.position) / m.vp +
                                                          s.wavelet.t0 - 1.0 / s.wavelet.f0);
    }
    postproc::SeismogramInfo info;
    info.receiver = rec.name;
    info.requested = rec.position;
    info.used = rec.position;
    if (!disc.sources.empty()) info.source = disc.sources.front().position;
    info.method = options.half_space
                      ? "exact 2D half-space line force (Lamb's problem, wavenumber integration)"
                      : "exact 2D full-space line force or moment tensor (Hankel-function "
                        "Green's tensor)";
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
