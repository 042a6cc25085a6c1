#include "solver/hpm/hpm_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"
#include "solver/hpm/neighbours.hpp"
#include "solver/hpm/surface_closure.hpp"

namespace hpmseis::solver {

namespace {

struct Sym2 {
  double xx = 0, xy = 0, yy = 0;
};

Sym2 inverse(const Sym2& a) {
  const double det = a.xx * a.yy - a.xy * a.xy;
  return {a.yy / det, -a.xy / det, a.xx / det};
}

double condition_number(const Sym2& a) { return condition_number_2x2(a.xx, a.xy, a.yy); }

void validate(const HpmParameters& p) {
  if (!(p.influence_radius > 1.0) || p.influence_radius > 4.0)
    throw InputError("[particles] influence_radius = " + num(p.influence_radius) +
                     " (in units of the spacing) must lie in (1, 4]; the paper uses 1.9");
  if (!(p.artificial_force_ratio >= 0.0) || !std::isfinite(p.artificial_force_ratio))
    throw InputError("[hpm] artificial_force = " + num(p.artificial_force_ratio) +
                     " must be >= 0 (a ratio E_hat/E; 0.5 is the paper's best value)");
  for (double r : p.artificial_force_per_material)
    if (!(r >= 0.0) || !std::isfinite(r))
      throw InputError("material artificial_force = " + num(r) + " must be >= 0 (a ratio E_hat/E)");
  if (!(p.artificial_force_factor > 0.0) || !std::isfinite(p.artificial_force_factor))
    throw InputError("[hpm] artificial_force_factor must be > 0 (default 2, the dimension)");
  if (!(p.max_condition_number > 1.0))
    throw InputError("[hpm] max_condition_number must be > 1");
  if (p.consistent_surface && (p.stabiliser != Stabiliser::dispersion_free || p.nonlinear))
    throw InputError("the consistent free surface needs hpm.stabiliser = \"dispersion_free\" "
                     "and small strain (hpm.nonlinear = false)");
  if (p.stabiliser == Stabiliser::dispersion_free && !p.artificial_force_per_material.empty())
    throw InputError("[[material]] artificial_force (E_hat of Kondo's artificial force) does not "
                     "apply with hpm.stabiliser = \"dispersion_free\"; remove it or use "
                     "hpm.stabiliser = \"kondo\"");
}

}  // namespace

HpmModel::HpmModel(const particles::ParticleSet& ps, const std::vector<Material>& materials,
                   const HpmParameters& params)
    : params_(params), spacing_(ps.spacing) {
  validate(params);
  ps.validate();
  if (!(spacing_ > 0.0)) throw InputError("particle set has no spacing");
  const std::size_t n = ps.size();
  const double h = spacing_;
  const double re = params.influence_radius * h;
  const NeighbourList nl = find_neighbours(ps.x, ps.y, re);

  ref_x = ps.x;
  ref_y = ps.y;
  inv_mass.resize(n);
  vol_lambda.resize(n);
  vol_mu.resize(n);
  art_coeff.resize(n);
  std::vector<Sym2> a_mat(n);
  std::vector<double> cond(n);

  const auto ni = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ii = 0; ii < ni; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    Sym2 a;
    for (std::int64_t q = nl.begin[i]; q < nl.begin[i + 1]; ++q) {
      const auto j = static_cast<std::size_t>(nl.index[static_cast<std::size_t>(q)]);
      const double rx = ps.x[j] - ps.x[i], ry = ps.y[j] - ps.y[i];
      const double w = weight(params.weight, std::hypot(rx, ry), re);
      a.xx += w * rx * rx;
      a.xy += w * rx * ry;
      a.yy += w * ry * ry;
    }
    a_mat[i] = a;
    cond[i] = nl.count(i) < 3 ? INFINITY : condition_number(a);
  }

  // Reject particles whose least-squares deformation gradient is undefined or unreliable.
  std::vector<std::size_t> bad;
  for (std::size_t i = 0; i < n; ++i)
    if (!(cond[i] <= params.max_condition_number)) bad.push_back(i);
  if (!bad.empty()) {
    std::string msg = strprintf(
        "%zu particle(s) have a singular or ill-conditioned moment matrix A_i "
        "(fewer than 3 neighbours within r_e = %s m, all neighbours on one line, or "
        "cond(A_i) > %s):",
        bad.size(), num(re).c_str(), num(params.max_condition_number).c_str());
    for (std::size_t k = 0; k < bad.size() && k < 5; ++k) {
      const std::size_t i = bad[k];
      msg += strprintf("\n  particle %zu at (%s, %s) m: %zu neighbour(s), cond(A) = %s", i,
                       num(ps.x[i]).c_str(), num(ps.y[i]).c_str(), nl.count(i),
                       num(cond[i]).c_str());
    }
    msg += "\nSuch particles sit at the tip of one-particle-wide features or are isolated; "
           "smooth or remove the feature, refine the spacing, or raise "
           "particles.influence_radius.";
    throw InputError(msg);
  }

  // Per-particle coefficients.
  max_condition_number = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto m = static_cast<std::size_t>(ps.material[i]);
    if (m >= materials.size())
      throw InputError(strprintf("particle %zu refers to material %zu, but only %zu exist", i, m,
                                 materials.size()));
    const Material mat = materials[m].at(ps.x[i], ps.y[i]);  // local values if gridded
    const double v = ps.volume[i];
    inv_mass[i] = 1.0 / (mat.rho * v);
    vol_lambda[i] = v * mat.lambda();
    vol_mu[i] = v * mat.mu();
    const double ratio = params.artificial_force_per_material.empty()
                             ? params.artificial_force_ratio
                             : params.artificial_force_per_material.at(m);
    const double e_hat = ratio * mat.young();
    artificial_force_enabled_ = artificial_force_enabled_ || e_hat > 0.0;
    art_coeff[i] = params.stabiliser == Stabiliser::kondo
                       ? params.artificial_force_factor * v * e_hat / (a_mat[i].xx + a_mat[i].yy)
                       : 0.0;
    max_condition_number = std::max(max_condition_number, cond[i]);
    if (!std::isfinite(inv_mass[i]) || !std::isfinite(vol_lambda[i]) ||
        !std::isfinite(vol_mu[i]) || !std::isfinite(art_coeff[i]) || !(inv_mass[i] > 0.0))
      throw InputError(strprintf(
          "particle %zu at (%s, %s) m: mass, moduli or artificial-force coefficient are not "
          "finite (material '%s', volume %s m^2); the material constants or hpm parameters are "
          "out of range",
          i, num(ps.x[i]).c_str(), num(ps.y[i]).c_str(), mat.name.c_str(), num(v).c_str()));
  }

  // The dispersion-free stabiliser's per-particle coefficients s_i k(lambda_i / mu_i).
  if (params.stabiliser == Stabiliser::dispersion_free) {
    artificial_force_enabled_ = true;
    PairStiffness k0, k1;
    dispersion_free_coefficients(params.weight, params.influence_radius, k0, k1);
    double tr_lattice = 0.0;  // tr(A) of the full 8-neighbour stencil
    for (int k = 0; k < LatticeStencil::kSize; ++k) {
      const double rx = LatticeStencil::dx[k] * h, ry = LatticeStencil::dy[k] * h;
      tr_lattice += weight(params.weight, std::hypot(rx, ry), re) * (rx * rx + ry * ry);
    }
    st_axis_l.resize(n);
    st_axis_t.resize(n);
    st_diag_l.resize(n);
    st_diag_t.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double mu_v = vol_mu[i], lam_v = vol_lambda[i];
      const double ratio = mu_v > 0.0 ? lam_v / mu_v : 0.0;  // lambda / mu
      const double s_i = mu_v / (h * h) * tr_lattice / (a_mat[i].xx + a_mat[i].yy);
      st_axis_l[i] = s_i * (k0.axis_l + ratio * k1.axis_l);
      st_axis_t[i] = s_i * (k0.axis_t + ratio * k1.axis_t);
      st_diag_l[i] = s_i * (k0.diag_l + ratio * k1.diag_l);
      st_diag_t[i] = s_i * (k0.diag_t + ratio * k1.diag_t);
    }
  }

  // The interior lattice stencil.
  {
    Sym2 a;
    for (int k = 0; k < LatticeStencil::kSize; ++k) {
      const double rx = LatticeStencil::dx[k] * h, ry = LatticeStencil::dy[k] * h;
      const double r = std::hypot(rx, ry);
      stencil.w[k] = r < re ? weight(params.weight, r, re) : 0.0;
      a.xx += stencil.w[k] * rx * rx;
      a.xy += stencil.w[k] * rx * ry;
      a.yy += stencil.w[k] * ry * ry;
    }
    const Sym2 ai = inverse(a);
    stencil.ainv_xx = ai.xx;
    stencil.ainv_xy = ai.xy;
    stencil.ainv_yy = ai.yy;
    for (int k = 0; k < LatticeStencil::kSize; ++k) {
      const double rx = LatticeStencil::dx[k] * h, ry = LatticeStencil::dy[k] * h;
      stencil.wrx[k] = stencil.w[k] * rx;
      stencil.wry[k] = stencil.w[k] * ry;
      stencil.wax[k] = stencil.w[k] * (ai.xx * rx + ai.xy * ry);
      stencil.way[k] = stencil.w[k] * (ai.xy * rx + ai.yy * ry);
    }
  }

  // Classify: a particle is regular when its neighbours are exactly the 8 lattice neighbours
  // (the stencil is only valid when r_e lies between sqrt(2) h and 2 h) at index offsets
  // -1, +1, down + {-1, 0, 1}, up + {-1, 0, 1}.
  const bool stencil_applies = re > std::sqrt(2.0) * h * (1 + 1e-9) && re < 2.0 * h * (1 - 1e-9);
  std::vector<std::int32_t> down(n, 0), up(n, 0);
  std::vector<char> is_regular(n, 0);
  if (stencil_applies) {
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < ni; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      if (nl.count(i) != LatticeStencil::kSize) continue;
      std::int64_t idx[LatticeStencil::kSize];
      bool ok = true;
      int found = 0;
      for (std::int64_t q = nl.begin[i]; q < nl.begin[i + 1] && ok; ++q) {
        const auto j = nl.index[static_cast<std::size_t>(q)];
        const double fx = (ps.x[static_cast<std::size_t>(j)] - ps.x[i]) / h;
        const double fy = (ps.y[static_cast<std::size_t>(j)] - ps.y[i]) / h;
        const double rx = std::round(fx), ry = std::round(fy);
        // 1e-6 h: lattice offsets survive the rounding of georeferenced coordinates (1e7 m)
        if (std::fabs(fx - rx) > 1e-6 || std::fabs(fy - ry) > 1e-6 || std::fabs(rx) > 1 ||
            std::fabs(ry) > 1) {
          ok = false;
          break;
        }
        const int k = static_cast<int>((ry + 1) * 3 + (rx + 1));  // 0..8, 4 = centre
        if (k < 0 || k > 8 || k == 4) { ok = false; break; }
        idx[k < 4 ? k : k - 1] = j;
        found |= 1 << (k < 4 ? k : k - 1);
      }
      if (!ok || found != 0xff) continue;
      const std::int64_t si = static_cast<std::int64_t>(i);
      const std::int64_t dn = idx[1] - si, upo = idx[6] - si;
      if (idx[0] != si + dn - 1 || idx[2] != si + dn + 1 || idx[3] != si - 1 ||
          idx[4] != si + 1 || idx[5] != si + upo - 1 || idx[7] != si + upo + 1)
        continue;
      is_regular[i] = 1;
      down[i] = static_cast<std::int32_t>(dn);
      up[i] = static_cast<std::int32_t>(upo);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (is_regular[i]) {
      const auto si = static_cast<std::int32_t>(i);
      if (!runs.empty() && runs.back().end == si && runs.back().down == down[i] &&
          runs.back().up == up[i])
        ++runs.back().end;
      else
        runs.push_back({si, si + 1, down[i], up[i]});
    } else {
      irregular.push_back(static_cast<std::int32_t>(i));
    }
  }

  // Explicit pairs of the irregular particles.
  const std::size_t ni_irr = irregular.size();
  pair_begin.assign(ni_irr + 1, 0);
  for (std::size_t p = 0; p < ni_irr; ++p)
    pair_begin[p + 1] = pair_begin[p] + static_cast<std::int64_t>(nl.count(
                                            static_cast<std::size_t>(irregular[p])));
  const auto n_pairs = static_cast<std::size_t>(pair_begin[ni_irr]);
  pair_j.resize(n_pairs);
  pair_wax.resize(n_pairs);
  pair_way.resize(n_pairs);
  pair_wrx.resize(n_pairs);
  pair_wry.resize(n_pairs);
  pair_w.resize(n_pairs);
  irr_ainv_xx.resize(ni_irr);
  irr_ainv_xy.resize(ni_irr);
  irr_ainv_yy.resize(ni_irr);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t pp = 0; pp < static_cast<std::ptrdiff_t>(ni_irr); ++pp) {
    const auto p = static_cast<std::size_t>(pp);
    const auto i = static_cast<std::size_t>(irregular[p]);
    const Sym2 ai = inverse(a_mat[i]);
    irr_ainv_xx[p] = ai.xx;
    irr_ainv_xy[p] = ai.xy;
    irr_ainv_yy[p] = ai.yy;
    std::size_t out = static_cast<std::size_t>(pair_begin[p]);
    for (std::int64_t q = nl.begin[i]; q < nl.begin[i + 1]; ++q, ++out) {
      const auto j = static_cast<std::size_t>(nl.index[static_cast<std::size_t>(q)]);
      const double rx = ps.x[j] - ps.x[i], ry = ps.y[j] - ps.y[i];
      const double w = weight(params.weight, std::hypot(rx, ry), re);
      pair_j[out] = static_cast<std::int32_t>(j);
      pair_w[out] = w;
      pair_wrx[out] = w * rx;
      pair_wry[out] = w * ry;
      pair_wax[out] = w * (ai.xx * rx + ai.xy * ry);
      pair_way[out] = w * (ai.xy * rx + ai.yy * ry);
    }
  }

  if (params.consistent_surface) {
    closure = std::make_shared<SurfaceClosure>(*this, ps);
    closure_owned.assign(n, 0);
    for (std::int32_t i : closure->owned()) {
      const auto k = static_cast<std::size_t>(i);
      if (is_regular[k])
        throw std::logic_error("surface closure: an owned particle is on the lattice stencil path");
      closure_owned[k] = 1;
      // Its stabiliser is the closure's: the kernel's pairs to and from it get P = 0.
      st_axis_l[k] = st_axis_t[k] = st_diag_l[k] = st_diag_t[k] = 0.0;
    }
    for (const auto& [i, dm] : closure->mass_changes()) {
      const auto k = static_cast<std::size_t>(i);
      inv_mass[k] = 1.0 / (1.0 / inv_mass[k] + dm);
    }
  }
  if (dispersion_free()) {
    pair_pxx.resize(n_pairs);
    pair_pxy.resize(n_pairs);
    pair_pyy.resize(n_pairs);
    pair_qxx.resize(n_pairs);
    pair_qxy.resize(n_pairs);
    pair_qyy.resize(n_pairs);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t pp = 0; pp < static_cast<std::ptrdiff_t>(ni_irr); ++pp) {
      const auto p = static_cast<std::size_t>(pp);
      const auto i = static_cast<std::size_t>(irregular[p]);
      for (auto q = static_cast<std::size_t>(pair_begin[p]);
           q < static_cast<std::size_t>(pair_begin[p + 1]); ++q) {
        const auto j = static_cast<std::size_t>(pair_j[q]);
        const double rx = ps.x[j] - ps.x[i], ry = ps.y[j] - ps.y[i];
        stabiliser_matrix(*this, i, rx, ry, pair_pxx[q], pair_pxy[q], pair_pyy[q]);
        stabiliser_matrix(*this, j, -rx, -ry, pair_qxx[q], pair_qxy[q], pair_qyy[q]);
      }
    }
  }

  min_neighbours = n ? nl.count(0) : 0;
  max_neighbours = 0;
  for (std::size_t i = 0; i < n; ++i) {
    min_neighbours = std::min(min_neighbours, nl.count(i));
    max_neighbours = std::max(max_neighbours, nl.count(i));
  }
  mean_neighbours = n ? static_cast<double>(nl.index.size()) / static_cast<double>(n) : 0.0;
}

void stabiliser_matrix(const HpmModel& m, std::size_t i, double rx, double ry, double& pxx,
                       double& pxy, double& pyy) {
  const double h = m.spacing();
  const double r2 = (rx * rx + ry * ry) / (h * h);
  const double t = std::clamp(r2 - 1.0, 0.0, 1.0);  // 0 on the axis shell, 1 on the diagonal
  const double kl = (1.0 - t) * m.st_axis_l[i] + t * m.st_diag_l[i];
  const double kt = (1.0 - t) * m.st_axis_t[i] + t * m.st_diag_t[i];
  const double len = std::sqrt(rx * rx + ry * ry);
  const double nx = rx / len, ny = ry / len;
  // kl n n^T + kt t t^T with t = (-ny, nx)
  pxx = kl * nx * nx + kt * ny * ny;
  pxy = (kl - kt) * nx * ny;
  pyy = kl * ny * ny + kt * nx * nx;
}

std::size_t HpmModel::memory_bytes() const {
  const std::size_t d = sizeof(double);
  return d * (ref_x.size() + ref_y.size() + inv_mass.size() + vol_lambda.size() +
              vol_mu.size() + art_coeff.size() + st_axis_l.size() + st_axis_t.size() +
              st_diag_l.size() + st_diag_t.size() + pair_pxx.size() + pair_pxy.size() +
              pair_pyy.size() + pair_qxx.size() + pair_qxy.size() + pair_qyy.size()) +
         sizeof(RegularRun) * runs.size() + sizeof(std::int32_t) * irregular.size() +
         d * 3 * irr_ainv_xx.size() + sizeof(std::int64_t) * pair_begin.size() +
         (sizeof(std::int32_t) + 5 * d) * pair_j.size();
}

}  // namespace hpmseis::solver
