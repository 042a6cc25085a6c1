#include "solver/hpm/surface_closure.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/reduce.hpp"
#include "particlizer/particle_set.hpp"
#include "solver/hpm/hpm_model.hpp"
#include "solver/hpm/stabiliser.hpp"

namespace hpmseis::solver {

namespace {

// ---------------------------------------------------------------------------------------------
// The interior operator's O(h^2) energy density on the 3-jet of a smooth field at a point:
// first derivatives F (4), second S (6), third T (8), z = (F, S, T), 18 numbers.
constexpr int kF = 4, kS = 6, kT = 8, kJet = kF + kS + kT;
int f_index(int a, int b) { return 2 * a + b; }                      // du_a / dx_b
int s_index(int a, int ny) { return kF + 3 * a + ny; }               // ny = number of y's (0..2)
int t_index(int a, int ny) { return kF + kS + 4 * a + ny; }          // ny = 0..3

struct LatticeNeighbour {
  double rx, ry, w, gx, gy, kl, kt;
};

/// D_ab,cd = lambda d_ab d_cd + mu (d_ac d_bd + d_ad d_bc): sigma_ab = D_ab,cd H_cd.
double elastic(int a, int b, int c, int d, double lam, double mu) {
  return lam * (a == b && c == d) + mu * ((a == c && b == d) + (a == d && b == c));
}

/// Energy density of the lattice operator (spacing h, unit volume h^2) for the polynomial field
/// with jet z at the particle: W(H) + 1/(2 h^2) sum_j w_j R_j^T P_j R_j.
double lattice_density(const LatticeNeighbour* nb, int n, const double* z, double h, double lam,
                       double mu) {
  auto u = [&](double x, double y, double out[2]) {
    const double p[2] = {x, y};
    for (int a = 0; a < 2; ++a) {
      double v = 0.0;
      for (int b = 0; b < 2; ++b) v += z[f_index(a, b)] * p[b];
      v += 0.5 * (z[s_index(a, 0)] * x * x + 2.0 * z[s_index(a, 1)] * x * y +
                  z[s_index(a, 2)] * y * y);
      v += (z[t_index(a, 0)] * x * x * x + 3.0 * z[t_index(a, 1)] * x * x * y +
            3.0 * z[t_index(a, 2)] * x * y * y + z[t_index(a, 3)] * y * y * y) / 6.0;
      out[a] = v;
    }
  };
  double hm[2][2] = {};
  double du[8][2];
  for (int j = 0; j < n; ++j) {
    u(h * nb[j].rx, h * nb[j].ry, du[j]);
    for (int a = 0; a < 2; ++a) {
      hm[a][0] += du[j][a] * nb[j].gx / h;
      hm[a][1] += du[j][a] * nb[j].gy / h;
    }
  }
  double e = 0.0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c)
        for (int d = 0; d < 2; ++d) e += 0.5 * hm[a][b] * elastic(a, b, c, d, lam, mu) * hm[c][d];
  for (int j = 0; j < n; ++j) {
    double r[2];
    for (int a = 0; a < 2; ++a)
      r[a] = du[j][a] - h * (hm[a][0] * nb[j].rx + hm[a][1] * nb[j].ry);
    const double len = std::hypot(nb[j].rx, nb[j].ry);
    const double nx = nb[j].rx / len, ny = nb[j].ry / len;
    const double rn = r[0] * nx + r[1] * ny, rt = r[1] * nx - r[0] * ny;
    e += 0.5 * nb[j].w * (nb[j].kl * rn * rn + nb[j].kt * rt * rt) / (h * h);
  }
  return e;
}

/// The flux M (J_c = F^T M_c S) with div J = Q for one (lambda, mu) and stabiliser (kL, kT).
SurfaceFlux flux_of(WeightFunction weight, double re, const PairStiffness& k, double lam,
                    double mu) {
  LatticeNeighbour nb[8];
  int n = 0;
  double alpha = 0.0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const bool diag = dx != 0 && dy != 0;
      const double r = std::hypot(double(dx), double(dy));
      nb[n] = {double(dx), double(dy), hpmseis::weight(weight, r, re), 0, 0,
               diag ? k.diag_l : k.axis_l, diag ? k.diag_t : k.axis_t};
      alpha += nb[n].w * dx * dx;
      ++n;
    }
  for (auto& q : nb) {
    q.gx = q.w * q.rx / alpha;
    q.gy = q.w * q.ry / alpha;
  }
  // Q(z) = (16 (e(1) - e0) - (e(2) - e0)) / 12 (the density is e0 + h^2 Q + h^4 R for cubics).
  auto quad = [&](const double* z) {
    double e0 = 0.0;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int c = 0; c < 2; ++c)
          for (int d = 0; d < 2; ++d)
            e0 += 0.5 * z[f_index(a, b)] * elastic(a, b, c, d, lam, mu) * z[f_index(c, d)];
    const double e1 = lattice_density(nb, n, z, 1.0, lam, mu);
    const double e2 = lattice_density(nb, n, z, 2.0, lam, mu);
    return (16.0 * (e1 - e0) - (e2 - e0)) / 12.0;
  };
  Eigen::Matrix<double, kJet, kJet> qm;
  double z[kJet];
  for (int p = 0; p < kJet; ++p)
    for (int q = p; q < kJet; ++q) {
      std::fill(z, z + kJet, 0.0);
      z[p] = 1.0;
      const double qp = quad(z);
      if (p == q) {
        qm(p, p) = qp;
        continue;
      }
      z[q] = 1.0;
      const double pq = quad(z);
      z[p] = 0.0;
      const double qq = quad(z);
      qm(p, q) = qm(q, p) = 0.5 * (pq - qp - qq);
    }
  // div J for unknowns M_c[p][q] (c = x, y; p in F, q in S): the symmetric coefficient matrix.
  constexpr int kUnknowns = 2 * kF * kS;
  std::vector<std::pair<int, int>> entries;  // (u <= v) equations: blocks (S,S) and (F,T)
  for (int u = kF; u < kF + kS; ++u)
    for (int v = u; v < kF + kS; ++v) entries.emplace_back(u, v);
  for (int u = 0; u < kF; ++u)
    for (int v = kF + kS; v < kJet; ++v) entries.emplace_back(u, v);
  std::map<std::pair<int, int>, int> row_of;
  for (std::size_t r = 0; r < entries.size(); ++r) row_of[entries[r]] = static_cast<int>(r);
  // J sees the first derivatives through the strain only (equal coefficients of du_x/dy and
  // du_y/dx): a rigid rotation then carries no flux, so the closure adds no force to it.
  constexpr int kRotationRows = 2 * kS;
  const auto n_eq = static_cast<Eigen::Index>(entries.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n_eq + kRotationRows, kUnknowns);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n_eq + kRotationRows);
  for (int c = 0; c < 2; ++c)
    for (int q = 0; q < kS; ++q) {
      a(n_eq + c * kS + q, (c * kF + f_index(0, 1)) * kS + q) = 1.0;
      a(n_eq + c * kS + q, (c * kF + f_index(1, 0)) * kS + q) = -1.0;
    }
  for (std::size_t r = 0; r < entries.size(); ++r) {
    const auto [u, v] = entries[r];
    rhs(static_cast<Eigen::Index>(r)) = u == v ? qm(u, v) : 2.0 * qm(u, v);  // coefficient of z_u z_v
  }
  auto add = [&](int u, int v, int unknown, double coeff) {
    const auto key = std::make_pair(std::min(u, v), std::max(u, v));
    a(row_of.at(key), unknown) += coeff;
  };
  for (int c = 0; c < 2; ++c)
    for (int fa = 0; fa < 2; ++fa)
      for (int fb = 0; fb < 2; ++fb)
        for (int sa = 0; sa < 2; ++sa)
          for (int sny = 0; sny < 3; ++sny) {
            const int p = f_index(fa, fb), q = s_index(sa, sny) - kF;
            const int unknown = (c * kF + p) * kS + q;
            // d_c F_(fa, fb) = S_(fa, {fb, c})
            add(s_index(fa, (fb == 1) + (c == 1)), s_index(sa, sny), unknown, 1.0);
            // d_c S_(sa, .) = T_(sa, . + c)
            add(f_index(fa, fb), t_index(sa, sny + (c == 1)), unknown, 1.0);
          }
  const Eigen::VectorXd m = a.completeOrthogonalDecomposition().solve(rhs);
  const double res = (a * m - rhs).cwiseAbs().maxCoeff();
  double scale = rhs.cwiseAbs().maxCoeff();
  // The other blocks of Q must vanish (Q holds only first x third and second x second terms).
  double other = 0.0;
  for (int u = 0; u < kJet; ++u)
    for (int v = u; v < kJet; ++v) {
      const bool ss = u >= kF && u < kF + kS && v >= kF && v < kF + kS;
      const bool ft = u < kF && v >= kF + kS;
      if (!ss && !ft) other = std::max(other, std::fabs(qm(u, v)));
    }
  scale = std::max(scale, 1e-300);
  if (res > 1e-9 * scale || other > 1e-9 * scale)
    throw std::logic_error("surface closure: the interior energy density is not a divergence "
                           "(residual " + num(res / scale) + ", other terms " +
                           num(other / scale) + ")");
  SurfaceFlux out;
  for (int p = 0; p < kF; ++p)
    for (int q = 0; q < kS; ++q) {
      out.x[p][q] = m((0 * kF + p) * kS + q);
      out.y[p][q] = m((1 * kF + p) * kS + q);
    }
  return out;
}

/// Phi_c = sigma : d_c grad u, the elastic part of the midpoint rule's boundary term, as
/// bilinear forms (first x second); the kinetic part is a change of the top particles' masses.
void phi_matrices(double lam, double mu, double px[4][6], double py[4][6]) {
  for (int c = 0; c < 2; ++c) {
    double (*m)[6] = c == 0 ? px : py;
    for (int p = 0; p < 4; ++p)
      for (int q = 0; q < 6; ++q) m[p][q] = 0.0;
    // sigma_ab d_c H_ab = D_ab,de F_de S_(a, {b, c})
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int d = 0; d < 2; ++d)
          for (int e = 0; e < 2; ++e)
            m[f_index(d, e)][s_index(a, (b == 1) + (c == 1)) - kF] += elastic(a, b, d, e, lam, mu);
  }
}

// ---------------------------------------------------------------------------------------------
// Linear maps of the real displacements, sparse over particles.

/// H_i = sum_k u_k (x) g_k: per particle k the coefficient (gx, gy) of u_k in d/dx, d/dy.
struct GradientMap {
  std::vector<std::pair<std::int32_t, std::array<double, 2>>> terms;
  void add(std::int32_t k, double gx, double gy) {
    for (auto& t : terms)
      if (t.first == k) {
        t.second[0] += gx;
        t.second[1] += gy;
        return;
      }
    terms.push_back({k, {gx, gy}});
  }
};

/// A scalar coefficient per particle (the residual R_ij = sum_k c_k u_k, both components alike).
struct ScalarMap {
  std::vector<std::pair<std::int32_t, double>> terms;
  void add(std::int32_t k, double c) {
    for (auto& t : terms)
      if (t.first == k) {
        t.second += c;
        return;
      }
    terms.push_back({k, c});
  }
};

/// Second derivatives u_a,bc = sum_k c_k,bc u_k,a: per particle (xx, xy, yy).
struct HessianMap {
  std::vector<std::pair<std::int32_t, std::array<double, 3>>> terms;
  void add(std::int32_t k, double xx, double xy, double yy) {
    for (auto& t : terms)
      if (t.first == k) {
        t.second[0] += xx;
        t.second[1] += xy;
        t.second[2] += yy;
        return;
      }
    terms.push_back({k, {xx, xy, yy}});
  }
};

struct Block {
  double xx = 0, xy = 0, yx = 0, yy = 0;
};

constexpr int kGhostSources = 4;
struct Ghost {
  double x, y;
  std::int32_t src[kGhostSources];
  double wt[kGhostSources];  // u_g = sum wt u_src along the column
};

/// Solves a x = b for the small dense system (partial pivoting).
void solve_small(double a[kGhostSources][kGhostSources], double b[kGhostSources],
                 double x[kGhostSources]) {
  constexpr int n = kGhostSources;
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[p][c])) p = r;
    for (int k = 0; k < n; ++k) std::swap(a[c][k], a[p][k]);
    std::swap(b[c], b[p]);
    if (a[c][c] == 0.0) throw std::logic_error("surface closure: singular ghost extrapolation");
    for (int r = c + 1; r < n; ++r) {
      const double f = a[r][c] / a[c][c];
      for (int k = c; k < n; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int c = n - 1; c >= 0; --c) {
    double v = b[c];
    for (int k = c + 1; k < n; ++k) v -= a[c][k] * x[k];
    x[c] = v / a[c][c];
  }
}

}  // namespace

void interior_energy_flux(const HpmModel& model, SurfaceFlux& per_mu, SurfaceFlux& per_lambda) {
  const HpmParameters& p = model.parameters();
  if (p.stabiliser != Stabiliser::dispersion_free)
    throw std::logic_error("surface closure: needs the dispersion-free stabiliser");
  PairStiffness k0, k1;
  dispersion_free_coefficients(p.weight, p.influence_radius, k0, k1);
  per_mu = flux_of(p.weight, p.influence_radius, k0, 0.0, 1.0);
  per_lambda = flux_of(p.weight, p.influence_radius, k1, 1.0, 0.0);
}

SurfaceClosure::SurfaceClosure(const HpmModel& m, const particles::ParticleSet& ps) {
  const HpmParameters& par = m.parameters();
  const std::size_t n = m.size();
  const double h = m.spacing(), re = par.influence_radius * h;
  SurfaceFlux j_mu, j_lam;
  interior_energy_flux(m, j_mu, j_lam);
  PairStiffness k0, k1;
  dispersion_free_coefficients(par.weight, par.influence_radius, k0, k1);
  double tr_lattice = 0.0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (dx || dy) {
        const double r = std::hypot(double(dx), double(dy)) * h;
        tr_lattice += hpmseis::weight(par.weight, r, re) * r * r;
      }

  // Columns of the lattice: particles sharing x (to 1e-6 h), top first.
  std::unordered_map<long long, std::vector<std::int32_t>> columns;
  const double x_ref = n ? ps.x[0] : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double c = (ps.x[i] - x_ref) / h;
    const double rc = std::round(c);
    if (std::fabs(c - rc) > 1e-6) continue;  // not on a lattice column (conforming particles)
    columns[static_cast<long long>(rc)].push_back(static_cast<std::int32_t>(i));
  }
  std::vector<Ghost> ghosts;
  std::vector<long long> keys, closure_keys;
  for (const auto& kv : columns) keys.push_back(kv.first);
  std::sort(keys.begin(), keys.end());  // deterministic order
  for (auto& kv : columns)
    std::sort(kv.second.begin(), kv.second.end(), [&](std::int32_t a, std::int32_t b) {
      return ps.y[static_cast<std::size_t>(a)] > ps.y[static_cast<std::size_t>(b)];
    });
  // The surface above a column's top: h/2 above it (the staircase's cell top, the fitted
  // surface's construction), its slope from the neighbouring columns' tops (central where
  // both are free tops, else one-sided; 0 for a column alone).
  auto free_top = [&](long long key) -> const std::int32_t* {
    const auto it = columns.find(key);
    if (it == columns.end()) return nullptr;
    const auto t = static_cast<std::size_t>(it->second.front());
    return (ps.flags[t] & particles::kFreeSurface) ? &it->second.front() : nullptr;
  };
  std::unordered_map<long long, double> slope_of;
  for (long long key : keys) {
    const std::int32_t* t = free_top(key);
    if (!t) continue;
    const std::int32_t* l = free_top(key - 1);
    const std::int32_t* r = free_top(key + 1);
    const double yt = ps.y[static_cast<std::size_t>(*t)];
    double sl = 0.0;
    if (l && r)
      sl = (ps.y[static_cast<std::size_t>(*r)] - ps.y[static_cast<std::size_t>(*l)]) / (2.0 * h);
    else if (r)
      sl = (ps.y[static_cast<std::size_t>(*r)] - yt) / h;
    else if (l)
      sl = (yt - ps.y[static_cast<std::size_t>(*l)]) / h;
    slope_of[key] = sl;
  }
  for (long long key : keys) {
    const std::vector<std::int32_t>& col = columns[key];
    if (col.size() < static_cast<std::size_t>(kGhostSources)) continue;
    const auto t = static_cast<std::size_t>(col[0]);
    // A free top sloping at most 45 degrees, two free-top columns on either side whose tops
    // lie within 1.1 h (next) and 2.2 h (second next) of this one: a smooth surface over the
    // lattice. Elsewhere the column keeps the natural surface: at a corner with a free side
    // ghosts would make the stiffest mode of the model; on steeper or stepped tops the
    // kinetic term's mass changes grow with 1 + s^2 and the differences across the columns
    // see a cliff, and the closure stiffens the model (measured: a 60-degree staircase lowers
    // the stable dt to 0.33 Courant) or loses positivity.
    const auto sl = slope_of.find(key);
    if (sl == slope_of.end() || !(std::fabs(sl->second) <= 1.0 + 1e-9)) continue;
    bool smooth = true;
    for (int d : {-2, -1, 1, 2}) {
      const std::int32_t* top = free_top(key + d);
      if (!top || !(std::fabs(ps.y[static_cast<std::size_t>(*top)] - ps.y[t]) <=
                    (1.1 * std::abs(d)) * h + 1e-9 * h))
        smooth = false;
    }
    if (!smooth) continue;
    double ys[kGhostSources];
    bool contiguous = true;
    for (int a = 0; a < kGhostSources; ++a) {
      ys[a] = ps.y[static_cast<std::size_t>(col[static_cast<std::size_t>(a)])];
      if (a > 0 && !(ys[a - 1] - ys[a] > 0.5 * h && ys[a - 1] - ys[a] < 1.5 * h)) contiguous = false;
    }
    if (!contiguous) continue;  // not a contiguous column below the top (a thin peak)
    const double y0 = ys[0];
    ++n_columns_;
    closure_keys.push_back(key);
    for (int g = 1; g <= 3; ++g) {
      Ghost gh;
      gh.x = ps.x[t];
      gh.y = y0 + g * h;
      // Exact for quadratics in y and for the column's odd-even mode (-1)^k, which the
      // lattice's central differences do not see: the ghosts then add no stiffness to it
      // (a quadratic extrapolation alone would, and lower the stable dt by a third).
      double a4[kGhostSources][kGhostSources], b4[kGhostSources];
      for (int r = 0; r < kGhostSources; ++r) {
        for (int c = 0; c < kGhostSources; ++c) {
          const double yc = (ys[c] - y0) / h;
          a4[r][c] = r == 0 ? 1.0 : r == 1 ? yc : r == 2 ? yc * yc : (c % 2 == 0 ? 1.0 : -1.0);
        }
        const double yg = (gh.y - y0) / h;
        b4[r] = r == 0 ? 1.0 : r == 1 ? yg : r == 2 ? yg * yg : (g % 2 == 0 ? 1.0 : -1.0);
      }
      solve_small(a4, b4, gh.wt);
      for (int a = 0; a < kGhostSources; ++a) gh.src[a] = col[static_cast<std::size_t>(a)];
      ghosts.push_back(gh);
    }
  }

  // Ghosts within r_e of each real particle (a hash grid of the ghosts, cell r_e).
  std::unordered_map<long long, std::vector<std::int32_t>> grid;
  auto cell_key = [&](double x, double y) {
    const long long cx = static_cast<long long>(std::floor(x / re));
    const long long cy = static_cast<long long>(std::floor(y / re));
    return cx * 1000003LL + cy;
  };
  for (std::size_t g = 0; g < ghosts.size(); ++g)
    grid[cell_key(ghosts[g].x, ghosts[g].y)].push_back(static_cast<std::int32_t>(g));
  std::vector<std::vector<std::int32_t>> ghost_nb(n);
  const double re2 = re * re * (1.0 - 1e-9);
  for (std::size_t i = 0; i < n; ++i) {
    const long long cx = static_cast<long long>(std::floor(ps.x[i] / re));
    const long long cy = static_cast<long long>(std::floor(ps.y[i] / re));
    for (long long a = -1; a <= 1; ++a)
      for (long long b = -1; b <= 1; ++b) {
        const auto it = grid.find((cx + a) * 1000003LL + (cy + b));
        if (it == grid.end()) continue;
        for (std::int32_t g : it->second) {
          const double rx = ghosts[static_cast<std::size_t>(g)].x - ps.x[i];
          const double ry = ghosts[static_cast<std::size_t>(g)].y - ps.y[i];
          if (rx * rx + ry * ry < re2) ghost_nb[i].push_back(g);
        }
      }
    std::sort(ghost_nb[i].begin(), ghost_nb[i].end());
  }
  std::vector<char> used_ghost(ghosts.size(), 0);
  for (std::size_t i = 0; i < n; ++i)
    if (!ghost_nb[i].empty()) {
      owned_.push_back(static_cast<std::int32_t>(i));
      for (std::int32_t g : ghost_nb[i]) used_ghost[static_cast<std::size_t>(g)] = 1;
    }
  for (char u : used_ghost) n_ghosts_ += u ? 1 : 0;
  std::vector<char> is_owned(n, 0);
  for (std::int32_t i : owned_) is_owned[static_cast<std::size_t>(i)] = 1;

  // The neighbours of particle i with their offsets and weights, then its ghosts.
  struct Nb {
    double rx, ry, w;
    std::int32_t j;  // real particle, or -1 - ghost
  };
  auto neighbours_with_ghosts = [&](std::size_t i) {
    std::vector<Nb> nbs;
    m.for_each_neighbour(i, [&](std::size_t j, double, double, double wrx, double wry, double w) {
      nbs.push_back({wrx / w, wry / w, w, static_cast<std::int32_t>(j)});
    });
    for (std::int32_t gi : ghost_nb[i]) {
      const Ghost& gh = ghosts[static_cast<std::size_t>(gi)];
      const double rx = gh.x - ps.x[i], ry = gh.y - ps.y[i];
      nbs.push_back({rx, ry, hpmseis::weight(par.weight, std::hypot(rx, ry), re), -1 - gi});
    }
    return nbs;
  };
  // Gradient maps: owned particles with their ghosts, every other particle from the model.
  std::unordered_map<std::int32_t, GradientMap> gmap;
  auto gradient_map = [&](std::size_t i) -> const GradientMap& {
    const auto key = static_cast<std::int32_t>(i);
    auto it = gmap.find(key);
    if (it != gmap.end()) return it->second;
    GradientMap g;
    if (!is_owned[i]) {
      double sx = 0.0, sy = 0.0;
      m.for_each_neighbour(i, [&](std::size_t j, double wax, double way, double, double, double) {
        g.add(static_cast<std::int32_t>(j), wax, way);
        sx += wax;
        sy += way;
      });
      g.add(key, -sx, -sy);
    } else {
      // A_i over the real neighbours and the ghosts, then g_ij = w A^-1 r.
      const std::vector<Nb> nbs = neighbours_with_ghosts(i);
      double axx = 0, axy = 0, ayy = 0;
      for (const Nb& q : nbs) {
        axx += q.w * q.rx * q.rx;
        axy += q.w * q.rx * q.ry;
        ayy += q.w * q.ry * q.ry;
      }
      const double det = axx * ayy - axy * axy;
      const double ixx = ayy / det, ixy = -axy / det, iyy = axx / det;
      double sx = 0.0, sy = 0.0;
      for (const Nb& q : nbs) {
        const double gx = q.w * (ixx * q.rx + ixy * q.ry), gy = q.w * (ixy * q.rx + iyy * q.ry);
        sx += gx;
        sy += gy;
        if (q.j >= 0) {
          g.add(q.j, gx, gy);
        } else {
          const Ghost& gh = ghosts[static_cast<std::size_t>(-1 - q.j)];
          for (int a = 0; a < kGhostSources; ++a) g.add(gh.src[a], gh.wt[a] * gx, gh.wt[a] * gy);
        }
      }
      g.add(key, -sx, -sy);
    }
    return gmap.emplace(key, std::move(g)).first->second;
  };

  std::map<std::pair<std::int32_t, std::int32_t>, Block> kmat;
  auto add_block = [&](std::int32_t k, std::int32_t l, const Block& b) {
    Block& t = kmat[{k, l}];
    t.xx += b.xx;
    t.xy += b.xy;
    t.yx += b.yx;
    t.yy += b.yy;
  };
  auto moduli = [&](std::size_t i, double& lam, double& mu) {
    const double v = 1.0 / (m.inv_mass[i]);  // rho V
    (void)v;
    const double vol = ps.volume[i];
    lam = m.vol_lambda[i] / vol;
    mu = m.vol_mu[i] / vol;
  };

  // 1. The owned particles' energies with their ghosts: elastic and stabiliser.
  for (std::int32_t oi : owned_) {
    const auto i = static_cast<std::size_t>(oi);
    const GradientMap& g = gradient_map(i);
    double lam, mu;
    moduli(i, lam, mu);
    const double vol = ps.volume[i];
    // V gamma_k,b D_ab,cd gamma_l,d  for u_k,a u_l,c
    for (const auto& [k, gk] : g.terms)
      for (const auto& [l, gl] : g.terms) {
        Block b;
        double e[2][2] = {};
        for (int a = 0; a < 2; ++a)
          for (int c = 0; c < 2; ++c)
            for (int bb = 0; bb < 2; ++bb)
              for (int d = 0; d < 2; ++d) e[a][c] += gk[bb] * elastic(a, bb, c, d, lam, mu) * gl[d];
        b.xx = vol * e[0][0];
        b.xy = vol * e[0][1];
        b.yx = vol * e[1][0];
        b.yy = vol * e[1][1];
        add_block(k, l, b);
      }
    // Stabiliser: residuals to the real neighbours and to the ghosts.
    double tr_a = 0.0;
    const std::vector<Nb> pairs = neighbours_with_ghosts(i);
    for (const Nb& q : pairs) tr_a += q.w * (q.rx * q.rx + q.ry * q.ry);
    const double ratio = mu > 0.0 ? lam / mu : 0.0;
    const double s = mu * vol / (h * h) * tr_lattice / tr_a;
    const PairStiffness kk{k0.axis_l + ratio * k1.axis_l, k0.axis_t + ratio * k1.axis_t,
                           k0.diag_l + ratio * k1.diag_l, k0.diag_t + ratio * k1.diag_t};
    for (const Nb& q : pairs) {
      ScalarMap rmap;  // R = u_j - u_i - H_i r
      if (q.j >= 0) {
        rmap.add(q.j, 1.0);
      } else {
        const Ghost& gh = ghosts[static_cast<std::size_t>(-1 - q.j)];
        for (int a = 0; a < kGhostSources; ++a) rmap.add(gh.src[a], gh.wt[a]);
      }
      rmap.add(oi, -1.0);
      for (const auto& [k, gk] : g.terms) rmap.add(k, -(gk[0] * q.rx + gk[1] * q.ry));
      const double r2 = (q.rx * q.rx + q.ry * q.ry) / (h * h);
      const double tt = std::clamp(r2 - 1.0, 0.0, 1.0);
      const double kl = s * ((1.0 - tt) * kk.axis_l + tt * kk.diag_l);
      const double kt = s * ((1.0 - tt) * kk.axis_t + tt * kk.diag_t);
      const double len = std::hypot(q.rx, q.ry), nx = q.rx / len, ny = q.ry / len;
      const double pxx = kl * nx * nx + kt * ny * ny, pxy = (kl - kt) * nx * ny,
                   pyy = kl * ny * ny + kt * nx * nx;
      for (const auto& [k, ck] : rmap.terms)
        for (const auto& [l, cl] : rmap.terms) {
          const double c = q.w * ck * cl;
          add_block(k, l, {c * pxx, c * pxy, c * pxy, c * pyy});
        }
    }
  }

  // 2. The boundary terms at each closure column's surface, extrapolated from its top three
  //    particles: E = sum_r w_r F_r^T M_r S_r, M_r = [(h^2/24) Phi - h^2 J] . n (h / n_y).
  //    Quadratic, because a linear extrapolation's (3/8) h^2 d_yy error in these O(h^2) terms
  //    is an O(h^4) energy error as large as the rest of the closure's.
  auto hessian_map = [&](std::size_t i) {
    // u_a,bc = 1/2 (d_c H_ab + d_b H_ac), d_c H_ab = sum_j g_ij,c (H_j,ab - H_i,ab) over the
    // real neighbours with the model's coefficients.
    HessianMap hm;
    const GradientMap& gi = gradient_map(i);
    std::vector<std::pair<std::size_t, std::array<double, 2>>> nbs;
    m.for_each_neighbour(i, [&](std::size_t j, double wax, double way, double, double, double) {
      nbs.push_back({j, {wax, way}});
    });
    for (const auto& [j, gij] : nbs) {
      const GradientMap& gj = gradient_map(j);
      // d_c H_ab gets gij[c] (gamma_j,k,b - gamma_i,k,b)
      for (const auto& [k, gk] : gj.terms)
        hm.add(k, gij[0] * gk[0], 0.5 * (gij[1] * gk[0] + gij[0] * gk[1]), gij[1] * gk[1]);
      for (const auto& [k, gk] : gi.terms)
        hm.add(k, -gij[0] * gk[0], -0.5 * (gij[1] * gk[0] + gij[0] * gk[1]), -gij[1] * gk[1]);
    }
    return hm;
  };
  // Second derivatives of row `row` (0: top) of a closure column from the particles' H along
  // the lattice: d_y H from the quadratic through the rows row - 1, row, row + 1 (the top three
  // for the top row), d_x H from the same row of the neighbouring columns (central, along the
  // line through them, minus its slope times d_y H). Second order at the surface, where the
  // model's one-sided least-squares gradient of H is first order only. Falls back to that
  // where a neighbouring column is shorter than three particles.
  auto column_hessian = [&](long long key, int row) {
    const std::vector<std::int32_t>& col = columns[key];
    const auto left = columns.find(key - 1), right = columns.find(key + 1);
    const bool l3 = left != columns.end() && left->second.size() >= 3;
    const bool r3 = right != columns.end() && right->second.size() >= 3;
    const auto self = static_cast<std::size_t>(col[static_cast<std::size_t>(row)]);
    const int first = row == 0 ? 0 : row - 1;  // the quadratic's rows: first ... first + 2
    if (!l3 || !r3 || col.size() < static_cast<std::size_t>(first + 3)) return hessian_map(self);
    double yy[3], dw[3];
    for (int a = 0; a < 3; ++a)
      yy[a] = ps.y[static_cast<std::size_t>(col[static_cast<std::size_t>(first + a)])];
    const double y = ps.y[self];
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      dw[a] = ((y - yy[b]) + (y - yy[c])) / ((yy[a] - yy[b]) * (yy[a] - yy[c]));
    }
    const auto jl = static_cast<std::size_t>(left->second[static_cast<std::size_t>(row)]);
    const auto jr = static_cast<std::size_t>(right->second[static_cast<std::size_t>(row)]);
    const double dxl = ps.x[jr] - ps.x[jl], sigma = (ps.y[jr] - ps.y[jl]) / dxl;
    // d_c H = sum_j d_j,c H_j
    std::vector<std::pair<std::size_t, std::array<double, 2>>> d;
    for (int a = 0; a < 3; ++a)
      d.push_back({static_cast<std::size_t>(col[static_cast<std::size_t>(first + a)]), {-sigma * dw[a], dw[a]}});
    d.push_back({jr, {1.0 / dxl, 0.0}});
    d.push_back({jl, {-1.0 / dxl, 0.0}});
    HessianMap hm;
    for (const auto& [j, dj] : d)
      for (const auto& [k, gk] : gradient_map(j).terms)
        hm.add(k, dj[0] * gk[0], 0.5 * (dj[1] * gk[0] + dj[0] * gk[1]), dj[1] * gk[1]);
    return hm;
  };
  auto add_bilinear = [&](std::size_t i, const HessianMap& hs, const double mm[4][6],
                          double weight) {
    // weight F_i^T mm S_i, F_(a,b) = sum_k gamma_k,b u_k,a ; S_(a',bc) = sum_l beta_l,bc u_l,a'
    // as u^T X u; K gets X + X^T.
    const GradientMap& g = gradient_map(i);
    for (const auto& [k, gk] : g.terms)
      for (const auto& [l, bl] : hs.terms) {
        double x[2][2] = {};
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b)
            for (int a2 = 0; a2 < 2; ++a2)
              for (int ny = 0; ny < 3; ++ny) x[a][a2] += gk[b] * mm[f_index(a, b)][3 * a2 + ny] * bl[ny];
        add_block(k, l, {weight * x[0][0], weight * x[0][1], weight * x[1][0], weight * x[1][1]});
        add_block(l, k, {weight * x[0][0], weight * x[1][0], weight * x[0][1], weight * x[1][1]});
      }
  };
  // Values and d/dy at y of the quadratic through a column's top three particles.
  auto lagrange = [&](const std::vector<std::int32_t>& col, double y, double value[3], double slope[3]) {
    double yy[3];
    for (int a = 0; a < 3; ++a) yy[a] = ps.y[static_cast<std::size_t>(col[static_cast<std::size_t>(a)])];
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      const double den = (yy[a] - yy[b]) * (yy[a] - yy[c]);
      value[a] = (y - yy[b]) * (y - yy[c]) / den;
      slope[a] = ((y - yy[b]) + (y - yy[c])) / den;
    }
  };
  for (long long key : closure_keys) {
    const std::vector<std::int32_t>& col = columns[key];
    const double sl = slope_of.at(key), len = std::hypot(1.0, sl);
    const double nx = -sl / len, ny = 1.0 / len;  // outward normal of the surface above
    // The surface above the column, and the quadratic extrapolation to it from the top three
    // particles (weights 15/8, -5/4, 3/8 on a lattice column).
    const double ys = ps.y[static_cast<std::size_t>(col[0])] + 0.5 * h;
    double to_surface[3], unused[3];
    lagrange(col, ys, to_surface, unused);
    for (int row = 0; row < 3; ++row) {
      const auto r = static_cast<std::size_t>(col[static_cast<std::size_t>(row)]);
      const double w = to_surface[row];
      double lam, mu;
      moduli(r, lam, mu);
      double px[4][6], py[4][6], mm[4][6];
      phi_matrices(lam, mu, px, py);
      for (int p = 0; p < 4; ++p)
        for (int q = 0; q < 6; ++q) {
          const double jx = mu * j_mu.x[p][q] + lam * j_lam.x[p][q];
          const double jy = mu * j_mu.y[p][q] + lam * j_lam.y[p][q];
          mm[p][q] = h * h * ((nx * px[p][q] + ny * py[p][q]) / 24.0 - (nx * jx + ny * jy)) * h / ny;
        }
      add_bilinear(r, column_hessian(key, row), mm, w);
    }
  }

  // The kinetic part of the midpoint rule's boundary term, (h^2/24) dGamma n . grad(rho |v|^2 / 2)
  // at the surface: with the tangential derivative D_s of the surface value f_s along the
  // columns, n . grad f dGamma = h (-s D_s f_s + (1 + s^2) d_y f) (n = (-s, 1) / sqrt(1 + s^2),
  // dGamma = h sqrt(1 + s^2)); f_s and d_y f from the quadratic through the column's top three
  // particles. Every term is a sum of rho_i |v_i|^2 / 2: a change of the particles' masses.
  std::map<std::int32_t, double> dmass;
  auto rho_of = [&](std::int32_t i) {
    return 1.0 / (m.inv_mass[static_cast<std::size_t>(i)] * ps.volume[static_cast<std::size_t>(i)]);
  };
  const double kin = h * h * h / 24.0;
  for (long long key : closure_keys) {
    const std::vector<std::int32_t>& col = columns[key];
    const double s = slope_of.at(key);
    const double ys = ps.y[static_cast<std::size_t>(col[0])] + 0.5 * h;
    double val[3], dy[3];
    lagrange(col, ys, val, dy);
    for (int a = 0; a < 3; ++a) dmass[col[static_cast<std::size_t>(a)]] += kin * (1.0 + s * s) * dy[a];
    // -s D_s f_s, central between the neighbouring columns' surface values (each from its own
    // top three particles; a neighbour column of fewer particles: one-sided, or left out).
    const auto left = columns.find(key - 1), right = columns.find(key + 1);
    const bool l3 = left != columns.end() && left->second.size() >= 3;
    const bool r3 = right != columns.end() && right->second.size() >= 3;
    auto add_surface_value = [&](const std::vector<std::int32_t>& c, double factor) {
      double v[3], d[3];
      lagrange(c, ps.y[static_cast<std::size_t>(c[0])] + 0.5 * h, v, d);
      for (int a = 0; a < 3; ++a) dmass[c[static_cast<std::size_t>(a)]] += factor * v[a];
    };
    if (l3 && r3) {
      add_surface_value(right->second, -kin * s / (2.0 * h));
      add_surface_value(left->second, kin * s / (2.0 * h));
    } else if (r3) {
      add_surface_value(right->second, -kin * s / h);
      add_surface_value(col, kin * s / h);
    } else if (l3) {
      add_surface_value(col, -kin * s / h);
      add_surface_value(left->second, kin * s / h);
    }
  }
  for (const auto& [i, d] : dmass) {
    if (d == 0.0) continue;
    const double dm = d * rho_of(i);
    const double mass = 1.0 / m.inv_mass[static_cast<std::size_t>(i)];
    if (!(mass + dm > 0.5 * mass))
      throw std::logic_error("surface closure: a mass change below half the particle's mass");
    mass_change_.push_back({i, dm});
  }

  // Block CSR, rows and columns in increasing order.
  for (const auto& [key, blk] : kmat) {
    if (!std::isfinite(blk.xx + blk.xy + blk.yx + blk.yy))
      throw std::logic_error("surface closure: a non-finite stiffness");
    if (row_.empty() || row_.back() != key.first) {
      row_.push_back(key.first);
      begin_.push_back(static_cast<std::int64_t>(col_.size()));
    }
    col_.push_back(key.second);
    kxx_.push_back(blk.xx);
    kxy_.push_back(blk.xy);
    kyx_.push_back(blk.yx);
    kyy_.push_back(blk.yy);
  }
  begin_.push_back(static_cast<std::int64_t>(col_.size()));
}

void SurfaceClosure::add_accelerations(const double* ux, const double* uy, const double* inv_mass,
                                       double* ax, double* ay, double* vx, double* vy,
                                       double half_dt) const {
  const auto nr = static_cast<std::ptrdiff_t>(row_.size());
  const bool kick = half_dt != 0.0;
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t r = 0; r < nr; ++r) {
    double fx = 0.0, fy = 0.0;
    for (std::int64_t q = begin_[static_cast<std::size_t>(r)]; q < begin_[static_cast<std::size_t>(r) + 1]; ++q) {
      const auto qq = static_cast<std::size_t>(q);
      const auto j = static_cast<std::size_t>(col_[qq]);
      fx += kxx_[qq] * ux[j] + kxy_[qq] * uy[j];
      fy += kyx_[qq] * ux[j] + kyy_[qq] * uy[j];
    }
    const auto i = static_cast<std::size_t>(row_[static_cast<std::size_t>(r)]);
    const double dax = -fx * inv_mass[i], day = -fy * inv_mass[i];
    ax[i] += dax;
    ay[i] += day;
    if (kick) {
      vx[i] += half_dt * dax;
      vy[i] += half_dt * day;
    }
  }
}

bool SurfaceClosure::acts_on(std::size_t i) const {
  return std::binary_search(row_.begin(), row_.end(), static_cast<std::int32_t>(i));
}

double SurfaceClosure::energy(const double* ux, const double* uy) const {
  return deterministic_sum(row_.size(), [&](std::size_t r) {
    const auto i = static_cast<std::size_t>(row_[r]);
    double fx = 0.0, fy = 0.0;
    for (std::int64_t q = begin_[r]; q < begin_[r + 1]; ++q) {
      const auto qq = static_cast<std::size_t>(q);
      const auto j = static_cast<std::size_t>(col_[qq]);
      fx += kxx_[qq] * ux[j] + kxy_[qq] * uy[j];
      fy += kyx_[qq] * ux[j] + kyy_[qq] * uy[j];
    }
    return 0.5 * (ux[i] * fx + uy[i] * fy);
  });
}

std::size_t SurfaceClosure::memory_bytes() const {
  return sizeof(std::int32_t) * (owned_.size() + row_.size() + col_.size()) +
         sizeof(std::int64_t) * begin_.size() + 4 * sizeof(double) * kxx_.size();
}

}  // namespace hpmseis::solver
