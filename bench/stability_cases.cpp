#include "bench/stability_cases.hpp"

#include <cmath>
#include <cstdlib>
#include <random>

#include "core/error.hpp"
#include "core/format.hpp"
#include "geometry/domain.hpp"
#include "geometry/validate.hpp"
#include "particlizer/lattice_fill.hpp"
#include "solver/hpm/hpm_simulation.hpp"

namespace hpmseis::stability_cases {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A domain from a counter-clockwise outer ring and clockwise holes, every boundary free.
geometry::Domain polygon_domain(const std::string& what, geometry::Ring outer,
                                std::vector<geometry::Ring> holes = {}) {
  geometry::Domain d;
  d.type = "polygon";
  d.description = what;
  d.outer = std::move(outer);
  d.holes = std::move(holes);
  d.update_bounds();
  geometry::tag_boundary(d, [](std::size_t, std::size_t r) {
    geometry::BoundarySegment s;
    s.kind = geometry::BoundaryKind::free;
    s.name = r == 0 ? "surface" : "cavity";
    s.origin = "stability_cases";
    return s;
  });
  geometry::validate(d);
  return d;
}

/// The integer after `prefix` in `name` (and after 'x' the second one), or false.
bool parse_suffix(const std::string& name, const std::string& prefix, int& a, int* b = nullptr) {
  if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size()) return false;
  char* end = nullptr;
  const std::string rest = name.substr(prefix.size());
  a = static_cast<int>(std::strtol(rest.c_str(), &end, 10));
  if (end == rest.c_str()) return false;
  if (*end == 'x' && b) {
    char* end2 = nullptr;
    *b = static_cast<int>(std::strtol(end + 1, &end2, 10));
    return *end2 == '\0' && end2 != end + 1;
  }
  return *end == '\0';
}

}  // namespace

solver::Material material_of(double nu) {
  return {"solid", kVp, kVp * std::sqrt((1.0 - 2.0 * nu) / (2.0 * (1.0 - nu))), kRho};
}

Case build_case(const std::string& g, double nu, int size, double jitter, double radius) {
  const double s = size, b = 0.5 * size;  // block width and height of the feature geometries
  Case c;
  c.materials = {material_of(nu)};
  particles::LatticeSpec spec(1.0, 0);
  spec.influence_radius = radius;
  geometry::Domain d;
  int a = 0, n = 0, hgt = 4;
  if (g == "block" || g == "contrast10") {
    d = geometry::make_box({0.0, s, 0.0, s, {}});
    c.description = strprintf("%dx%d free lattice block", size, size);
  } else if (parse_suffix(g, "slope", a) || parse_suffix(g, "conforming", a)) {
    if (!(a > 0 && a < 90)) throw InputError("slope angle must be in (0, 90): " + g);
    const double rise = 12.0, x0 = 10.0, x1 = x0 + rise / std::tan(a * kPi / 180.0);
    if (!(x1 < s - 3.0)) throw InputError("slope too gentle for the block: " + g);
    d = polygon_domain(g, {{0, 0}, {s, 0}, {s, b + rise}, {x1, b + rise}, {x0, b}, {0, b}});
    if (g[0] == 'c') spec.surface = particles::SurfaceMode::conforming;
    c.description = strprintf("%dx%d block, top rising %g h at %d degrees%s", size, size / 2,
                              rise, a, g[0] == 'c' ? ", conforming surface particles" : "");
  } else if (g == "peak1") {
    const double xc = std::floor(0.5 * s);
    d = polygon_domain(g, {{0, 0}, {s, 0}, {s, b}, {xc + 1, b}, {xc + 1, b + 1}, {xc, b + 1},
                           {xc, b}, {0, b}});
    c.description = strprintf("%dx%d block with one particle on its flat top", size, size / 2);
  } else if (parse_suffix(g, "ridge", n) && n >= 1) {
    // Band x - (y - b) in [xa, xa + n + 1]: n + 1 diagonals of lattice points (centres never
    // on its edges), 10 h tall. The top is squared off (the second row from the top one
    // particle longer on the right) so the tip particle has 3 neighbours, not 2.
    const double len = 10.0, xa = std::floor(0.5 * s) - 4.75, w = n + 1;
    d = polygon_domain(g, {{0, 0}, {s, 0}, {s, b}, {xa + w, b}, {xa + w + len - 2, b + len - 2},
                           {xa + w + len - 0.35, b + len - 2}, {xa + w + len - 0.35, b + len},
                           {xa + len, b + len}, {xa, b}, {0, b}});
    c.description = strprintf("%dx%d block with a 45-degree staircase ridge %g h tall, %d "
                              "particles per row, squared-off top", size, size / 2, len, n + 1);
  } else if (parse_suffix(g, "column", n, &hgt) && n >= 1 && hgt >= 1) {
    const double xc = std::floor(0.5 * s);
    d = polygon_domain(g, {{0, 0}, {s, 0}, {s, b}, {xc + n, b}, {xc + n, b + hgt}, {xc, b + hgt},
                           {xc, b}, {0, b}});
    c.description = strprintf("%dx%d block with a column %d particles wide and %d tall", size,
                              size / 2, n, hgt);
  } else if (g.rfind("wavy", 0) == 0 || g.rfind("peaks", 0) == 0 ||
             g.rfind("cliffends", 0) == 0) {
    std::string name = g;
    for (const auto& [suffix, mode] : {std::pair<std::string, particles::SurfaceMode>{
                                           "_fitted", particles::SurfaceMode::fitted},
                                       {"_conforming", particles::SurfaceMode::conforming}})
      if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        spec.surface = mode;
        name.resize(name.size() - suffix.size());
      }
    // The ring runs counter-clockwise: bottom left, bottom right, then the surface from right
    // to left.
    geometry::Ring ring;
    std::vector<Vec2> top;  // left to right
    double bottom = -20.0;
    if (parse_suffix(name, "wavy", a)) {
      if (!(a > 0 && a < 90)) throw InputError("slope angle must be in (0, 90): " + g);
      const double wavelength = 0.5 * s, amp = std::tan(a * kPi / 180.0) * wavelength / (2 * kPi);
      for (int k = 0; k <= 4 * size; ++k) {
        const double x = 0.25 * k;
        top.push_back({x, amp * std::sin(2 * kPi * x / wavelength)});
      }
      bottom = -amp - 10.0;
    } else if (name == "peaks") {
      // The spike lies between two lattice columns (centres at k + 1/2).
      const double xp = std::floor(0.3 * s), xs = std::floor(0.7 * s) + 0.55;
      top = {{0, 0}, {xp, 0}, {xp + 0.5, 5}, {xp + 1, 0}, {xs, 0}, {xs + 0.2, 15}, {xs + 0.4, 0},
             {s, 0}};
    } else if (name == "cliffends") {
      top = {{0, 20}, {0.2, 0}, {s - 0.25, 0}, {s, 20}};
    } else {
      throw InputError("unknown steep geometry '" + g + "' (wavyA, peaks, cliffends)");
    }
    ring = {{0, bottom}, {s, bottom}};
    for (std::size_t k = top.size(); k-- > 0;) ring.push_back(top[k]);
    d = polygon_domain(g, ring);
    c.description = strprintf("%s surface, %s", particles::surface_mode_name(spec.surface),
                              name == "peaks"       ? "a one-particle peak and a spike 0.4 h wide"
                              : name == "cliffends" ? "a profile starting and ending on a cliff"
                                                    : strprintf("a wavy profile with %d-degree "
                                                                "slopes ending on its steepest "
                                                                "slope", a).c_str());
  } else if (g == "cavity") {
    const double r = 3.0, cx = 0.5 * s, cy = b - 2.0 - r;
    geometry::Ring hole;
    for (int k = 0; k < 48; ++k) {  // clockwise
      const double t = -2.0 * kPi * k / 48.0;
      hole.push_back({cx + r * std::cos(t), cy + r * std::sin(t)});
    }
    d = polygon_domain(g, {{0, 0}, {s, 0}, {s, b}, {0, b}}, {hole});
    c.description = strprintf("%dx%d block with a free hole of radius %g h, its top 2 h below "
                              "the surface", size, size / 2, r);
  } else {
    throw InputError("unknown geometry '" + g + "' (block, slopeA, conformingA, peak1, ridgeN, "
                     "columnN, columnNxH, cavity, contrast10)");
  }
  c.particles = particles::fill_lattice(d, spec);
  particles::ParticleSet& ps = c.particles;
  if (g == "contrast10") {
    // Soft upper half: impedance 800 * 1350 = 1.08e6 against 4000 * 2700 = 1.08e7.
    const double vp = 800.0;
    c.materials.push_back({"soft", vp, vp / kVp * c.materials[0].vs, 1350.0});
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.y[i] > 0.5 * s) ps.material[i] = 1;
    c.description += ", upper half 1:10 impedance (vp 800 m/s, rho 1350 kg/m^3)";
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dist(-jitter, jitter);
  for (std::size_t i = 0; i < ps.size() && jitter > 0.0; ++i) {
    ps.x[i] += dist(rng) * ps.spacing;
    ps.y[i] += dist(rng) * ps.spacing;
  }
  return c;
}

double energy_error(const solver::HpmModel& m, double courant, int steps,
                    solver::TimeScheme scheme) {
  solver::TimeSettings ts;
  ts.scheme = scheme;
  ts.dt = courant * m.spacing() / kVp;
  ts.duration = *ts.dt * steps;
  ts.allow_unstable = true;
  solver::HpmSimulation sim(m, {}, {}, ts);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> vx(m.size()), vy(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    vx[i] = std::sin(0.2 * m.ref_x[i]) * std::cos(0.13 * m.ref_y[i]) + 0.1 * u(rng);
    vy[i] = std::cos(0.17 * m.ref_x[i] + 0.3) * std::sin(0.11 * m.ref_y[i]) + 0.1 * u(rng);
  }
  sim.set_initial_velocity(vx, vy);
  const double h0 = sim.energy().total();
  double worst = 0.0;
  for (int k = 1; k <= steps; ++k) {
    sim.step();
    if (k % 20 == 0) {
      const double e = std::fabs(sim.energy().total() - h0) / h0;
      if (!std::isfinite(e) || e > 1.0) return INFINITY;
      worst = std::max(worst, e);
    }
  }
  return worst;
}

}  // namespace hpmseis::stability_cases
