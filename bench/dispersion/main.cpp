// dispersion: phase velocities of P, S and Rayleigh waves of the project's own HPM operator
// (bench/dispersion/dispersion.hpp; docs/method.md, "Dispersion of the operator").
//
//   dispersion [--weight mps|quadratic|uniform[,...]] [--radius 1.9[,...]] [--ehat 0.5[,...]]
//              [--factor 2] [--stabiliser kondo|dispersion_free] [--nu 0.25 | --vpvs 1.732]
//              [--surface NAME[:p/q][,...]]
//              [--slope p/q[,...]] [--offset F[,...]] [--ppw 10,12.5,...] [--angles 0,22.5,45]
//              [--courant default|off|C] [--depth 3.5] [--what bulk,rayleigh] [--json]
//   dispersion --validate
//
// Lists (comma-separated) run every combination; a surface NAME (staircase, fitted, conforming)
// with a slope (fitted:1/4) takes that slope only, a bare one every --slope. The conforming
// surface is analysed on flat surfaces only (skipped on slopes). --courant default is the project's default time step
// (0.8 x the stability estimate of the particle set: a lattice block for the bulk waves, the
// strip itself for the Rayleigh wave). --json prints one JSON object per line.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/dispersion/dispersion.hpp"
#include "core/error.hpp"
#include "core/format.hpp"

using namespace hpmseis;
using namespace hpmseis::dispersion;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  if (out.empty()) throw UsageError("empty list '" + text + "'");
  return out;
}

double to_number(const std::string& option, const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(v))
    throw UsageError(option + " '" + s + "' is not a number");
  return v;
}

std::vector<double> numbers(const std::string& option, const std::string& text) {
  std::vector<double> out;
  for (const std::string& s : split(text)) out.push_back(to_number(option, s));
  return out;
}

struct Slope {
  int p = 0, q = 1;
  std::string text() const { return strprintf("%d/%d", p, q); }
};

Slope parse_slope(const std::string& s) {
  const auto bar = s.find('/');
  Slope sl;
  try {
    std::size_t used = 0;
    if (bar == std::string::npos) {
      sl.p = std::stoi(s, &used);
      sl.q = 1;
      if (used != s.size()) throw std::invalid_argument(s);
    } else {
      sl.p = std::stoi(s.substr(0, bar), &used);
      if (used != bar) throw std::invalid_argument(s);
      sl.q = std::stoi(s.substr(bar + 1), &used);
      if (used != s.size() - bar - 1) throw std::invalid_argument(s);
    }
  } catch (const std::logic_error&) {
    throw UsageError("--slope '" + s + "' is not p/q with integers p, q");
  }
  if (sl.q < 1 || sl.p < 0 || sl.p > sl.q)
    throw UsageError("--slope " + s + ": needs q >= 1 and 0 <= p <= q (at most 45 degrees)");
  return sl;
}

particles::SurfaceMode parse_surface(const std::string& s) {
  if (s == "staircase") return particles::SurfaceMode::staircase;
  if (s == "fitted") return particles::SurfaceMode::fitted;
  if (s == "conforming") return particles::SurfaceMode::conforming;
  throw UsageError("--surface '" + s + "' is not staircase, fitted or conforming");
}

struct Options {
  std::vector<std::string> weights = {"mps"};
  std::vector<double> radii = {1.9}, ehats = {0.5};
  double factor = 2.0, poisson = 0.25;
  solver::Stabiliser stabiliser = solver::Stabiliser::kondo;
  bool closure = false;  ///< the consistent free surface (surface_closure.hpp)
  std::vector<std::string> surfaces = {"staircase"};
  std::vector<Slope> slopes = {Slope{}};
  /// Surface offsets (h) at x = 0 above a lattice cell edge; empty: 0 on a flat surface, 0.3
  /// on a slope.
  std::vector<double> offsets;
  std::vector<double> ppw = {10, 12.5, 18.5, 26, 37, 52, 74};
  std::vector<double> angles = {0, 22.5, 45};
  std::string courant = "default";
  double depth = 3.5;
  bool bulk = true, rayleigh = true, json = false, validate = false;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    if (k == "--json") { o.json = true; continue; }
    if (k == "--validate") { o.validate = true; continue; }
    if (k == "--help" || k == "-h") throw UsageError("help");
    if (a + 1 >= argc) throw UsageError(k + " needs a value");
    const std::string v = argv[++a];
    if (k == "--weight") {
      o.weights = split(v);
      for (const auto& w : o.weights) {
        try {
          parse_weight(w);
        } catch (const std::invalid_argument& e) {
          throw UsageError(std::string("--weight: ") + e.what());
        }
      }
    } else if (k == "--radius") o.radii = numbers(k, v);
    else if (k == "--ehat") o.ehats = numbers(k, v);
    else if (k == "--factor") o.factor = to_number(k, v);
    else if (k == "--closure") {
      if (v == "on") o.closure = true;
      else if (v == "off") o.closure = false;
      else throw UsageError("--closure: use on or off");
    } else if (k == "--stabiliser") {
      if (v == "kondo") o.stabiliser = solver::Stabiliser::kondo;
      else if (v == "dispersion_free") o.stabiliser = solver::Stabiliser::dispersion_free;
      else throw UsageError("--stabiliser: use kondo or dispersion_free");
    }
    else if (k == "--nu") o.poisson = to_number(k, v);
    else if (k == "--vpvs") {
      const double r = to_number(k, v);
      if (!(r > std::sqrt(2.0))) throw UsageError("--vpvs must exceed sqrt(2)");
      o.poisson = (r * r - 2.0) / (2.0 * (r * r - 1.0));
    } else if (k == "--surface") {
      o.surfaces = split(v);
      for (const auto& s : o.surfaces) {
        parse_surface(s.substr(0, s.find(':')));
        if (s.find(':') != std::string::npos) parse_slope(s.substr(s.find(':') + 1));
      }
    } else if (k == "--slope") {
      o.slopes.clear();
      for (const auto& s : split(v)) o.slopes.push_back(parse_slope(s));
    } else if (k == "--offset") {
      o.offsets = numbers(k, v);
      for (double f : o.offsets)
        if (!(f >= 0.0 && f < 1.0)) throw UsageError("--offset values must lie in [0, 1) (h)");
    }
    else if (k == "--ppw") o.ppw = numbers(k, v);
    else if (k == "--angles") o.angles = numbers(k, v);
    else if (k == "--courant") o.courant = v;
    else if (k == "--depth") o.depth = to_number(k, v);
    else if (k == "--what") {
      o.bulk = o.rayleigh = false;
      for (const auto& w : split(v)) {
        if (w == "bulk") o.bulk = true;
        else if (w == "rayleigh") o.rayleigh = true;
        else throw UsageError("--what '" + w + "' is not bulk or rayleigh");
      }
    } else {
      throw UsageError("unknown option " + k);
    }
  }
  if (!(o.poisson > 0.0 && o.poisson < 0.5)) throw UsageError("--nu must lie in (0, 0.5)");
  for (double r : o.radii)
    if (!(r > 1.0 && r <= 4.0)) throw UsageError("--radius values must lie in (1, 4] (r_e / h)");
  for (double e : o.ehats)
    if (!(e >= 0.0)) throw UsageError("--ehat values must be >= 0 (E_hat / E)");
  if (!(o.factor > 0.0)) throw UsageError("--factor must be > 0");
  // The conforming surface is analysed on flat surfaces only: a list that has nothing else
  // to run is refused here, before any output.
  bool runnable = false;
  for (const std::string& entry : o.surfaces) {
    const auto colon = entry.find(':');
    const bool conforming = entry.substr(0, colon) == "conforming";
    if (colon != std::string::npos)
      runnable |= !conforming || parse_slope(entry.substr(colon + 1)).p == 0;
    else
      for (const Slope& sl : o.slopes) runnable |= !conforming || sl.p == 0;
  }
  if (o.rayleigh && !runnable)
    throw UsageError("the conforming surface is analysed on flat surfaces only (--slope 0/1)");
  for (double p : o.ppw)
    if (!(p >= 4.0)) throw UsageError("--ppw values must be >= 4 points per S wavelength");
  if (o.courant != "default" && o.courant != "off") {
    const double c = to_number("--courant", o.courant);
    if (!(c >= 0.0)) throw UsageError("--courant must be default, off or a number >= 0");
  }
  if (!(o.depth >= 1.0)) throw UsageError("--depth must be >= 1 Rayleigh wavelength");
  return o;
}

/// The Courant number to use given the option and the configuration's default.
double courant_of(const Options& o, double default_value) {
  if (o.courant == "default") return default_value;
  if (o.courant == "off") return 0.0;
  return std::stod(o.courant);
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

std::string json_number(double v) { return std::isfinite(v) ? strprintf("%.10g", v) : "null"; }

/// Observed order of convergence between two errors at two resolutions.
double order(double e1, double p1, double e2, double p2) {
  return std::log(std::fabs(e1) / std::fabs(e2)) / std::log(p2 / p1);
}

struct Config {
  std::string weight;
  double radius, ehat;
};

solver::HpmParameters parameters(const Config& c, const Options& o) {
  const double factor = o.factor;
  solver::HpmParameters p;
  p.stabiliser = o.stabiliser;
  p.consistent_surface = o.closure;
  p.weight = parse_weight(c.weight);
  p.influence_radius = c.radius;
  p.artificial_force_ratio = c.ehat;
  p.artificial_force_factor = factor;
  return p;
}

std::string config_json(const Config& c, const Options& o, const Medium& m) {
  return strprintf("\"weight\": \"%s\", \"radius\": %g, \"ehat\": %g, \"factor\": %g, \"nu\": %g, "
                   "\"vp_vs\": %.6f, \"stabiliser\": \"%s\", \"closure\": %s",
                   c.weight.c_str(), c.radius, c.ehat, o.factor, m.poisson, m.vp(),
                   solver::stabiliser_name(o.stabiliser), o.closure ? "true" : "false");
}

void run_bulk(const Config& cfg, const Options& o, const Medium& medium) {
  const auto t0 = std::chrono::steady_clock::now();
  const BulkAnalysis bulk(parameters(cfg, o), medium);
  const double courant = courant_of(o, bulk.courant());
  const OperatorChecks& ch = bulk.checks();
  if (!o.json) {
    std::printf("\nbulk waves: weight %s, r_e %g h, E_hat/E %g, nu %g (vp/vs %.4f); patch %d x %d, "
                "%zu probes; linearity %.1e, symmetry %.1e, periodic %.1e\n",
                cfg.weight.c_str(), cfg.radius, cfg.ehat, medium.poisson, medium.vp(),
                2 * bulk.patch_half() + 1, 2 * bulk.patch_half() + 1, ch.probes, ch.linearity,
                ch.symmetry, ch.translation);
    std::printf("Verlet at Courant number %.4f (%s)\n", courant,
                o.courant == "default" ? "default: 0.8 x the limit of a 40 x 40 lattice block" : "given");
    std::printf("%8s %6s | %10s %10s %10s | %8s %10s %10s %10s   (c/c_exact - 1, %%)\n", "S-ppw",
                "angle", "S at k", "S at f", "S Verlet", "P-ppw", "P at k", "P at f", "P Verlet");
  }
  for (double angle : o.angles)
    for (double ppw : o.ppw) {
      const PhaseVelocity s = bulk.phase_velocity(0, ppw, angle * kPi / 180.0, courant);
      const PhaseVelocity p = bulk.phase_velocity(1, ppw, angle * kPi / 180.0, courant);
      const double vs = medium.vs(), vp = medium.vp();
      if (o.json) {
        for (int w = 0; w < 2; ++w) {
          const PhaseVelocity& v = w == 0 ? s : p;
          const double c = w == 0 ? vs : vp;
          std::printf("{\"kind\": \"bulk\", \"wave\": \"%s\", %s, \"angle_deg\": %g, \"ppw_s\": %g, "
                      "\"ppw\": %.6g, \"err_k_pct\": %s, \"err_f_pct\": %s, \"courant\": %.6g, "
                      "\"err_k_verlet_pct\": %s, \"err_f_verlet_pct\": %s}\n",
                      w == 0 ? "S" : "P", config_json(cfg, o, medium).c_str(), angle, ppw,
                      ppw * c / vs, json_number(100 * (v.c_k / c - 1)).c_str(),
                      json_number(100 * (v.c_f / c - 1)).c_str(), courant,
                      json_number(100 * (v.c_k_verlet / c - 1)).c_str(),
                      json_number(100 * (v.c_f_verlet / c - 1)).c_str());
        }
      } else {
        std::printf("%8g %6g | %+10.4f %+10.4f %+10.4f | %8.2f %+10.4f %+10.4f %+10.4f\n", ppw,
                    angle, 100 * (s.c_k / vs - 1), 100 * (s.c_f / vs - 1),
                    100 * (s.c_f_verlet / vs - 1), ppw * vp / vs, 100 * (p.c_k / vp - 1),
                    100 * (p.c_f / vp - 1), 100 * (p.c_f_verlet / vp - 1));
      }
    }
  if (!o.json)
    std::printf("(%.1f s)\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void run_rayleigh(const Config& cfg, const std::string& surface, const Slope& slope,
                  double offset, const Options& o, const Medium& medium) {
  const auto t0 = std::chrono::steady_clock::now();
  double max_ppw = 0.0;
  for (double p : o.ppw) max_ppw = std::max(max_ppw, p);
  StripSpec spec;
  spec.surface = parse_surface(surface);
  spec.slope_p = slope.p;
  spec.slope_q = slope.q;
  spec.offset = offset;
  spec.depth = o.depth * max_ppw * medium.rayleigh() / medium.vs() + 2.0 * cfg.radius + 3.0;
  const RayleighAnalysis ra(parameters(cfg, o), medium, spec);
  const double courant = courant_of(o, ra.courant());
  const OperatorChecks& ch = ra.checks();
  const double angle = std::atan2(slope.p, slope.q) * 180.0 / kPi;
  if (!o.json) {
    std::printf("\nRayleigh wave: surface %s, slope %s (%.2f degrees), offset %g h; weight %s, "
                "r_e %g h, E_hat/E %g, nu %g (c_R/vs %.6f)\n",
                surface.c_str(), slope.text().c_str(), angle, spec.offset, cfg.weight.c_str(),
                cfg.radius, cfg.ehat, medium.poisson, medium.rayleigh());
    std::printf("strip %d columns x %.0f h deep, %zu particles, cell period %.4f h, %zu probes; "
                "linearity %.1e, symmetry %.1e, periodic %.1e, K_b hermitian %.1e\n",
                ra.columns(), spec.depth, ra.particles(), ra.period(), ch.probes, ch.linearity,
                ch.symmetry, ch.translation, ch.hermitian);
    std::printf("Verlet at Courant number %.4f (%s)\n", courant,
                o.courant == "default" ? "default: 0.8 x the limit of the strip's particles" : "given");
    std::printf("%8s | %10s %10s %10s %10s | %7s | %4s %6s %6s %6s   (c/c_R - 1, %%)\n", "ppw",
                "at k", "at f", "Verlet k", "Verlet f", "order f", "mode", "dofs", "top", "rough");
  }
  double prev_err = NAN, prev_ppw = NAN;
  for (double ppw : o.ppw) {
    const RayleighResult r = ra.at(ppw, courant, o.depth);
    const double cr = medium.rayleigh();
    const double ek = r.v.c_k / cr - 1, ef = r.v.c_f / cr - 1;
    const double ekv = r.v.c_k_verlet / cr - 1, efv = r.v.c_f_verlet / cr - 1;
    const double ord = std::isfinite(prev_err) ? order(prev_err, prev_ppw, ef, ppw) : NAN;
    if (o.json) {
      std::printf("{\"kind\": \"rayleigh\", \"surface\": \"%s\", \"slope\": \"%s\", "
                  "\"slope_deg\": %.4f, \"offset\": %g, %s, \"ppw\": %g, \"err_k_pct\": %s, "
                  "\"err_f_pct\": %s, \"order_f\": %s, \"courant\": %.6g, "
                  "\"err_k_verlet_pct\": %s, \"err_f_verlet_pct\": %s, \"group_over_cr\": %.8g, "
                  "\"mode_index\": %d, \"dofs\": %zu, \"top_fraction\": %.4f, "
                  "\"roughness\": %.4g, \"free_depth_wavelengths\": %g}\n",
                  surface.c_str(), slope.text().c_str(), angle, spec.offset,
                  config_json(cfg, o, medium).c_str(), ppw, json_number(100 * ek).c_str(),
                  json_number(100 * ef).c_str(), json_number(ord).c_str(), courant,
                  json_number(100 * ekv).c_str(), json_number(100 * efv).c_str(),
                  r.v.group / cr, r.mode_index, r.free_dofs, r.mode.top_fraction,
                  r.mode.roughness, o.depth);
    } else {
      std::printf("%8g | %+10.4f %+10.4f %+10.4f %+10.4f | %7s | %4d %6zu %6.3f %6.3f\n", ppw,
                  100 * ek, 100 * ef, 100 * ekv, 100 * efv,
                  std::isfinite(ord) ? strprintf("%.2f", ord).c_str() : "", r.mode_index,
                  r.free_dofs, r.mode.top_fraction, r.mode.roughness);
    }
    std::fflush(stdout);
    prev_err = ef;
    prev_ppw = ppw;
  }
  if (!o.json)
    std::printf("(%.1f s)\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

// ---------------------------------------------------------------------------------------------
// --validate

struct Validation {
  int failed = 0, passed = 0;
  void check(bool ok, const std::string& what) {
    std::printf("%s  %s\n", ok ? "pass" : "FAIL", what.c_str());
    (ok ? passed : failed)++;
  }
  /// A number against a reference given to `decimals` decimals (in %): agreement within
  /// 1e-3 relative or half a unit of the last given decimal, whichever is larger.
  void against(const std::string& what, double value_pct, double ref_pct, int decimals) {
    const double tol = std::max(1e-3 * std::fabs(ref_pct), 0.5 * std::pow(10.0, -decimals));
    check(std::fabs(value_pct - ref_pct) <= tol,
          strprintf("%s: %+.5f %% (reference %+.*f %%, |difference| %.1e <= %.1e)", what.c_str(),
                    value_pct, decimals, ref_pct, std::fabs(value_pct - ref_pct), tol));
  }
  void within(const std::string& what, double value, double lo, double hi) {
    check(value >= lo && value <= hi, strprintf("%s: %.6g in [%g, %g]", what.c_str(), value, lo, hi));
  }
};

void check_operator(Validation& v, const std::string& what, const OperatorChecks& c) {
  v.check(c.linearity <= 1e-10 && c.symmetry <= 1e-10 && c.translation <= 1e-10 &&
              c.hermitian <= 1e-10,
          strprintf("%s: linear %.1e, symmetric %.1e, periodic %.1e, K_b hermitian %.1e (all <= "
                    "1e-10)", what.c_str(), c.linearity, c.symmetry, c.translation, c.hermitian));
}

int validate() {
  // The independent re-implementation's setting: h = rho = mu = 1, nu = 0.25, mps weight,
  // r_e = 1.9 h, E_hat = 0.5 E, C_i = 2 V_i E_hat / tr(A_i) with the particle's own A_i;
  // phase velocities at the exact wave's wavenumber.
  Validation v;
  const Medium medium;
  solver::HpmParameters p;
  const BulkAnalysis bulk(p, medium);
  check_operator(v, "bulk patch operator", bulk.checks());
  const double vs = medium.vs(), vp = medium.vp();
  auto s_err = [&](double ppw, double deg) {
    return 100 * (bulk.phase_velocity(0, ppw, deg * kPi / 180, 0).c_k / vs - 1);
  };
  auto p_err = [&](double ppw, double deg) {
    return 100 * (bulk.phase_velocity(1, ppw, deg * kPi / 180, 0).c_k / vp - 1);
  };
  v.against("bulk S along x at 18.5 ppw", s_err(18.5, 0), -0.1253, 4);
  v.against("bulk S along x at 37 ppw", s_err(37, 0), -0.0304, 4);
  v.against("bulk S along x at 74 ppw", s_err(74, 0), -0.00753, 5);
  v.against("bulk S at 45 degrees at 18.5 ppw", s_err(18.5, 45), -0.1450, 4);
  v.against("bulk P along x at 18.5 S-ppw", p_err(18.5, 0), -0.4395, 4);
  v.against("bulk P at 45 degrees at 18.5 S-ppw", p_err(18.5, 45), -0.5046, 4);
  v.within("bulk S order between 37 and 74 ppw", order(s_err(37, 0), 37, s_err(74, 0), 74),
           1.95, 2.05);
  // The same re-implementation printed to 7 decimals (of a percent): the bulk agrees to all of
  // them (within half a unit of the last).
  auto close = [&](const std::string& what, double value, double ref, double tol) {
    v.check(std::fabs(value - ref) <= tol,
            strprintf("%s: %+.7f %% (7-decimal reference %+.7f %%, |difference| %.1e <= %.1e)",
                      what.c_str(), value, ref, std::fabs(value - ref), tol));
  };
  close("bulk S along x at 18.5 ppw", s_err(18.5, 0), -0.1252605, 5e-8);
  close("bulk S along x at 37 ppw", s_err(37, 0), -0.0303603, 5e-8);
  close("bulk S along x at 74 ppw", s_err(74, 0), -0.0075299, 5e-8);
  close("bulk S at 45 degrees at 18.5 ppw", s_err(18.5, 45), -0.1450501, 5e-8);
  close("bulk P along x at 18.5 S-ppw", p_err(18.5, 0), -0.4395409, 5e-8);
  close("bulk P at 45 degrees at 18.5 S-ppw", p_err(18.5, 45), -0.5045637, 5e-8);
  {
    const BulkAnalysis larger(p, medium, 3);
    double worst = 0.0;
    for (double deg : {0.0, 30.0, 45.0})
      for (int w = 0; w < 2; ++w) {
        const double k = 2 * kPi / 10, c = std::cos(deg * kPi / 180), s = std::sin(deg * kPi / 180);
        worst = std::max(worst, std::fabs(larger.omega2(k * c, k * s, w) / bulk.omega2(k * c, k * s, w) - 1));
      }
    v.check(worst <= 1e-12, strprintf("bulk symbol unchanged by a patch 3 particles larger on "
                                      "each side: %.1e <= 1e-12", worst));
  }

  // Rayleigh wave on the flat staircase.
  StripSpec spec;
  const double max_ppw = 104.7;
  spec.depth = 4.5 * max_ppw * medium.rayleigh() + 2 * p.influence_radius + 3;
  const RayleighAnalysis strip(p, medium, spec);
  check_operator(v, "staircase strip operator", strip.checks());
  const double cr = medium.rayleigh();
  const double ppws[] = {18.5, 26.2, 37, 52.3, 74, 104.7};
  const double refs[] = {-0.0053, -0.1147, -0.1058, -0.0725, -0.0438, -0.0247};
  double err[6];
  for (int i = 0; i < 6; ++i) {
    const RayleighResult r = strip.at(ppws[i], 0.0);
    err[i] = 100 * (r.v.c_k / cr - 1);
    v.against(strprintf("Rayleigh, flat staircase, at %g ppw", ppws[i]), err[i], refs[i], 4);
  }
  // To 7 decimals the Rayleigh numbers differ by up to 7e-7 %: the reference's strip ends 2 rows
  // below the free depth with a free bottom, clamped; this one clamps particles that have full
  // neighbourhoods below (an exp(-2 s D) effect, measured 1.2e-7 in c).
  const double refs7[] = {-0.0053027, -0.1147211, -0.1058380, -0.0725088, -0.0437736};
  for (int i = 0; i < 5; ++i)
    close(strprintf("Rayleigh, flat staircase, at %g ppw", ppws[i]), err[i], refs7[i], 1.5e-6);
  // The surfaces as they are today: errors at 18.5, 37 and 74 ppw within 1 % of the value
  // measured (either way: an improvement fails too, so that it is noticed and these numbers
  // are updated) and the observed order between 37 and 74 ppw within 0.03.
  struct Today {
    const char* name;
    particles::SurfaceMode surface;
    int p, q;
    double err[3];  // % at 18.5, 37, 74 ppw
  };
  const Today today[] = {
      {"flat staircase", particles::SurfaceMode::staircase, 0, 1, {-0.005303, -0.105837, -0.043773}},
      {"flat conforming", particles::SurfaceMode::conforming, 0, 1, {1.334006, 0.232923, 0.023382}},
      {"fitted slope 1/4", particles::SurfaceMode::fitted, 1, 4, {0.047809, -0.086294, -0.041556}},
      {"fitted slope 1/2", particles::SurfaceMode::fitted, 1, 2, {0.184084, -0.055417, -0.034811}},
  };
  for (const Today& t : today) {
    StripSpec ts;
    ts.surface = t.surface;
    ts.slope_p = t.p;
    ts.slope_q = t.q;
    ts.offset = t.p == 0 ? 0.0 : 0.3;
    ts.depth = 3.5 * 74 * cr + 2 * p.influence_radius + 3;
    const RayleighAnalysis ra(p, medium, ts);
    if (t.surface != particles::SurfaceMode::staircase)
      check_operator(v, strprintf("%s strip operator", t.name), ra.checks());
    const double at[3] = {18.5, 37, 74};
    double e[3];
    for (int i = 0; i < 3; ++i) {
      e[i] = 100 * (ra.at(at[i], 0.0).v.c_k / cr - 1);
      const double lo = std::min(0.99 * t.err[i], 1.01 * t.err[i]);
      const double hi = std::max(0.99 * t.err[i], 1.01 * t.err[i]);
      v.within(strprintf("Rayleigh error (%%) today, %s, %g ppw", t.name, at[i]), e[i], lo, hi);
    }
    const double o_today = order(t.err[1], 37, t.err[2], 74);
    v.within(strprintf("Rayleigh order today between 37 and 74 ppw, %s", t.name),
             order(e[1], 37, e[2], 74), o_today - 0.03, o_today + 0.03);
  }
  // The targeted solver against a dense one, the strip against a wider one and a deeper one.
  {
    const RayleighResult a = strip.at(18.5, 0.0), b = strip.at(18.5, 0.0, 3.5, true);
    v.check(std::fabs(a.v.c_k / b.v.c_k - 1) <= 1e-12 && a.mode_index == b.mode_index,
            strprintf("subspace iteration against the dense solver at 18.5 ppw: %.1e <= 1e-12",
                      std::fabs(a.v.c_k / b.v.c_k - 1)));
    StripSpec wide = spec;
    wide.extra_columns = 3;
    wide.depth = 3.5 * 37 * cr + 2 * p.influence_radius + 3;
    const RayleighAnalysis wider(p, medium, wide);
    double worst = 0.0;
    for (double ppw : {10.0, 18.5, 37.0})
      worst = std::max(worst, std::fabs(wider.at(ppw, 0.0).v.c_k / strip.at(ppw, 0.0).v.c_k - 1));
    v.check(worst <= 1e-12, strprintf("Rayleigh speed unchanged by 3 more columns on each side: "
                                      "%.1e <= 1e-12", worst));
    double deep = 0.0;
    for (double ppw : {10.0, 18.5, 37.0, 74.0})
      deep = std::max(deep, std::fabs(strip.at(ppw, 0.0, 4.5).v.c_k / strip.at(ppw, 0.0).v.c_k - 1));
    // The clamped depth acts through exp(-2 s D), s = k sqrt(1 - c_R^2 / vs^2): 3e-8 at 3.5
    // wavelengths (measured 1.2e-7 in c, 1e-5 of a percent: below the digits reported).
    v.check(deep <= 3e-7, strprintf("Rayleigh speed with 4.5 instead of 3.5 free wavelengths: "
                                    "%.1e <= 3e-7", deep));
    // The fixed-frequency value from the Newton step against a solve at that wavenumber.
    const RayleighResult f = strip.at(18.5, 0.0);
    const double k_scale = cr / f.v.c_f;  // k_f / k_exact
    const RayleighResult g = strip.at(18.5, 0.0, 3.5, false, k_scale);
    const double omega0 = 2 * kPi / 18.5, omega_g = g.v.c_k * k_scale * 2 * kPi / (18.5 * cr);
    v.check(std::fabs(omega_g / omega0 - 1) <= 1e-8,
            strprintf("Newton step to the frequency: the mode at k_f has the frequency to %.1e "
                      "<= 1e-8", std::fabs(omega_g / omega0 - 1)));
  }
  std::printf("%d passed, %d failed\n", v.passed, v.failed);
  return v.failed == 0 ? 0 : 1;
}

const char* kUsage =
    "usage: dispersion [--weight mps|quadratic|uniform[,...]] [--radius R[,...]] [--ehat E[,...]]\n"
    "                  [--factor D] [--stabiliser kondo|dispersion_free] [--closure on|off]\n"
    "                  [--nu NU | --vpvs R]\n"
    "                  [--surface staircase|fitted|conforming[:p/q][,...]]\n"
    "                  [--slope p/q[,...]] [--offset F[,...]] [--ppw P[,...]] [--angles DEG[,...]]\n"
    "                  [--courant default|off|C] [--depth WAVELENGTHS] [--what bulk,rayleigh] [--json]\n"
    "       dispersion --validate\n";

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse(argc, argv);
  } catch (const UsageError& e) {
    if (std::string(e.what()) == "help") {
      std::printf("%s", kUsage);
      return 0;
    }
    std::fprintf(stderr, "dispersion: error: %s (dispersion --help lists the options)\n", e.what());
    return 2;
  }
  try {
    if (o.validate) return validate();
    const auto t0 = std::chrono::steady_clock::now();
    Medium medium;
    medium.poisson = o.poisson;
    std::vector<std::string> failures;
    for (const std::string& w : o.weights)
      for (double r : o.radii)
        for (double e_hat : o.ehats) {
          const Config cfg{w, r, e_hat};
          if (o.bulk) run_bulk(cfg, o, medium);
          if (!o.rayleigh) continue;
          for (const std::string& entry : o.surfaces) {
            // "fitted:1/4" names its own slope; a bare name takes every --slope.
            const auto colon = entry.find(':');
            const std::string s = entry.substr(0, colon);
            const std::vector<Slope> slopes = colon == std::string::npos
                                                  ? o.slopes
                                                  : std::vector<Slope>{parse_slope(entry.substr(colon + 1))};
            for (const Slope& sl : slopes) {
              if (sl.p != 0 && s == "conforming") continue;  // flat only (checked in parse)
              const std::vector<double> offsets =
                  o.offsets.empty() ? std::vector<double>{sl.p == 0 ? 0.0 : 0.3} : o.offsets;
              for (double offset : offsets) {
                try {
                  run_rayleigh(cfg, s, sl, offset, o, medium);
                } catch (const std::runtime_error& e) {
                  // One configuration failing (no Rayleigh mode found, a particle set that
                  // HpmModel refuses) does not stop a table: it is reported, exit status 1.
                  failures.push_back(strprintf("surface %s, slope %s, offset %g, weight %s, r_e %g, "
                                               "E_hat/E %g: %s", s.c_str(), sl.text().c_str(),
                                               offset, w.c_str(), r, e_hat, e.what()));
                  if (o.json)
                    std::printf("{\"kind\": \"error\", \"surface\": \"%s\", \"slope\": \"%s\", "
                                "\"offset\": %g, %s, \"message\": \"%s\"}\n",
                                s.c_str(), sl.text().c_str(), offset,
                                config_json(cfg, o, medium).c_str(), json_escape(e.what()).c_str());
                }
              }
            }
          }
        }
    if (!o.json)
      std::printf("\ntotal %.1f s\n",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    for (const std::string& f : failures) std::fprintf(stderr, "dispersion: failed: %s\n", f.c_str());
    if (!failures.empty()) return 1;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "dispersion: error: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "dispersion: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dispersion: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
