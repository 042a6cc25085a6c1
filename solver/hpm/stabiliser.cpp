#include "solver/hpm/stabiliser.hpp"

#include <cmath>
#include <stdexcept>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::solver {

namespace {

constexpr int kUnknowns = 4;  // axis L, axis T, diagonal L, diagonal T
constexpr double kPi = 3.14159265358979323846;

struct Neighbour {
  double rx, ry, w, gx, gy;
  int shell;  // 0 axis, 1 diagonal
};

/// Solves the 4x4 system a x = b (Gaussian elimination with partial pivoting).
void solve4(double a[kUnknowns][kUnknowns], double b[kUnknowns], double x[kUnknowns]) {
  for (int c = 0; c < kUnknowns; ++c) {
    int p = c;
    for (int r = c + 1; r < kUnknowns; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[p][c])) p = r;
    for (int k = 0; k < kUnknowns; ++k) std::swap(a[c][k], a[p][k]);
    std::swap(b[c], b[p]);
    if (a[c][c] == 0.0) throw std::logic_error("dispersion-free stabiliser: singular system");
    for (int r = c + 1; r < kUnknowns; ++r) {
      const double f = a[r][c] / a[c][c];
      for (int k = c; k < kUnknowns; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int c = kUnknowns - 1; c >= 0; --c) {
    double s = b[c];
    for (int k = c + 1; k < kUnknowns; ++k) s -= a[c][k] * x[k];
    x[c] = s / a[c][c];
  }
}

}  // namespace

void dispersion_free_coefficients(WeightFunction weight, double re, PairStiffness& at_zero,
                                  PairStiffness& per_lambda) {
  if (!(re > std::sqrt(2.0) * (1 + 1e-9) && re < 2.0 * (1 - 1e-9)))
    throw InputError("hpm.stabiliser = \"dispersion_free\" needs particles.influence_radius "
                     "between sqrt(2) and 2 (the 8-neighbour stencil; now " + num(re) +
                     "); use 1.9 (the default) or hpm.stabiliser = \"kondo\"");
  // The lattice stencil in units of h: A = alpha I, g_j = w_j r_j / alpha.
  Neighbour nb[8];
  int n = 0;
  double alpha = 0.0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const double r = std::hypot(double(dx), double(dy));
      nb[n] = {double(dx), double(dy), hpmseis::weight(weight, r, re), 0.0, 0.0,
               dx != 0 && dy != 0 ? 1 : 0};
      alpha += nb[n].w * nb[n].rx * nb[n].rx;
      ++n;
    }
  for (Neighbour& q : nb) {
    q.gx = q.w * q.rx / alpha;
    q.gy = q.w * q.ry / alpha;
  }

  // Rows: P and S polarisation at directions 0 .. pi/4. Each row: the stabiliser's quartic
  // coefficient per unknown, and the elastic one split into its lambda and mu parts.
  constexpr int kDirections = 5;
  constexpr int kRows = 2 * kDirections;
  double e_st[kRows][kUnknowns] = {}, e_lam[kRows] = {}, e_mu[kRows] = {};
  for (int d = 0; d < kDirections; ++d) {
    const double th = kPi / 4.0 * d / (kDirections - 1);
    const double kx = std::cos(th), ky = std::sin(th);
    double sx = 0.0, sy = 0.0;  // S = sum_j (k.r_j)^3 g_j
    for (const Neighbour& q : nb) {
      const double kr = kx * q.rx + ky * q.ry;
      sx += kr * kr * kr * q.gx;
      sy += kr * kr * kr * q.gy;
    }
    const double kv[2] = {kx, ky}, sv[2] = {sx, sy};
    for (int pol = 0; pol < 2; ++pol) {
      const double a[2] = {pol == 0 ? kx : -ky, pol == 0 ? ky : kx};
      const int row = 2 * d + pol;
      // -(1/6) a_a D_ac,bd a_b (k_c S_d + S_c k_d), D = lambda d_ac d_bd + mu (d_ab d_cd + d_ad d_cb)
      double lam = 0.0, mu = 0.0;
      for (int ai = 0; ai < 2; ++ai)
        for (int c = 0; c < 2; ++c)
          for (int b = 0; b < 2; ++b)
            for (int dd = 0; dd < 2; ++dd) {
              const double t = a[ai] * a[b] * (kv[c] * sv[dd] + sv[c] * kv[dd]);
              lam += (ai == c && b == dd) ? t : 0.0;
              mu += ((ai == b && c == dd) ? t : 0.0) + ((ai == dd && c == b) ? t : 0.0);
            }
      e_lam[row] = -lam / 6.0;
      e_mu[row] = -mu / 6.0;
      for (const Neighbour& q : nb) {
        const double kr = kx * q.rx + ky * q.ry;
        const double len = std::hypot(q.rx, q.ry);
        const double nx = q.rx / len, ny = q.ry / len;
        const double an = a[0] * nx + a[1] * ny, at = -a[0] * ny + a[1] * nx;
        const double f = 0.25 * q.w * kr * kr * kr * kr;
        e_st[row][2 * q.shell] += f * an * an;
        e_st[row][2 * q.shell + 1] += f * at * at;
      }
    }
  }
  // Least squares e_st k = -e_elastic, for the mu part (k0) and the lambda part (k1).
  auto fit = [&](const double* rhs, PairStiffness& out) {
    double a[kUnknowns][kUnknowns] = {}, b[kUnknowns] = {}, x[kUnknowns];
    for (int r = 0; r < kRows; ++r)
      for (int i = 0; i < kUnknowns; ++i) {
        b[i] -= e_st[r][i] * rhs[r];
        for (int j = 0; j < kUnknowns; ++j) a[i][j] += e_st[r][i] * e_st[r][j];
      }
    solve4(a, b, x);
    double res = 0.0, scale = 0.0;
    for (int r = 0; r < kRows; ++r) {
      double s = rhs[r];
      for (int i = 0; i < kUnknowns; ++i) s += e_st[r][i] * x[i];
      res = std::fmax(res, std::fabs(s));
      scale = std::fmax(scale, std::fabs(rhs[r]));
    }
    if (res > 1e-10 * scale)
      throw std::logic_error("dispersion-free stabiliser: the dispersion conditions have no "
                             "exact solution (residual " + num(res / scale) + ")");
    out = {x[0], x[1], x[2], x[3]};
  };
  fit(e_mu, at_zero);
  fit(e_lam, per_lambda);
}

PairStiffness dispersion_free_coefficients(WeightFunction weight, double re,
                                           double lambda_over_mu) {
  PairStiffness k0, k1;
  dispersion_free_coefficients(weight, re, k0, k1);
  return {k0.axis_l + lambda_over_mu * k1.axis_l, k0.axis_t + lambda_over_mu * k1.axis_t,
          k0.diag_l + lambda_over_mu * k1.diag_l, k0.diag_t + lambda_over_mu * k1.diag_t};
}

}  // namespace hpmseis::solver
