// Gridded models: the reader of "x y vp vs rho" files and bilinear interpolation.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"
#include "solver/common/material.hpp"

namespace hpmseis::solver {

namespace {

struct Row {
  double x, y, vp, vs, rho;
  std::size_t line;
};

/// The distinct values of `v` (sorted), merging values closer than `tol`.
std::vector<double> distinct(std::vector<double> v, double tol) {
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (double a : v)
    if (out.empty() || a - out.back() > tol) out.push_back(a);
  return out;
}

/// Checks that the sorted `axis` is uniform and returns its spacing.
double uniform_spacing(const std::vector<double>& axis, const std::string& path, const char* name) {
  if (axis.size() < 2)
    throw InputError(strprintf("%s: the grid has %zu distinct %s value(s); a gridded model needs "
                               "at least 2 nodes along x and along y",
                               path.c_str(), axis.size(), name));
  const double d = (axis.back() - axis.front()) / static_cast<double>(axis.size() - 1);
  for (std::size_t k = 1; k < axis.size(); ++k)
    if (std::fabs(axis[k] - axis[k - 1] - d) > 1e-6 * d)
      throw InputError(strprintf("%s: the %s values are not evenly spaced (%s to %s m after %zu "
                                 "nodes of %s m); the model must be a regular grid",
                                 path.c_str(), name, num(axis[k - 1]).c_str(), num(axis[k]).c_str(),
                                 k - 1, num(d).c_str()));
  return d;
}

}  // namespace

MaterialGrid read_material_grid(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the gridded model; check the path (relative "
                                   "paths are taken from the scene's folder)");
  std::vector<Row> rows;
  std::string line;
  std::size_t lineno = 0;
  bool header_allowed = true;
  while (std::getline(in, line)) {
    ++lineno;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string w; fields >> w;) f.push_back(w);
    if (f.empty()) continue;
    double v[5];
    bool numbers = f.size() == 5;
    for (std::size_t k = 0; numbers && k < 5; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(f[k].c_str(), &end);
      numbers = *end == '\0';
    }
    if (!numbers) {
      if (header_allowed && f.size() == 5) {  // one header line such as "x,y,vp,vs,rho"
        header_allowed = false;
        continue;
      }
      throw InputError(strprintf("%s:%zu: expected five numbers: x (m), y (m), vp (m/s), vs (m/s), "
                                 "rho (kg/m^3)",
                                 path.c_str(), lineno));
    }
    header_allowed = false;
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]))
      throw InputError(strprintf("%s:%zu: x and y must be finite", path.c_str(), lineno));
    Material m;
    m.vp = v[2];
    m.vs = v[3];
    m.rho = v[4];
    validate_material(m, strprintf("%s:%zu", path.c_str(), lineno));
    rows.push_back({v[0], v[1], v[2], v[3], v[4], lineno});
  }
  if (rows.empty()) throw InputError(path + ": no model rows (x y vp vs rho) found");

  double span = 0.0;
  for (const Row& r : rows) span = std::max({span, std::fabs(r.x), std::fabs(r.y)});
  const double tol = 1e-9 * std::max(span, 1.0);
  std::vector<double> xs, ys;
  for (const Row& r : rows) {
    xs.push_back(r.x);
    ys.push_back(r.y);
  }
  const std::vector<double> ax = distinct(xs, tol), ay = distinct(ys, tol);
  MaterialGrid g;
  g.file = path;
  g.dx = uniform_spacing(ax, path, "x");
  g.dy = uniform_spacing(ay, path, "y");
  g.x0 = ax.front();
  g.y0 = ay.front();
  g.nx = static_cast<int>(ax.size());
  g.ny = static_cast<int>(ay.size());
  const std::size_t n = ax.size() * ay.size();
  if (static_cast<double>(n) > 1e8)
    throw InputError(strprintf("%s: a %d x %d grid is too large (more than 1e8 nodes)",
                               path.c_str(), g.nx, g.ny));
  if (rows.size() < n)  // before allocating the grid (which node is missing: below)
    if (static_cast<double>(n) > 4.0 * static_cast<double>(rows.size()) + 1e6)
      throw InputError(strprintf("%s: %zu rows span a %d x %d grid (x from %s m by %s m, y from %s "
                                 "m by %s m); give every node of a regular grid once",
                                 path.c_str(), rows.size(), g.nx, g.ny, num(g.x0).c_str(),
                                 num(g.dx).c_str(), num(g.y0).c_str(), num(g.dy).c_str()));
  g.vp.assign(n, NAN);
  g.vs.assign(n, NAN);
  g.rho.assign(n, NAN);
  std::vector<std::size_t> first_line(n, 0);
  for (const Row& r : rows) {
    const auto i = static_cast<std::size_t>(std::llround((r.x - g.x0) / g.dx));
    const auto j = static_cast<std::size_t>(std::llround((r.y - g.y0) / g.dy));
    const std::size_t k = i + ax.size() * j;
    if (first_line[k] != 0)
      throw InputError(strprintf("%s:%zu: node (%s, %s) m is given twice (first on line %zu)",
                                 path.c_str(), r.line, num(r.x).c_str(), num(r.y).c_str(),
                                 first_line[k]));
    first_line[k] = r.line;
    g.vp[k] = r.vp;
    g.vs[k] = r.vs;
    g.rho[k] = r.rho;
  }
  for (std::size_t k = 0; k < n; ++k)
    if (first_line[k] == 0)
      throw InputError(strprintf(
          "%s: node (%s, %s) m of the %d x %d grid (x from %s m by %s m, y from %s m by %s m) is "
          "missing; give every node of a regular grid once",
          path.c_str(), num(g.x0 + static_cast<double>(k % ax.size()) * g.dx).c_str(),
          num(g.y0 + static_cast<double>(k / ax.size()) * g.dy).c_str(), g.nx, g.ny,
          num(g.x0).c_str(), num(g.dx).c_str(), num(g.y0).c_str(), num(g.dy).c_str()));
  auto range = [](const std::vector<double>& v, double& lo, double& hi) {
    const auto mm = std::minmax_element(v.begin(), v.end());
    lo = *mm.first;
    hi = *mm.second;
  };
  range(g.vp, g.vp_min, g.vp_max);
  range(g.vs, g.vs_min, g.vs_max);
  range(g.rho, g.rho_min, g.rho_max);
  return g;
}

void MaterialGrid::interpolate(double x, double y, double& vp_out, double& vs_out,
                               double& rho_out) const {
  const double fx = (x - x0) / dx, fy = (y - y0) / dy;
  constexpr double kSlack = 1e-6;  // of a cell: points on the grid's edge count as inside
  if (!(fx >= -kSlack && fx <= nx - 1 + kSlack && fy >= -kSlack && fy <= ny - 1 + kSlack))
    throw InputError(strprintf(
        "%s: the gridded model covers x in [%s, %s] m and y in [%s, %s] m, but its material is "
        "needed at (%s, %s) m; extend the grid over the whole region it fills",
        file.c_str(), num(x0).c_str(), num(xmax()).c_str(), num(y0).c_str(), num(ymax()).c_str(),
        num(x).c_str(), num(y).c_str()));
  const int i = std::clamp(static_cast<int>(std::floor(fx)), 0, nx - 2);
  const int j = std::clamp(static_cast<int>(std::floor(fy)), 0, ny - 2);
  const double s = std::clamp(fx - i, 0.0, 1.0), t = std::clamp(fy - j, 0.0, 1.0);
  const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * static_cast<std::size_t>(j);
  const std::size_t up = static_cast<std::size_t>(nx);
  // Nested linear interpolation a + s (b - a): exact where the nodes agree (a constant grid
  // gives its value bitwise).
  auto bilinear = [&](const std::vector<double>& v) {
    const double lower = v[k] + s * (v[k + 1] - v[k]);
    const double upper = v[k + up] + s * (v[k + up + 1] - v[k + up]);
    return lower + t * (upper - lower);
  };
  vp_out = bilinear(vp);
  vs_out = bilinear(vs);
  rho_out = bilinear(rho);
}

Material Material::at(double x, double y) const {
  Material m;
  m.name = name;
  if (!grid) {
    m.vp = vp;
    m.vs = vs;
    m.rho = rho;
  } else {
    try {
      grid->interpolate(x, y, m.vp, m.vs, m.rho);
    } catch (const InputError& e) {
      throw InputError("material '" + name + "': " + e.what());
    }
  }
  return m;
}

std::string Material::describe() const {
  if (!grid)
    return strprintf("vp %s m/s, vs %s m/s, rho %s kg/m^3 (Poisson %.3f)", num(vp).c_str(),
                     num(vs).c_str(), num(rho).c_str(), poisson());
  const MaterialGrid& g = *grid;
  return strprintf("gridded from %s (%d x %d nodes, %s x %s m): vp %s-%s m/s, vs %s-%s m/s, rho "
                   "%s-%s kg/m^3",
                   g.file.c_str(), g.nx, g.ny, num(g.dx).c_str(), num(g.dy).c_str(),
                   num(g.vp_min).c_str(), num(g.vp_max).c_str(), num(g.vs_min).c_str(),
                   num(g.vs_max).c_str(), num(g.rho_min).c_str(), num(g.rho_max).c_str());
}

}  // namespace hpmseis::solver
