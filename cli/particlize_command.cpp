#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

#include "cli/commands.hpp"
#include "cli/pipeline.hpp"
#include "cli/run_log.hpp"
#include "cli/scene.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "particlizer/conforming.hpp"
#include "particlizer/fitted_surface.hpp"
#include "postproc/json.hpp"
#include "solver/hpm/hpm_model.hpp"
#ifdef HPMSEIS_WITH_VTK
#include "postproc/vtk_output.hpp"
#endif

namespace fs = std::filesystem;

namespace hpmseis::app {

int particlize_command(const CommonOptions& options) {
  RunLog log(options.quiet);
  const Scene scene = load_scene(options.scene, options.sets);
  const Discretisation disc = discretise(scene);
  const auto& p = disc.particles;
  // The solver's own check of every particle's A_i (rank and conditioning) ...
  const solver::HpmModel model(p, scene.materials, scene.hpm);
  // ... and the per-particle figures for the file.
  std::vector<int> count;
  std::vector<double> cond;
  particles::neighbourhood_quality(p, scene.hpm.influence_radius * scene.spacing,
                                   scene.hpm.weight, count, cond);

  const fs::path dir = output_directory(options, scene.output_directory);
  create_output_directory(dir.string(), output_option(options));
  log.open((dir / "particlize.log").string());
  std::size_t n_free = 0, n_absorbing = 0;
  for (std::uint8_t f : p.flags) {
    n_free += (f & particles::kFreeSurface) ? 1 : 0;
    n_absorbing += (f & particles::kAbsorbingEdge) ? 1 : 0;
  }
  double worst = 0.0;
  std::size_t worst_i = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (cond[i] > worst) {
      worst = cond[i];
      worst_i = i;
    }
  const auto& f = disc.fill;
  const double area_error = (f.total_volume - f.domain_area) / f.domain_area;
  log.line("hpmseis " HPMSEIS_VERSION ": particles of \"" + scene.title + "\" (" + scene.path + ")");
  log.line("  domain       " + disc.domain.description);
  log.line(strprintf("  particles    %zu (%zu lattice%s), spacing h = %s m, %s surface; fill %.3f s "
                     "(%.3g particles/s)",
                     p.size(), f.n_lattice - f.n_removed,
                     f.n_surface_particles
                         ? strprintf(", %zu on the surface, %zu lattice removed, %zu repaired",
                                     f.n_surface_particles, f.n_removed, f.n_repaired).c_str()
                         : "",
                     num(scene.spacing).c_str(),
                     particles::surface_mode_name(scene.surface), f.seconds, static_cast<double>(p.size()) / std::max(f.seconds, 1e-9)));
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    log.line(strprintf("  material %zu   %s: %zu particles", m, scene.materials[m].name.c_str(),
                       m < f.per_material.size() ? f.per_material[m] : 0));
  if (scene.surface == particles::SurfaceMode::fitted)
    log.line(strprintf("  fitted       %zu columns bent to the free surface (largest shift %s m "
                       "on the top %d rows, faded out by row %d)",
                       f.n_fitted_columns, num(f.max_fit_shift).c_str(), particles::kRigidRows,
                       particles::kFitRows));
  log.line(strprintf("  surface      %zu particles within one spacing of the free surface, %zu of "
                     "an absorbing boundary",
                     n_free, n_absorbing));
  log.line(strprintf("  area         domain %.10g m^2, sum of volumes %.10g m^2 (%+.4f %%)",
                     f.domain_area, f.total_volume, 100.0 * area_error));
  const std::optional<std::string> approximated = fill_warning(f, scene.spacing);
  if (approximated) log.line("  warning      " + *approximated);
  log.line(strprintf("  neighbours   min %zu / mean %.2f / max %zu within %s h; worst cond(A_i) "
                     "%.4g at particle %zu (%s, %s) m",
                     model.min_neighbours, model.mean_neighbours, model.max_neighbours,
                     num(scene.hpm.influence_radius).c_str(), worst, worst_i,
                     num(p.x[worst_i]).c_str(), num(p.y[worst_i]).c_str()));

  std::vector<double> material(p.size()), free_surface(p.size()), neighbours(p.size()),
      distance(p.size()), cond_a(p.size()), vp(p.size()), vs(p.size()), rho(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    material[i] = p.material[i];
    // The medium the solver gives this particle (a gridded model: bilinear at the particle).
    const solver::Material m = scene.materials[p.material[i]].at(p.x[i], p.y[i]);
    vp[i] = m.vp;
    vs[i] = m.vs;
    rho[i] = m.rho;
    free_surface[i] = (p.flags[i] & particles::kFreeSurface) ? 1.0 : 0.0;
    neighbours[i] = count[i];
    distance[i] = std::isfinite(p.surface_distance[i]) ? p.surface_distance[i] : -1.0;
    cond_a[i] = cond[i];
  }
#ifdef HPMSEIS_WITH_VTK
  const std::vector<postproc::PointArray> arrays = {
      {"material_index", 1, material.data(), nullptr},
      {"vp_m_per_s", 1, vp.data(), nullptr},
      {"vs_m_per_s", 1, vs.data(), nullptr},
      {"rho_kg_per_m3", 1, rho.data(), nullptr},
      {"volume_m2", 1, p.volume.data(), nullptr},
      {"neighbours", 1, neighbours.data(), nullptr},
      {"free_surface", 1, free_surface.data(), nullptr},
      {"surface_distance_m", 1, distance.data(), nullptr},
      {"surface_normal", 2, p.normal_x.data(), p.normal_y.data()},
      {"cond_A", 1, cond_a.data(), nullptr}};
  // One file that ParaView and meshio both read (an unstructured grid of vertices, zlib).
  const std::string vtu = (dir / "particles.vtu").string();
  postproc::write_particles_vtu(vtu, p.size(), p.x.data(), p.y.data(), arrays);
  log.line("  wrote        " + vtu + " (ParaView, meshio)");
#endif
  postproc::Json j = postproc::Json::object();
  j["hpmseis_version"] = HPMSEIS_VERSION;
  j["scene"] = scene.path;
  j["domain"] = disc.domain.description;
  j["surface_mode"] = particles::surface_mode_name(scene.surface);
  j["n_fitted_columns"] = f.n_fitted_columns;
  j["max_fit_shift_m"] = f.max_fit_shift;
  j["n_particles"] = p.size();
  j["n_surface_particles"] = f.n_surface_particles;
  j["spacing"] = scene.spacing;
  j["n_free_surface"] = n_free;
  j["n_absorbing_edge"] = n_absorbing;
  j["domain_area"] = f.domain_area;
  j["total_volume"] = f.total_volume;
  j["area_relative_error"] = area_error;
  j["min_neighbours"] = model.min_neighbours;
  j["max_neighbours"] = model.max_neighbours;
  j["mean_neighbours"] = model.mean_neighbours;
  j["max_condition_number"] = worst;
  j["fill_seconds"] = f.seconds;
  j["lost_ground_m2"] = f.lost_area;
  j["removed_unsupported_particles"] = f.n_unsupported;
  j["removed_detached_particles"] = f.n_detached;
  j["warnings"] = postproc::Json::array();
  if (approximated) j["warnings"].push_back(*approximated);
  j["particles_per_material"] = postproc::Json::object();
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    j["particles_per_material"][scene.materials[m].name] =
        m < f.per_material.size() ? f.per_material[m] : 0;
  // Its own names (particlize.log, particlize.json): a run's summary.json and run.log in the
  // same directory are left alone.
  write_file_atomically((dir / "particlize.json").string(), j.dump());
  log.line("  wrote        " + (dir / "particlize.json").string());
  return 0;
}

}  // namespace hpmseis::app
