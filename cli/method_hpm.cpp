// `hpmseis run --method hpm`: particles, the HPM model and its stepper.
#include <cmath>
#include <memory>

#include "cli/method_setup.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "postproc/initial_wave.hpp"
#include "postproc/lamb2d.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "solver/hpm/hpm_simulation.hpp"
#include "solver/hpm/surface_closure.hpp"

namespace hpmseis::app {
namespace {

/// Below this share of a regular block's dt limit the banner warns about the feature.
constexpr double kFeatureWarnShare = 0.85;

postproc::Json vec_json(double x, double y) {
  postproc::Json a = postproc::Json::array();
  a.push_back(x);
  a.push_back(y);
  return a;
}

}  // namespace

std::string describe_source(std::size_t k, const solver::PointSource& src, Vec2 position) {
  std::string what;
  switch (src.type) {
    case solver::SourceType::force:
    case solver::SourceType::velocity:
      what = strprintf("%s [%s, %s] amplitude %s %s",
                       src.type == solver::SourceType::force ? "force" : "velocity injection",
                       num(src.direction.x).c_str(), num(src.direction.y).c_str(),
                       num(src.amplitude).c_str(),
                       src.type == solver::SourceType::force ? "N/m" : "m/s");
      break;
    case solver::SourceType::moment:
      what = strprintf("moment tensor Mxx %s, Myy %s, Mxy %s N m/m",
                       num(src.moment.xx).c_str(), num(src.moment.yy).c_str(),
                       num(src.moment.xy).c_str());
      break;
  }
  return strprintf("  source %zu     %s at (%s, %s) m; %s", k, what.c_str(), num(position.x).c_str(),
                   num(position.y).c_str(), src.wavelet.describe().c_str());
}

void describe_sponge(const solver::Sponge& sp, std::size_t n_total, const std::string& points,
                     MethodSetup& setup) {
  if (sp.node.empty()) return;
  const double share = static_cast<double>(sp.node.size()) / static_cast<double>(n_total);
  setup.banner.push_back(strprintf(
      "  sponge       %s m wide along the absorbing boundaries, gamma_max %.4g 1/s (quadratic "
      "ramp, v <- v exp(-gamma dt)); %zu %s (%.1f %%)",
      num(sp.width).c_str(), sp.gamma_max, sp.node.size(), points.c_str(), 100.0 * share));
  if (share > 0.5)
    setup.warnings.push_back(strprintf(
        "the sponge covers %.0f %% of the %s; the model is small for a %s m sponge (narrow "
        "boundary.width or enlarge the model)",
        100.0 * share, points.c_str(), num(sp.width).c_str()));
  setup.summary["sponge"] = postproc::Json::object();
  setup.summary["sponge"]["width"] = sp.width;
  setup.summary["sponge"]["gamma_max"] = sp.gamma_max;
  setup.summary["sponge"]["n_points"] = sp.node.size();
}

namespace {

/// [initial_wave]: checks that the analytic wave fits the model and sets it as HPM's state.
void apply_initial_wave(const Scene& scene, const Discretisation& disc,
                        const solver::HpmModel& model, solver::HpmSimulation& sim,
                        MethodSetup& s) {
  postproc::InitialWave w = *scene.initial_wave;
  const std::string at = scene.where("initial_wave") + ": [initial_wave]: ";
  if (scene.materials.size() != 1)
    throw InputError(at + "the analytic wave needs one homogeneous material; the scene has " +
                     std::to_string(scene.materials.size()));
  const solver::Material& m = scene.materials[0];
  if (m.grid) throw InputError(at + "the analytic wave needs a homogeneous material, not a gridded one");
  if (!(m.vs > 0.0)) throw InputError(at + "needs a solid (vs > 0)");
  const geometry::Domain& d = disc.domain;
  const double ext = postproc::initial_wave_extent(w, m.vp, m.vs), h = scene.spacing;
  std::string what;
  if (w.type == postproc::InitialWaveType::rayleigh) {
    if (!d.free_surface_height(w.position, w.surface_y))
      throw InputError(at + "no free surface lies above x0 = " + num(w.position) + " m");
    if (w.position - ext < d.xmin || w.position + ext > d.xmax)
      throw InputError(at + strprintf("the packet spans x0 -+ %s m (3 envelope widths), beyond "
                                      "the domain's x = %s..%s m; move x0 or lower cycles",
                                      num(ext).c_str(), num(d.xmin).c_str(), num(d.xmax).c_str()));
    for (double x = w.position - ext; x <= w.position + ext; x += 0.5 * h) {
      double y;
      if (!d.free_surface_height(x, y) || std::fabs(y - w.surface_y) > 1e-3 * h)
        throw InputError(at + strprintf("the free surface is not flat under the packet (at x = "
                                        "%s m it is at %s m, at x0 at %s m); the eigenfunction "
                                        "needs a flat surface over x0 -+ %s m",
                                        num(x).c_str(), num(y).c_str(), num(w.surface_y).c_str(),
                                        num(ext).c_str()));
    }
    const double cr = postproc::rayleigh_speed(m.vp, m.vs);
    what = strprintf("Rayleigh packet, f0 %s Hz (c_R %s m/s, wavelength %s m), centre x0 = %s m "
                     "on the surface y = %s m, travelling to %sx, envelope exp(-((x - x0)/%s m)^2), "
                     "peak |u_y| %s m at the surface",
                     num(w.f0).c_str(), num(cr).c_str(), num(cr / w.f0).c_str(),
                     num(w.position).c_str(), num(w.surface_y).c_str(), w.direction > 0 ? "+" : "-",
                     num(w.cycles * cr / w.f0).c_str(), num(w.amplitude).c_str());
  } else {
    double top = d.ymax;  // the lowest point of the top surface
    for (double x = d.xmin; x <= d.xmax; x += 0.5 * h) {
      double y;
      if (d.free_surface_height(x, y)) top = std::min(top, y);
    }
    if (w.position + ext > top || w.position - ext < d.ymin)
      throw InputError(at + strprintf("the pulse spans y0 -+ %s m; it must lie between the bottom "
                                      "y = %s m and the lowest point of the surface, %s m",
                                      num(ext).c_str(), num(d.ymin).c_str(), num(top).c_str()));
    const bool p = w.type == postproc::InitialWaveType::plane_p;
    what = strprintf("plane %s pulse travelling up (+y), Ricker shape of f0 %s Hz, centre y0 = %s m, "
                     "peak |u_%s| %s m, across the whole width",
                     p ? "P" : "S", num(w.f0).c_str(), num(w.position).c_str(), p ? "y" : "x",
                     num(w.amplitude).c_str());
  }
  const postproc::WaveFields f = postproc::initial_wave_fields(w, m.vp, m.vs, model.ref_x, model.ref_y);
  sim.set_initial_state(f.ux, f.uy, f.vx, f.vy);
  s.banner.push_back("  initial wave " + what);
  s.summary["initial_wave"] = postproc::Json::object();
  s.summary["initial_wave"]["description"] = what;
}

/// Banner: how the stability limit compares with the regular lattice's, and where the
/// fastest mode lives when a feature lowers it (docs/stability.md, Guards).
void describe_limiting_mode(const solver::HpmSimulation& sim, const solver::HpmModel& model,
                            MethodSetup& s) {
  const auto& lm = sim.limiting_mode();
  const double limit = sim.time_step().stability.dt_limit;
  if (lm.particles.empty() || !std::isfinite(lm.block_dt_limit) || !(lm.block_dt_limit > 0.0))
    return;
  const double share = limit / lm.block_dt_limit;
  const std::size_t i = lm.particles.front();
  std::string list;
  postproc::Json where = postproc::Json::array();
  for (std::size_t k = 0; k < lm.particles.size() && k < 3; ++k) {
    list += (k ? ", " : "") + std::to_string(lm.particles[k]);
    where.push_back(lm.particles[k]);
  }
  s.summary["hpm"]["block_dt_limit"] = lm.block_dt_limit;
  s.summary["hpm"]["lattice_dt_limit"] = lm.lattice_dt_limit;
  s.summary["hpm"]["dt_limit_share_of_block"] = share;
  s.summary["hpm"]["limiting_particles"] = where;
  s.summary["hpm"]["limiting_position"] = vec_json(model.ref_x[i], model.ref_y[i]);
  s.summary["hpm"]["limiting_mode_share"] = lm.share;
  const std::string bulk =
      std::isfinite(lm.lattice_dt_limit)
          ? strprintf("; the interior lattice alone allows %s s", num(lm.lattice_dt_limit).c_str())
          : std::string();
  // The consistent free surface on a slope lowers dt by 10-25 % (docs/stability.md): expected,
  // not a feature the user could smooth away; still a warning below 60 %.
  const bool in_closure = model.closure && model.closure->acts_on(i);
  if (share < kFeatureWarnShare && in_closure && share >= 0.6)
    s.banner.push_back(strprintf(
        "  dt limit     %.0f %% of a regular particle block's %s s; the fastest mode lies in the "
        "consistent free surface near (%s, %s) m, where it slopes (docs/stability.md, Guards)",
        100.0 * share, num(lm.block_dt_limit).c_str(), num(model.ref_x[i]).c_str(),
        num(model.ref_y[i]).c_str()));
  else if (share < kFeatureWarnShare)
    s.warnings.push_back(strprintf(
        "the stable dt is %.0f %% of a regular particle block's (%s s: flat surfaces and "
        "right-angle corners), limited at particles %s near (%s, %s) m: %s; smoothing that "
        "feature raises dt (docs/stability.md, Guards)",
        100.0 * share, num(lm.block_dt_limit).c_str(), list.c_str(), num(model.ref_x[i]).c_str(),
        num(model.ref_y[i]).c_str(), sim.describe_place(i).c_str()));
  else
    s.banner.push_back(strprintf(
        "  dt limit     %.0f %% of a regular particle block's %s s (flat surfaces and right-angle "
        "corners%s); fastest mode near (%s, %s) m, no feature lowers dt much",
        100.0 * share, num(lm.block_dt_limit).c_str(), bulk.c_str(), num(model.ref_x[i]).c_str(),
        num(model.ref_y[i]).c_str()));
}

}  // namespace

MethodSetup setup_hpm(const Scene& scene, Discretisation& disc) {
  MethodSetup s;
  s.name = "hpm";
  s.title = "HPM";
  s.points = "particles";
  s.spacing = scene.spacing;
  s.spacing_key = "particles.spacing";
  s.series = "particles";
  check_source_resolution(scene, scene.spacing, s.spacing_key, "particles");
  fill_particles(scene, disc);
  s.wall.emplace_back("particles", disc.seconds_particles);
  if (const auto w = fill_warning(disc.fill, scene.spacing)) s.warnings.push_back(*w);

  auto t0 = clock_type::now();
  auto model = std::make_shared<const solver::HpmModel>(disc.particles, scene.materials, scene.hpm);
  s.model = model;
  s.wall.emplace_back("neighbours_and_model", seconds_since(t0));
  t0 = clock_type::now();
  solver::Sponge sponge = make_sponge(scene, disc);
  solver::HpmPmlProfile pml;
  std::vector<std::int32_t> layer_nodes;  // the C-PML's particles (for the warnings below)
  if (scene.hpm_cpml && !sponge.node.empty()) {
    if (scene.domain_type == "gmsh")
      throw InputError(scene.where("hpm.absorber") + ": hpm.absorber = \"cpml\" needs straight "
                       "absorbing sides along x and y (box and profile domains); a gmsh model's "
                       "absorbing curves get the sponge (remove hpm.absorber)");
    double vp_max = 0.0, f0_min = INFINITY;
    for (const auto& mt : scene.materials) vp_max = std::max(vp_max, mt.vp);
    for (const auto& src : scene.sources) f0_min = std::min(f0_min, src.wavelet.f0);
    if (scene.initial_wave) f0_min = std::min(f0_min, scene.initial_wave->f0);
    if (!std::isfinite(f0_min))
      throw InputError(scene.where("hpm.absorber") + ": hpm.absorber = \"cpml\": no source or "
                       "initial wave gives the frequency for the PML's alpha = pi f0");
    pml.width = sponge.width;
    pml.d0 = 3.0 * vp_max * std::log(1e6) / (2.0 * pml.width);
    pml.alpha_max = M_PI * f0_min;
    const std::vector<std::string>& sides =
        scene.domain_type == "box" ? scene.box.absorbing_sides : scene.profile.absorbing;
    for (const auto& side : sides) {
      pml.left = pml.left || side == "left";
      pml.right = pml.right || side == "right";
      pml.bottom = pml.bottom || side == "bottom";
      pml.top = pml.top || side == "top";
    }
    pml.xmin = disc.domain.xmin;
    pml.xmax = disc.domain.xmax;
    pml.ymin = disc.domain.ymin;
    pml.ymax = disc.domain.ymax;
    layer_nodes = sponge.node;
    sponge = solver::Sponge{};
  }
  auto sim = with_time_keys(scene, [&] {
    return std::make_unique<solver::HpmSimulation>(*model, disc.sources, disc.receivers,
                                                   scene.time, sponge, pml);
  });
  s.wall.emplace_back("stability_estimate", seconds_since(t0));
  if (scene.initial_wave) apply_initial_wave(scene, disc, *model, *sim, s);
  const auto& p = disc.particles;
  s.n_points = p.size();
  s.model_memory = static_cast<double>(model->memory_bytes()) +
                   static_cast<double>(p.size()) * (3 * sizeof(double) + 5);

  s.banner.push_back(
      "  method       Hamiltonian particle method (Takekawa et al. 2011), 2D plane strain, " +
      std::string(scene.hpm.nonlinear ? "finite strain (Green-Lagrange, St Venant-Kirchhoff)"
                                      : "small strain (linear elastic)"));
  s.banner.push_back(strprintf(
      "  particles    %zu, h = %s m, %s surface%s; influence radius %s h; weight %s", p.size(),
      num(scene.spacing).c_str(),
      particles::surface_mode_name(scene.surface),
      scene.surface == particles::SurfaceMode::conforming
          ? strprintf(" (%zu on the surface)", disc.fill.n_surface_particles).c_str()
      : scene.surface == particles::SurfaceMode::fitted
          ? strprintf(" (%zu columns bent, largest shift %s m)", disc.fill.n_fitted_columns,
                      num(disc.fill.max_fit_shift).c_str()).c_str()
          : "",
      num(scene.hpm.influence_radius).c_str(), solver::weight_name(scene.hpm.weight)));
  if (model->closure)
    s.banner.push_back(strprintf(
        "  free surface consistent: ghost particles over %zu columns (%zu ghosts, %zu particles' "
        "energies), O(h^2) boundary terms (docs/method.md)",
        model->closure->n_columns(), model->closure->n_ghosts(), model->closure->owned().size()));
  else
    s.banner.push_back(std::string("  free surface natural (the particles' own truncated "
                                   "neighbourhoods") +
                       (scene.hpm_free_surface == "natural" ? ", as asked)" : ")"));
  s.banner.push_back(strprintf(
      "  neighbours   min %zu / mean %.2f / max %zu per particle; %zu interior (stencil) + %zu "
      "surface/irregular; max cond(A_i) %.3g",
      model->min_neighbours, model->mean_neighbours, model->max_neighbours, model->n_regular(),
      model->irregular.size(), model->max_condition_number));
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    const auto& mt = scene.materials[m];
    s.banner.push_back(strprintf(
        "  material %zu   %s: %s%s, %zu particles", m, mt.name.c_str(), mt.describe().c_str(),
        mt.grid ? "" : strprintf(", E %.4g Pa", mt.young()).c_str(),
        m < disc.fill.per_material.size() ? disc.fill.per_material[m] : std::size_t{0}));
  }
  if (scene.hpm.stabiliser == solver::Stabiliser::dispersion_free) {
    const auto k = solver::dispersion_free_coefficients(scene.hpm.weight,
                                                        scene.hpm.influence_radius, 1.0);
    s.banner.push_back(strprintf(
        "  stabiliser   dispersion_free: pair stiffnesses mu V / h^2 x (L, T) = axis (%.4g, "
        "%.4g), diagonal (%.4g, %.4g) at lambda = mu, cancelling the O(h^2) dispersion%s",
        k.axis_l, k.axis_t, k.diag_l, k.diag_t,
        scene.hpm_stabiliser_reason.empty() ? "" : (" (" + scene.hpm_stabiliser_reason + ")").c_str()));
  } else if (!scene.hpm_stabiliser_reason.empty()) {
    s.banner.push_back("  stabiliser   kondo, the paper's artificial force (" +
                       scene.hpm_stabiliser_reason + ")");
  }
  if (scene.hpm.stabiliser == solver::Stabiliser::dispersion_free) {
  } else if (scene.hpm.artificial_force_per_material.empty()) {
    s.banner.push_back(
        scene.hpm.artificial_force_ratio > 0
            ? strprintf("  artificial   E_hat = %s E (Kondo et al. 2010; C_i = %s V_i E_hat / tr A_i)",
                        num(scene.hpm.artificial_force_ratio).c_str(),
                        num(scene.hpm.artificial_force_factor).c_str())
            : std::string("  artificial   off (E_hat = 0): expect zero-energy particle oscillations"));
  } else {
    std::string per;
    for (std::size_t m = 0; m < scene.materials.size(); ++m)
      per += strprintf("%s%s %s E", m ? ", " : "", scene.materials[m].name.c_str(),
                       num(scene.hpm.artificial_force_per_material[m]).c_str());
    s.banner.push_back(strprintf("  artificial   E_hat per material: %s (Kondo et al. 2010; C_i = %s "
                                 "V_i E_hat / tr A_i; 0 leaves that material's particle "
                                 "oscillations undamped)",
                                 per.c_str(), num(scene.hpm.artificial_force_factor).c_str()));
  }
  for (std::size_t k = 0; k < scene.sources.size(); ++k) {
    const auto& src = scene.sources[k];
    s.banner.push_back(describe_source(k, src, disc.sources[k].position) +
                       strprintf("; %s over %zu particles",
                                 src.type == solver::SourceType::moment
                                     ? "nodal forces M grad N_k (the MLS gradient)"
                                     : "spread",
                                 sim->source_couplings()[k].particles.size()));
  }
  describe_sponge(sim->sponge(), p.size(), "particles", s);
  if (pml.enabled()) {
    s.banner.push_back(strprintf(
        "  C-PML        %s m wide along the absorbing sides (experimental particle PML, "
        "docs/scene.md: the MLS gradient and the force stretched as in the FDM C-PML; d0 %.4g "
        "1/s, alpha_max %.4g 1/s, rigid outer edge); %zu particles (%.1f %%), no active region",
        num(pml.width).c_str(), pml.d0, pml.alpha_max, sim->pml_particles(),
        100.0 * static_cast<double>(sim->pml_particles()) / static_cast<double>(p.size())));
    s.summary["cpml"] = postproc::Json::object();
    s.summary["cpml"]["width"] = pml.width;
    s.summary["cpml"]["d0"] = pml.d0;
    s.summary["cpml"]["alpha_max"] = pml.alpha_max;
    s.summary["cpml"]["n_particles"] = sim->pml_particles();
  }
  const std::vector<std::int32_t>& layer = pml.enabled() ? layer_nodes : sim->sponge().node;
  if (!layer.empty()) {
    // The layer damps whatever it covers: say so when that is a source or a receiver.
    const char* what = pml.enabled() ? "C-PML" : "sponge";
    std::vector<char> in(p.size(), 0);
    for (std::int32_t i : layer) in[static_cast<std::size_t>(i)] = 1;
    for (std::size_t k = 0; k < sim->source_couplings().size(); ++k)
      if (in[sim->source_couplings()[k].nearest])
        s.warnings.push_back(strprintf("source %zu lies inside the %s: its waves are damped "
                                       "at birth; narrow boundary.width or move the source", k, what));
    for (std::size_t r = 0; r < sim->receiver_couplings().size(); ++r)
      if (in[sim->receiver_couplings()[r].nearest])
        s.warnings.push_back(strprintf("receiver '%s' lies inside the %s: its seismogram is "
                                       "damped", disc.receivers[r].name.c_str(), what));
  }
  if (scene.materials[0].vs == 0.0)
    s.warnings.push_back("vs = 0 (a fluid): E = 0, so the artificial force (a ratio of E) is zero "
                         "and nothing suppresses particle oscillations");

  s.summary["n_particles"] = p.size();
  s.summary["hpm"] = postproc::Json::object();
  s.summary["hpm"]["influence_radius"] = scene.hpm.influence_radius;
  s.summary["hpm"]["weight"] = solver::weight_name(scene.hpm.weight);
  s.summary["hpm"]["artificial_force"] = scene.hpm.artificial_force_ratio;
  s.summary["hpm"]["stabiliser"] = solver::stabiliser_name(scene.hpm.stabiliser);
  s.summary["hpm"]["stabiliser_given"] = scene.hpm_stabiliser_given;
  if (!scene.hpm_stabiliser_reason.empty())
    s.summary["hpm"]["stabiliser_choice"] = scene.hpm_stabiliser_reason;
  s.summary["hpm"]["free_surface"] = model->closure ? "consistent" : "natural";
  s.summary["hpm"]["nonlinear"] = scene.hpm.nonlinear;
  s.summary["hpm"]["active_region"] = scene.hpm.active_region;
  // Features thinner than h (the warning says where): ground no particle represents (m^2) and
  // particles removed at the tips of one-particle-wide features.
  s.summary["hpm"]["lost_ground_m2"] = disc.fill.lost_area;
  s.summary["hpm"]["removed_unsupported_particles"] = disc.fill.n_unsupported;
  s.summary["hpm"]["removed_detached_particles"] = disc.fill.n_detached;
  describe_limiting_mode(*sim, *model, s);
#ifdef HPMSEIS_MIXED_PRECISION
  s.summary["hpm"]["precision"] = "mixed (M_i in single precision)";
  s.banner.push_back("  precision    mixed: M_i stored in single precision between the passes "
                     "(built with HPMSEIS_MIXED_PRECISION), all arithmetic in double");
#else
  s.summary["hpm"]["precision"] = "double";
#endif
  if (scene.hpm.active_region_margin > 0.0) {
    s.summary["hpm"]["active_region_margin"] = scene.hpm.active_region_margin;
    s.skip_note = strprintf("particles farther than vp_max t + %s h from every source were "
                            "skipped; results differ slightly from updating every particle",
                            num(scene.hpm.active_region_margin).c_str());
    s.banner.push_back(strprintf(
        "  skipping     distance rule: particles beyond vp_max t + %s h from every source are not "
        "updated (hpm.active_region_margin; not bitwise identical to a full update)",
        num(scene.hpm.active_region_margin).c_str()));
  } else if (scene.hpm.active_region) {
    s.skip_note = "particles still exactly at rest were skipped; results are unchanged";
  }
  for (std::size_t r = 0; r < scene.receivers.size(); ++r) {
    const auto& c = sim->receiver_couplings()[r];
    s.receiver_notes.push_back(strprintf(
        "interpolation: MLS about particle %zu at %s m from the receiver, %zu particles",
        c.nearest, num(c.distance).c_str(), c.particles.size()));
    postproc::Json rj = postproc::Json::object();
    rj["nearest_particle"] = c.nearest;
    rj["nearest_particle_position"] = vec_json(model->ref_x[c.nearest], model->ref_y[c.nearest]);
    s.receiver_fields.push_back(rj);
  }
  for (std::size_t k = 0; k < scene.sources.size(); ++k) {
    postproc::Json sj = postproc::Json::object();
    sj["n_particles"] = sim->source_couplings()[k].particles.size();
    s.source_fields.push_back(sj);
  }
  const solver::HpmSimulation* run = sim.get();
  s.finish = [run](postproc::Json& summary) {
    // The non-affine guard's record (docs/stability.md, Guards).
    postproc::Json g = postproc::Json::object();
    g["nonaffine_fraction_max"] = run->max_nonaffine_fraction();
    g["nonaffine_fraction_max_time"] = run->max_nonaffine_time();
    g["nonaffine_fraction_final"] = run->nonaffine_fraction();
    g["nonaffine_warn_threshold"] = solver::HpmSimulation::kNonaffineWarn;
    g["nonaffine_fail_threshold"] = solver::HpmSimulation::kNonaffineFail;
    g["nonaffine_warned"] = run->nonaffine_warned();
    summary["hpm"]["guards"] = g;
    return std::vector<std::string>{strprintf(
        "non-affine     E_na / max H largest %.3g at t = %s s, %.3g at the end (warns above %.2g; "
        "docs/stability.md)",
        run->max_nonaffine_fraction(), num(run->max_nonaffine_time()).c_str(),
        run->nonaffine_fraction(), solver::HpmSimulation::kNonaffineWarn)};
  };
  s.sim = std::move(sim);
  return s;
}

}  // namespace hpmseis::app
