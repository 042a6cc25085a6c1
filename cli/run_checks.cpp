#include "cli/run_checks.hpp"

#include <algorithm>
#include <cmath>

#include "core/format.hpp"
#include "postproc/lamb2d.hpp"

namespace hpmseis::app {

const std::vector<SurfaceRule>& surface_rules() {
  // Points per minimum Rayleigh wavelength c_R / (2.5 f0) / h of the verification runs: the
  // paper's rock (c_R 2123.7 m/s), a 50 Hz Ricker: 17.0 at h = 1 m, 34.0 at h = 0.5 m.
  // docs/verification.md, "Non-flat free surface" (HPM against FEM behind the hill, Rayleigh
  // window, vx / vy) and "Lamb's problem" (against the exact solution, 150 m / 300 m). Each
  // threshold is the lowest resolution measured within about 5 %, rounded down (17 -> 15,
  // 34 -> 30).
  static const std::vector<SurfaceRule> rules = {
      {"hpm", "staircase", SurfaceRule::Shape::lattice_aligned, 15.0,
       "Lamb's problem at 17 points: 2.0-3.9 %"},
      {"hpm", "staircase", SurfaceRule::Shape::other, INFINITY,
       "behind the hill 16.2-28.4 % at 17 points and 15.7-19.4 % at 34: it does not converge"},
      {"hpm", "consistent", SurfaceRule::Shape::any, 15.0,
       "behind the hill (x = 500-850 m) at 17 points 1.9-5.1 % against SPECFEM2D, 0.27-0.49 % "
       "at 34 (docs/performance.md)"},
      {"hpm", "fitted", SurfaceRule::Shape::any, 15.0,
       "behind the hill at 17 points: 4.2-5.3 % (2.6-3.1 % at 34)"},
      {"hpm", "conforming", SurfaceRule::Shape::any, 30.0,
       "at 17 points 40 % behind the hill and 15-28 % on Lamb's problem; at 34 points 5.6-5.7 % "
       "and 2.5-4.6 %"},
      {"fdm", "", SurfaceRule::Shape::any, 30.0,
       "Lamb's problem at 17 points: 4.2-8.4 %; at 34 points 1.1-2.2 %"},
      {"fem", "", SurfaceRule::Shape::any, 30.0,
       "Lamb's problem at 17 points: 3.6-7.1 %; at 34 points 0.9-1.8 %"},
  };
  return rules;
}

namespace {

const SurfaceRule* find_rule(const std::string& method, const std::string& surface, bool aligned) {
  for (const SurfaceRule& r : surface_rules()) {
    if (method != r.method || surface != r.surface) continue;
    if (r.shape == SurfaceRule::Shape::any ||
        (r.shape == SurfaceRule::Shape::lattice_aligned) == aligned)
      return &r;
  }
  return nullptr;
}

}  // namespace

SurfaceCheck check_free_surface(const Scene& scene, const Discretisation& disc,
                                const std::string& method, double h, double f_max,
                                const std::vector<char>& present, const std::string& spacing_key) {
  SurfaceCheck c;
  const geometry::Domain& d = disc.domain;
  c.has_free_surface = d.boundary_length(geometry::BoundaryKind::free) > 0.0;
  if (!c.has_free_surface || !(f_max > 0.0)) return c;
  // The slowest Rayleigh wave of the materials present (a gridded one: node by node).
  double cr = INFINITY;
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    if (m < present.size() && !present[m]) continue;
    const solver::Material& mt = scene.materials[m];
    if (mt.grid) {
      for (std::size_t n = 0; n < mt.grid->vs.size(); ++n)
        if (mt.grid->vs[n] > 0.0)
          cr = std::min(cr, postproc::rayleigh_speed(mt.grid->vp[n], mt.grid->vs[n]));
    } else if (mt.vs > 0.0) {
      cr = std::min(cr, postproc::rayleigh_speed(mt.vp, mt.vs));
    }
  }
  if (!std::isfinite(cr)) {  // only fluids: no Rayleigh wave
    c.has_free_surface = false;
    return c;
  }
  c.rayleigh_speed_min = cr;
  c.points_per_rayleigh = cr / f_max / h;
  for (const geometry::BoundarySegment& s : d.boundary) {
    if (s.kind != geometry::BoundaryKind::free) continue;
    const double dx = std::fabs(s.b.x - s.a.x), dy = std::fabs(s.b.y - s.a.y);
    if (dx > 1e-9 * (dx + dy) && dy > 1e-9 * (dx + dy)) c.lattice_aligned = false;
  }
  // Rayleigh waves matter when a source lies within a dominant Rayleigh wavelength of the
  // free surface (deeper ones excite them weakly) or the initial state is a Rayleigh packet.
  double nearest = INFINITY;
  for (std::size_t k = 0; k < disc.sources.size(); ++k) {
    const double dist = d.nearest_boundary(disc.sources[k].position, geometry::BoundaryKind::free).distance;
    nearest = std::min(nearest, dist);
    if (dist <= cr / scene.sources[k].wavelet.f0) c.rayleigh_excited = true;
  }
  if (scene.initial_wave && scene.initial_wave->type == postproc::InitialWaveType::rayleigh)
    c.rayleigh_excited = true;

  // The consistent free surface (the default's) has its own rule on the fitted surface and on
  // a lattice-aligned one; a staircase of a curved surface stays a staircase (its cells' tops
  // are up to h/2 off the surface: it does not converge, closure or not).
  const bool consistent = scene.hpm.consistent_surface &&
                          (scene.surface == particles::SurfaceMode::fitted || c.lattice_aligned);
  const std::string surface =
      method != "hpm" ? std::string()
      : consistent    ? std::string("consistent")
                      : std::string(particles::surface_mode_name(scene.surface));
  c.rule = find_rule(method, surface, c.lattice_aligned);
  const std::string what = method == "hpm"   ? surface + " surface"
                           : method == "fdm" ? std::string("FDM surface (stress imaging)")
                                             : std::string("FEM surface (the mesh edge)");
  std::string needs;
  if (c.rule)
    needs = std::isfinite(c.rule->min_points)
                ? strprintf("; the %s needs >= %s", what.c_str(), num(c.rule->min_points).c_str())
                : "; the " + what + " does not converge on it for Rayleigh waves";
  c.banner = strprintf(
      "  surface      %.1f points per minimum Rayleigh wavelength (c_R %s m/s at %s Hz; h = %s "
      "m), %s free surface%s%s",
      c.points_per_rayleigh, num(cr).c_str(), num(f_max).c_str(), num(h).c_str(),
      c.lattice_aligned ? "lattice-aligned" : "sloping or curved", needs.c_str(),
      c.rayleigh_excited ? ""
                         : (std::isfinite(nearest)
                                ? strprintf(" (no source within a Rayleigh wavelength of it, "
                                            "the nearest %s m away: weak surface waves)",
                                            num(nearest).c_str()).c_str()
                                : " (no source near it)"));
  if (!c.rule || !c.rayleigh_excited || c.points_per_rayleigh >= c.rule->min_points) return c;
  if (!std::isfinite(c.rule->min_points)) {
    c.warning = strprintf(
        "the staircase surface on a sloping or curved free surface carries Rayleigh waves "
        "wrongly at any spacing (docs/verification.md, Non-flat free surface: %s); use "
        "particles.surface = \"fitted\"",
        c.rule->evidence);
  } else {
    // The spacing that gives the rule's resolution, rounded down to two significant digits.
    const double exact = h * c.points_per_rayleigh / c.rule->min_points;
    const double step = std::pow(10.0, std::floor(std::log10(exact)) - 1.0);
    const double h_needed = std::floor(exact / step + 1e-9) * step;
    std::string alternative;
    if (method == "hpm" && scene.surface == particles::SurfaceMode::conforming)
      if (const SurfaceRule* fitted = find_rule("hpm", "fitted", c.lattice_aligned);
          fitted && c.points_per_rayleigh >= fitted->min_points)
        alternative = " or particles.surface = \"fitted\"";
    c.warning = strprintf(
        "%.1f points per minimum Rayleigh wavelength are fewer than the %s the %s needs "
        "(docs/verification.md: %s): expect errors in the surface waves; use %s <= %s m%s",
        c.points_per_rayleigh, num(c.rule->min_points).c_str(), what.c_str(), c.rule->evidence,
        spacing_key.c_str(), num(h_needed).c_str(), alternative.c_str());
  }
  return c;
}

std::optional<std::string> interval_warning(const Scene& scene, const std::string& key,
                                            double requested, int every, double dt,
                                            std::size_t n_steps) {
  const double actual = every * dt;
  if (!(requested > 0.0) || std::fabs(actual - requested) <= 0.1 * requested) return std::nullopt;
  std::string what;
  if (static_cast<std::size_t>(every) > n_steps)
    what = strprintf("longer than the run (%s s): only the state at t = 0 is written",
                     num(static_cast<double>(n_steps) * dt).c_str());
  else if (every == 1 && requested < dt)
    what = strprintf("shorter than the time step dt = %s s: written every step, i.e. every %s s",
                     num(dt).c_str(), num(actual).c_str());
  else
    what = strprintf("not a whole number of time steps (dt = %s s): written every %d steps, i.e. "
                     "every %s s",
                     num(dt).c_str(), every, num(actual).c_str());
  return strprintf("%s: %s = %s s is %s", scene.where(key).c_str(), key.c_str(),
                   num(requested).c_str(), what.c_str());
}

}  // namespace hpmseis::app
