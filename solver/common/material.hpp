#pragma once
// Isotropic elastic material, plane strain: vp^2 = (lambda + 2 mu)/rho, vs^2 = mu/rho.
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace hpmseis::solver {

struct MaterialGrid;

struct Material {
  Material() = default;
  Material(std::string name_, double vp_, double vs_, double rho_)
      : name(std::move(name_)), vp(vp_), vs(vs_), rho(rho_) {}

  std::string name;
  double vp = 0.0;   ///< P-wave speed (m/s); gridded: the largest over the grid
  double vs = 0.0;   ///< S-wave speed (m/s); gridded: the smallest over the grid
  double rho = 0.0;  ///< density (kg/m^3); gridded: the largest over the grid
  /// Set for a gridded material: vp, vs, rho vary over the grid, and the fields above are the
  /// bounds that set dt (vp) and the resolution check (vs). at() gives the local values.
  std::shared_ptr<const MaterialGrid> grid;

  /// The material at (x, y) m: itself, or the grid's bilinear interpolation (throws
  /// InputError when (x, y) lies outside the grid).
  Material at(double x, double y) const;
  /// "vp 4000 m/s, vs 2310 m/s, rho 2700 kg/m^3 (Poisson 0.250)" or, gridded, the file, its
  /// nodes and the ranges of vp, vs and rho.
  std::string describe() const;

  double mu() const { return rho * vs * vs; }                    ///< shear modulus (Pa)
  double lambda() const { return rho * (vp * vp - 2.0 * vs * vs); }  ///< Lame lambda (Pa)
  /// Young's modulus E = mu (3 lambda + 2 mu) / (lambda + mu) (Pa).
  double young() const { return mu() * (3.0 * lambda() + 2.0 * mu()) / (lambda() + mu()); }
  /// Poisson's ratio nu = lambda / (2 (lambda + mu)).
  double poisson() const { return lambda() / (2.0 * (lambda() + mu())); }
};

/// A regular grid of vp, vs, rho (rows "x y vp vs rho" of a model file), bilinearly
/// interpolated: nx x ny nodes at x0 + i dx, y0 + j dy, index i + nx j.
struct MaterialGrid {
  std::string file;
  double x0 = 0.0, y0 = 0.0, dx = 0.0, dy = 0.0;  ///< m
  int nx = 0, ny = 0;
  std::vector<double> vp, vs, rho;
  double vp_min = 0.0, vp_max = 0.0, vs_min = 0.0, vs_max = 0.0, rho_min = 0.0, rho_max = 0.0;
  double xmax() const { return x0 + (nx - 1) * dx; }
  double ymax() const { return y0 + (ny - 1) * dy; }
  /// Bilinear vp, vs, rho at (x, y); InputError (naming the file and the grid's extent) when
  /// (x, y) lies outside it by more than 1e-6 of a cell.
  void interpolate(double x, double y, double& vp_out, double& vs_out, double& rho_out) const;
};

/// Reads a gridded model: whitespace- or comma-separated rows "x y vp vs rho" (m, m, m/s, m/s,
/// kg/m^3), '#' comments, in any order, which must fill a regular grid of at least 2 x 2 nodes
/// exactly once each. Every row is checked as a material (file:line in the message).
MaterialGrid read_material_grid(const std::string& path);

/// Throws InputError (naming `where`, e.g. "[[material]] 1 'rock'") unless the material is
/// physical: vp > 0, rho > 0, 0 <= vs < vp, and a positive bulk modulus (vs < 0.866 vp).
void validate_material(const Material& m, const std::string& where);

}  // namespace hpmseis::solver
