// `hpmseis run --method fdm`: the staggered-grid finite-difference reference on a box.
#include <cmath>
#include <memory>

#include "cli/method_setup.hpp"
#include "core/format.hpp"
#include "core/round_divisors.hpp"
#include "solver/fdm/fdm_model.hpp"
#include "solver/fdm/fdm_simulation.hpp"

namespace hpmseis::app {
namespace {

/// Cells of size h across [a, b], or an InputError naming fdm.spacing; `sides` are both side
/// lengths, for the suggestion of round spacings that divide them.
int cells_across(const Scene& scene, double a, double b, double h, const char* axis,
                 const std::vector<double>& sides) {
  const double n = (b - a) / h;
  const double rounded = std::round(n);
  if (rounded < 1.0 || std::fabs(n - rounded) > 1e-6 * std::max(1.0, n)) {
    const std::string example = round_divisor_text(sides, h);
    throw InputError(strprintf(
        "%s: fdm.spacing: %s m does not divide the box's %s extent %s m (%.6g cells); the grid "
        "lines must lie on the box sides. Set fdm.spacing (default particles.spacing) to a "
        "divisor of %s m x %s m%s",
        scene.where("fdm.spacing").c_str(), num(h).c_str(), axis, num(b - a).c_str(), n,
        num(sides[0]).c_str(), num(sides[1]).c_str(),
        example.empty() ? "" : (", e.g. " + example).c_str()));
  }
  if (rounded > 2e9) throw InputError(scene.where("fdm.spacing") + ": fdm.spacing: too small");
  return static_cast<int>(rounded);
}

}  // namespace

MethodSetup setup_fdm(const Scene& scene, Discretisation& disc) {
  if (scene.initial_wave)
    throw InputError(scene.where("initial_wave") + ": [initial_wave] is implemented for HPM; run "
                     "the scene with --method hpm");
  MethodSetup s;
  s.name = "fdm";
  s.title = "FDM";
  s.points = "grid nodes";
  s.spacing = scene.fdm_spacing;
  s.spacing_key = "fdm.spacing";
  s.series = "grid";
  const geometry::Domain& d = disc.domain;
  if (scene.domain_type != "box")
    throw InputError(strprintf(
        "%s: domain.type = \"%s\": --method fdm models a box only (its free surface is flat, by "
        "stress imaging on the grid lines); for a non-flat surface use --method fem (the "
        "reference for topography) or --method hpm",
        scene.where("domain.type").c_str(), scene.domain_type.c_str()));
  check_source_resolution(scene, s.spacing, s.spacing_key, "grid nodes");

  auto t0 = clock_type::now();
  auto model = std::make_shared<solver::fdm::FdmModel>();
  const double h = s.spacing;
  model->grid.x0 = d.xmin;
  model->grid.y0 = d.ymin;
  model->grid.h = h;
  const std::vector<double> box_sides = {d.xmax - d.xmin, d.ymax - d.ymin};
  model->grid.nx = cells_across(scene, d.xmin, d.xmax, h, "x", box_sides);
  model->grid.ny = cells_across(scene, d.ymin, d.ymax, h, "y", box_sides);
  model->order = scene.fdm_order == 2 ? solver::fdm::Order::second : solver::fdm::Order::fourth;
  model->materials = scene.materials;
  const auto nxn = static_cast<std::size_t>(model->grid.nx) + 1;
  const auto nyn = static_cast<std::size_t>(model->grid.ny) + 1;
  const double n_nodes = static_cast<double>(nxn) * static_cast<double>(nyn);
  // sxx, syy, sxy, vx, vy, ux, uy, buoyancies and moduli: about 14 doubles per node; the
  // C-PML's memory variables 8 more.
  const double need = n_nodes * (scene.fdm_cpml ? 22.0 : 14.0) * sizeof(double);
  const double avail = available_memory_bytes();
  if (avail > 0.0 && need > 0.9 * avail)
    throw InputError(strprintf(
        "%s: fdm.spacing: %s m gives %.3g grid nodes, which need about %.1f GB of memory, but only "
        "%.1f GB are available; use a larger fdm.spacing",
        scene.where("fdm.spacing").c_str(), num(h).c_str(), n_nodes, need / 1e9, avail / 1e9));
  model->material.assign(nxn * nyn, 0);
  std::vector<std::size_t> per_material(scene.materials.size(), 0);
  const bool layered = !d.interfaces.empty() || !d.regions.empty();
  for (std::size_t j = 0; j < nyn; ++j)
    for (std::size_t i = 0; i < nxn; ++i) {
      std::int32_t m = 0;
      if (layered) {
        const std::string name = d.material_at(
            {model->grid.x0 + static_cast<double>(i) * h, model->grid.y0 + static_cast<double>(j) * h});
        for (std::size_t k = 0; k < scene.materials.size(); ++k)
          if (!name.empty() && scene.materials[k].name == name) m = static_cast<std::int32_t>(k);
      }
      model->material[i + nxn * j] = m;
      ++per_material[static_cast<std::size_t>(m)];
    }
  solver::fdm::validate(*model);
  s.model = model;
  s.wall.emplace_back("grid", seconds_since(t0));

  t0 = clock_type::now();
  solver::fdm::AbsorbingSides sides;
  for (const auto& side : scene.box.absorbing_sides) {
    if (side == "left") sides.left = true;
    if (side == "right") sides.right = true;
    if (side == "bottom") sides.bottom = true;
    if (side == "top") sides.top = true;
  }
  const solver::SpongeProfile profile = sponge_profile(scene, d, h, s.spacing_key);
  // C-PML: the sponge's width, the fastest P speed and the lowest source frequency.
  solver::fdm::CpmlProfile cpml;
  if (scene.fdm_cpml && profile.width > 0.0) {
    double vp_max = 0.0, f0_min = INFINITY;
    for (const auto& m : scene.materials) vp_max = std::max(vp_max, m.vp);
    for (const auto& src : scene.sources) f0_min = std::min(f0_min, src.wavelet.f0);
    cpml = solver::fdm::CpmlProfile::for_layer(profile.width, vp_max, f0_min);
  }
  auto sim = with_time_keys(scene, [&] {
    return std::make_unique<solver::fdm::FdmSimulation>(
        *model, disc.sources, disc.receivers, verlet_if_auto(scene), sides,
        cpml.enabled() ? solver::SpongeProfile{} : profile, cpml);
  });
  s.wall.emplace_back("set_up", seconds_since(t0));
  s.n_points = nxn * nyn;
  s.model_memory = static_cast<double>(model->material.size() * sizeof(std::int32_t));

  const int order = scene.fdm_order;
  s.banner.push_back(strprintf(
      "  method       staggered-grid finite differences, velocity-stress (Virieux 1986), "
      "%s-order in space (%s), 2nd-order leap-frog in time; free surfaces by stress imaging "
      "(Levander 1988)",
      order == 4 ? "4th" : "2nd", order == 4 ? "Levander 1988: 9/8, -1/24" : "1, -1"));
  s.banner.push_back(strprintf(
      "  grid         %d x %d cells, h = %s m, %zu normal-stress nodes (x %s..%s, y %s..%s m)",
      model->grid.nx, model->grid.ny, num(h).c_str(), nxn * nyn, num(d.xmin).c_str(),
      num(d.xmax).c_str(), num(d.ymin).c_str(), num(d.ymax).c_str()));
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    const auto& mt = scene.materials[m];
    s.banner.push_back(strprintf(
        "  material %zu   %s: %s, %zu nodes", m, mt.name.c_str(), mt.describe().c_str(),
        per_material[m]));
  }
  for (std::size_t k = 0; k < scene.sources.size(); ++k) {
    const auto& src = scene.sources[k];
    s.banner.push_back(describe_source(k, src, disc.sources[k].position) +
                       "; interpolated onto the vx and vy grids");
  }
  if (sides.any()) {
    const auto& g = model->grid;
    const double n_velocity = static_cast<double>(g.nx) * (g.ny + 1.0) + (g.nx + 1.0) * g.ny;
    const std::size_t n_layer = cpml.enabled() ? sim->cpml_nodes() : sim->sponge_nodes();
    const double share = static_cast<double>(n_layer) / n_velocity;
    if (cpml.enabled())
      s.banner.push_back(strprintf(
          "  C-PML        %s m wide along the absorbing sides (Komatitsch & Martin 2007, kappa 1): "
          "d0 %.4g 1/s (quadratic, R = 1e-6), alpha_max %.4g 1/s (pi f0); %zu velocity nodes "
          "(%.1f %%)",
          num(cpml.width).c_str(), cpml.d0, cpml.alpha_max, n_layer, 100.0 * share));
    else
      s.banner.push_back(strprintf(
          "  sponge       %s m wide along the absorbing sides, gamma_max %.4g 1/s (quadratic ramp, "
          "v <- v exp(-gamma dt)); %zu velocity nodes (%.1f %%)",
          num(profile.width).c_str(), profile.gamma_max, n_layer, 100.0 * share));
    if (share > 0.5)
      s.warnings.push_back(strprintf(
          "the absorbing layer covers %.0f %% of the velocity nodes; the model is small for a "
          "%s m layer (narrow boundary.width or enlarge the model)",
          100.0 * share, num(profile.width).c_str()));
    // Distance of a point to the nearest absorbing side: inside the width it is damped.
    auto damped = [&](Vec2 p) {
      double dist = INFINITY;
      if (sides.left) dist = std::min(dist, p.x - g.x0);
      if (sides.right) dist = std::min(dist, g.xmax() - p.x);
      if (sides.bottom) dist = std::min(dist, p.y - g.y0);
      if (sides.top) dist = std::min(dist, g.ymax() - p.y);
      return profile.gamma(dist) > 0.0;
    };
    const char* layer = cpml.enabled() ? "C-PML" : "sponge";
    for (std::size_t k = 0; k < disc.sources.size(); ++k)
      if (damped(disc.sources[k].position))
        s.warnings.push_back(strprintf("source %zu lies inside the %s: its waves are damped "
                                       "at birth; narrow boundary.width or move the source", k, layer));
    for (const auto& r : disc.receivers)
      if (damped(r.position))
        s.warnings.push_back("receiver '" + r.name + "' lies inside the " + layer +
                             ": its seismogram is damped");
    if (cpml.enabled()) {
      s.summary["cpml"] = postproc::Json::object();
      s.summary["cpml"]["width"] = cpml.width;
      s.summary["cpml"]["d0"] = cpml.d0;
      s.summary["cpml"]["alpha_max"] = cpml.alpha_max;
      s.summary["cpml"]["n_velocity_nodes"] = sim->cpml_nodes();
    } else {
      s.summary["sponge"] = postproc::Json::object();
      s.summary["sponge"]["width"] = profile.width;
      s.summary["sponge"]["gamma_max"] = profile.gamma_max;
      s.summary["sponge"]["n_velocity_nodes"] = sim->sponge_nodes();
    }
  }
  s.summary["n_grid_nodes"] = nxn * nyn;
  s.summary["fdm"] = postproc::Json::object();
  s.summary["fdm"]["order"] = order;
  s.summary["fdm"]["spacing"] = h;
  s.summary["fdm"]["nx"] = model->grid.nx;
  s.summary["fdm"]["ny"] = model->grid.ny;
  for (std::size_t r = 0; r < scene.receivers.size(); ++r) {
    s.receiver_notes.push_back(strprintf(
        "interpolation: %s on the staggered vx and vy grids (h = %s m)",
        order == 4 ? "4 x 4 cubic Lagrange (bilinear near the edges)" : "bilinear", num(h).c_str()));
    s.receiver_fields.push_back(postproc::Json::object());
  }
  for (std::size_t k = 0; k < scene.sources.size(); ++k) s.source_fields.push_back(postproc::Json::object());
  s.sim = std::move(sim);
  return s;
}

}  // namespace hpmseis::app
