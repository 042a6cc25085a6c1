#include "cli/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/format.hpp"
#include "geometry/gmsh_domain.hpp"
#include "geometry/profile.hpp"
#include "geometry/validate.hpp"
#include "particlizer/representation.hpp"

namespace hpmseis::app {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Conservative bytes per particle for a run: particle set, model, fields, scratch and the
// transient neighbour list (measured: about 250 B/particle on the lattice; margin included).
constexpr double kBytesPerParticle = 400.0;

/// Moves an on-surface point onto the free surface above its x, or refuses.
Vec2 onto_surface(const Scene& scene, const geometry::Domain& d, const std::string& key, Vec2 p) {
  double y;
  if (!d.free_surface_height(p.x, y))
    throw InputError(strprintf("%s: %s: on_surface = true, but no free surface lies above x = "
                               "%s m",
                               scene.where(key).c_str(), key.c_str(), num(p.x).c_str()));
  return {p.x, y};
}

void check_inside(const Scene& scene, const geometry::Domain& d, const std::string& key,
                  const std::string& what, Vec2 p) {
  // On the boundary counts as inside, also when rounding puts an on-surface point a hair out.
  const double tol = 1e-9 * std::max({1.0, std::fabs(p.x), std::fabs(p.y)});
  const bool on_boundary =
      d.nearest_boundary(p, geometry::BoundaryKind::free).distance <= tol ||
      d.nearest_boundary(p, geometry::BoundaryKind::absorbing).distance <= tol;
  if (!d.contains(p) && !on_boundary)
    throw InputError(strprintf("%s: %s: %s at (%s, %s) m lies outside the domain (%s)",
                               scene.where(key).c_str(), key.c_str(), what.c_str(),
                               num(p.x).c_str(), num(p.y).c_str(), d.description.c_str()));
}

}  // namespace

double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0.0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024.0;
  return 0.0;
}

solver::SpongeProfile sponge_profile(const Scene& scene, const geometry::Domain& domain,
                                     double spacing, const std::string& spacing_key) {
  if (!domain.has_absorbing_boundary()) {
    if (scene.absorbing_width)
      throw InputError(scene.where("boundary.width") +
                       ": boundary.width: the domain has no absorbing boundary for a sponge");
    return {};
  }
  double vp_max = 0.0, f0_min = INFINITY;
  for (const auto& m : scene.materials) vp_max = std::max(vp_max, m.vp);
  for (const auto& s : scene.sources) f0_min = std::min(f0_min, s.wavelet.f0);
  if (scene.initial_wave) f0_min = std::min(f0_min, scene.initial_wave->f0);
  const double wavelength = vp_max / f0_min;  // the dominant P wavelength
  const double width = scene.absorbing_width.value_or(scene.absorbing_wavelengths.value_or(1.0) * wavelength);
  const std::string key = scene.absorbing_wavelengths ? "boundary.width_wavelengths" : "boundary.width";
  const double across = std::min(domain.xmax - domain.xmin, domain.ymax - domain.ymin);
  if (width >= across)
    throw InputError(strprintf("%s: %s: the sponge is %s m wide (%s dominant P wavelengths of %s "
                               "m), as wide as the domain is across (%s m): nothing would be "
                               "left undamped; narrow the sponge or enlarge the model",
                               scene.where(key).c_str(), key.c_str(), num(width).c_str(),
                               num(width / wavelength).c_str(), num(wavelength).c_str(),
                               num(across).c_str()));
  if (width < 5.0 * spacing)
    throw InputError(strprintf("%s: boundary.width: %s m is less than 5 spacings (%s = %s m); the "
                               "sponge needs a smooth profile over many points (at least %s m)",
                               scene.where(key).c_str(), num(width).c_str(),
                               spacing_key.c_str(), num(spacing).c_str(),
                               num(5.0 * spacing).c_str()));
  return solver::SpongeProfile::for_velocity(width, vp_max);
}

solver::Sponge sponge_on_points(const solver::SpongeProfile& profile, const geometry::Domain& domain,
                                const std::vector<double>& x, const std::vector<double>& y) {
  solver::Sponge sponge;
  if (!(profile.width > 0.0)) return sponge;
  sponge.width = profile.width;
  sponge.gamma_max = profile.gamma_max;
  const std::vector<double> d =
      particles::boundary_distance(x, y, domain, geometry::BoundaryKind::absorbing, profile.width);
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d[i] < profile.width) {
      sponge.node.push_back(static_cast<std::int32_t>(i));
      sponge.gamma.push_back(profile.gamma(d[i]));
    }
  return sponge;
}

solver::Sponge make_sponge(const Scene& scene, const Discretisation& disc) {
  return sponge_on_points(sponge_profile(scene, disc.domain, scene.spacing, "particles.spacing"),
                          disc.domain, disc.particles.x, disc.particles.y);
}

void check_source_resolution(const Scene& scene, double spacing, const std::string& spacing_key,
                             const std::string& points) {
  double v_min = INFINITY;
  for (const auto& m : scene.materials)  // gridded: the grid's smallest speeds
    v_min = std::min(v_min, m.vs > 0 ? m.vs : (m.grid ? m.grid->vp_min : m.vp));
  for (std::size_t k = 0; k < scene.sources.size(); ++k) {
    const auto& w = scene.sources[k].wavelet;
    const double lambda_min = v_min / w.max_frequency();
    if (lambda_min < 2.0 * spacing) {
      const std::string key = strprintf("source.%zu.f0", k);
      throw InputError(strprintf(
          "%s: %s: f0 = %s Hz has wavelengths down to %s m (%s m/s at the band edge %s Hz), shorter "
          "than two spacings (%s = %s m): the %s cannot carry them. Use f0 <= %s Hz "
          "(15 points per wavelength need f0 <= %s Hz) or %s <= %s m",
          scene.where(key).c_str(), key.c_str(), num(w.f0).c_str(), num(lambda_min).c_str(),
          num(v_min).c_str(), num(w.max_frequency()).c_str(), spacing_key.c_str(),
          num(spacing).c_str(), points.c_str(), num(v_min / (2.5 * 2.0 * spacing)).c_str(),
          num(v_min / (2.5 * 15.0 * spacing)).c_str(), spacing_key.c_str(),
          num(lambda_min / 15.0).c_str()));
    }
  }
}

geometry::Domain build_domain(const Scene& scene) {
  geometry::Domain d;
  if (scene.domain_type == "box") {
    d = geometry::make_box(scene.box);
    geometry::add_interfaces(d, scene.interfaces);
    geometry::validate(d);
  } else if (scene.domain_type == "profile") {
    d = geometry::make_profile_domain(scene.profile, scene.interfaces);
  } else {
    std::vector<std::string> names;
    for (const auto& m : scene.materials) names.push_back(m.name);
    d = geometry::read_gmsh_domain(scene.gmsh_file, names, scene.spacing);
  }
  return d;
}

Discretisation place_points(const Scene& scene) {
  Discretisation d;
  auto t0 = std::chrono::steady_clock::now();
  d.domain = build_domain(scene);
  d.seconds_domain = seconds_since(t0);

  d.sources = scene.sources;
  d.receivers = scene.receivers;
  for (std::size_t k = 0; k < d.sources.size(); ++k) {
    const std::string key = strprintf("source.%zu.position", k);
    if (scene.source_on_surface[k]) d.sources[k].position = onto_surface(scene, d.domain, key, d.sources[k].position);
    check_inside(scene, d.domain, key, "the source", d.sources[k].position);
  }
  for (std::size_t k = 0; k < d.receivers.size(); ++k) {
    const std::string key = k < scene.receiver_keys.size() ? scene.receiver_keys[k]
                                                           : strprintf("receiver.%zu.position", k);
    solver::Receiver& r = d.receivers[k];
    if (scene.receiver_on_surface[k]) r.position = onto_surface(scene, d.domain, key, r.position);
    check_inside(scene, d.domain, key, "receiver '" + r.name + "'", r.position);
    if (r.quantities & solver::kReceiverPressure) {
      // The medium at the receiver: K = lambda + 2 mu / 3 (p = -K div u, plane strain).
      const std::string name = d.domain.material_at(r.position);
      const solver::Material* m = &scene.materials.front();
      for (const auto& cand : scene.materials)
        if (!name.empty() && cand.name == name) m = &cand;
      const solver::Material local = m->at(r.position.x, r.position.y);
      r.bulk_modulus = local.lambda() + 2.0 * local.mu() / 3.0;
    }
  }

  return d;
}

void fill_particles(const Scene& scene, Discretisation& d) {
  const double n_est = particles::lattice_particle_count(d.domain, scene.spacing);
  const double need = n_est * kBytesPerParticle;
  const double avail = available_memory_bytes();
  if (avail > 0.0 && need > 0.9 * avail)
    throw InputError(strprintf(
        "%s: particles.spacing: %s m gives up to %.3g particles, which need about %.1f GB of "
        "memory, but only %.1f GB are available; use a larger spacing or a smaller domain",
        scene.where("particles.spacing").c_str(), num(scene.spacing).c_str(), n_est, need / 1e9,
        avail / 1e9));

  const auto t0 = std::chrono::steady_clock::now();
  particles::LatticeSpec spec(scene.spacing, 0);
  spec.surface = scene.surface;
  for (const auto& m : scene.materials) spec.material_names.push_back(m.name);
  spec.influence_radius = scene.hpm.influence_radius;
  spec.weight = scene.hpm.weight;
  spec.max_condition_number = scene.hpm.max_condition_number;
  try {
    d.particles = particles::fill_lattice(d.domain, spec, &d.fill);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    if (msg.find(" m does not divide") != std::string::npos ||
        msg.find("lattice cells over the domain") != std::string::npos)
      throw InputError(scene.where("particles.spacing") + ": particles.spacing: " + msg);
    if (msg.rfind("particles.spacing = ", 0) == 0)
      throw InputError(scene.where("particles.spacing") + ": " + msg);
    throw;
  }
  d.seconds_particles = seconds_since(t0);
}

std::optional<std::string> fill_warning(const particles::FillReport& fill, double h) {
  if (fill.lost.empty() && fill.n_unsupported == 0 && fill.n_detached == 0) return std::nullopt;
  std::string text = strprintf("features thinner than the spacing h = %s m are approximated",
                               num(h).c_str());
  if (!fill.lost.empty()) {
    text += strprintf(": %s m^2 of ground (%.3g %% of the domain's %s m^2) lies farther than "
                      "%s h from every particle and is not represented, ",
                      num(fill.lost_area).c_str(), 100.0 * fill.lost_area / fill.domain_area,
                      num(fill.domain_area).c_str(), num(particles::kRepresentedRadius).c_str());
    constexpr std::size_t kShown = 4;  // the largest places
    for (std::size_t k = 0; k < fill.lost.size() && k < kShown; ++k) {
      const particles::LostGround& g = fill.lost[k];
      text += strprintf("%sat x = %s..%s m, y = %s..%s m (%s m^2)", k ? "; " : "",
                        num(g.xmin).c_str(), num(g.xmax).c_str(), num(g.ymin).c_str(),
                        num(g.ymax).c_str(), num(g.area).c_str());
    }
    if (fill.lost.size() > kShown) {
      double rest = 0.0;
      for (std::size_t k = kShown; k < fill.lost.size(); ++k) rest += fill.lost[k].area;
      text += strprintf(" and %zu smaller places (%s m^2)", fill.lost.size() - kShown,
                        num(rest).c_str());
    }
  }
  if (fill.n_unsupported) {
    std::string at;
    for (std::size_t k = 0; k < fill.unsupported_at.size(); ++k)
      at += strprintf("%s(%s, %s)", k ? ", " : "", num(fill.unsupported_at[k].x).c_str(),
                      num(fill.unsupported_at[k].y).c_str());
    text += strprintf("%s%zu particle(s) at the tips of features one particle wide were removed "
                      "(their moment matrix A_i was singular or ill-conditioned): at %s m%s",
                      fill.lost.empty() ? ": " : "; ", fill.n_unsupported, at.c_str(),
                      fill.n_unsupported > fill.unsupported_at.size() ? ", ..." : "");
  }
  if (fill.n_detached) {
    std::string at;
    for (std::size_t k = 0; k < fill.detached_at.size(); ++k)
      at += strprintf("%s(%s, %s)", k ? ", " : "", num(fill.detached_at[k].x).c_str(),
                      num(fill.detached_at[k].y).c_str());
    text += strprintf("%s%zu particle(s) in slivers that no neighbour links to the rest were "
                      "removed: at %s m%s",
                      fill.lost.empty() && fill.n_unsupported == 0 ? ": " : "; ", fill.n_detached,
                      at.c_str(), fill.n_detached > fill.detached_at.size() ? ", ..." : "");
  }
  return text + "; a smaller particles.spacing resolves them (docs/geometry.md, features "
                "thinner than the spacing)";
}

Discretisation discretise(const Scene& scene) {
  Discretisation d = place_points(scene);
  fill_particles(scene, d);
  return d;
}

}  // namespace hpmseis::app
