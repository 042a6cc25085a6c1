#include "solver/hpm/hpm_kernel.hpp"

#include <cstdint>

#include "core/fpu.hpp"
#include "core/reduce.hpp"
#include "solver/hpm/surface_closure.hpp"

namespace hpmseis::solver {

void HpmScratch::resize(std::size_t n) {
  mxx.resize(n);
  mxy.resize(n);
  myx.resize(n);
  myy.resize(n);
}

namespace {

#define HPM_INLINE [[gnu::always_inline]] inline

/// The interior stencil by its symmetry: w(h) on the 4 axis neighbours, w(sqrt2 h) on the 4
/// diagonal ones, and A = alpha I. Then w A^-1 r0 and w r0 take two values each and the sums
/// of pass 1 and 2 become central differences (the terms of particle i itself cancel because
/// sum_k w_k r0_k = 0):
///   H_xx = ca (E - W) + cb [(NE - SW) + (SE - NW)],  H_xy = ca (N - S) + cb [(NE - SW) - (SE - NW)]
/// for u_x (and likewise u_y), and f = sum_k M_k w r0_k + sum_k w_k (C_i + C_k)(u_k - u_i).
struct SymmetricStencil {
  double ca, cb;  ///< w A^-1 r0 along the axis / diagonal (1/m)
  double a, b;    ///< w r0 along the axis / diagonal (m)
  double w1, w2;  ///< weights of axis / diagonal neighbours
  explicit SymmetricStencil(const LatticeStencil& s)
      : ca(s.wax[4]), cb(s.wax[7]), a(s.wrx[4]), b(s.wrx[7]), w1(s.w[4]), w2(s.w[7]) {}
};

/// Index offsets of the 8 neighbours of a run particle.
struct RunOffsets {
  std::ptrdiff_t e = 1, w = -1, n, s, ne, nw, se, sw;
  explicit RunOffsets(const RegularRun& r)
      : n(r.up), s(r.down), ne(r.up + 1), nw(r.up - 1), se(r.down + 1), sw(r.down - 1) {}
};

/// sum_k c_k f_k e_k over the 8 neighbours for a per-particle scalar f, with c_k = axis on the
/// axis neighbours and diag on the diagonal ones, e_k the unit lattice offset: the central
/// differences of both passes (pass 1: c = w A^-1 r0 gives H; pass 2: c = w r0 gives fluxes).
template <typename T>
HPM_INLINE void central_sums(const T* f, std::ptrdiff_t i, const RunOffsets& o, double axis,
                             double diag, double& sx, double& sy) {
  const double d1 = double(f[i + o.ne]) - double(f[i + o.sw]);
  const double d2 = double(f[i + o.se]) - double(f[i + o.nw]);
  sx = axis * (double(f[i + o.e]) - double(f[i + o.w])) + diag * (d1 + d2);
  sy = axis * (double(f[i + o.n]) - double(f[i + o.s])) + diag * (d1 - d2);
}

/// Row of H for one displacement component (H_xx, H_xy from u_x; H_yx, H_yy from u_y).
HPM_INLINE void stencil_gradient(const double* f, std::ptrdiff_t i, const RunOffsets& o,
                                 const SymmetricStencil& st, double& gx, double& gy) {
  central_sums(f, i, o, st.ca, st.cb, gx, gy);
}

/// sum_k w r0_k f_k for one entry f of the matrices M (pass 2).
HPM_INLINE void stencil_flux(const StressScalar* f, std::ptrdiff_t i, const RunOffsets& o,
                             const SymmetricStencil& st, double& fx, double& fy) {
  central_sums(f, i, o, st.a, st.b, fx, fy);
}

/// Neighbours of an irregular particle: explicit pair lists (f is called for each pair).
struct PairNeighbours {
  const HpmModel& m;
  std::int64_t begin, end;
  template <typename F>
  HPM_INLINE void operator()(std::ptrdiff_t, F&& f) const {
    for (std::int64_t q = begin; q < end; ++q) {
      const auto qq = static_cast<std::size_t>(q);
      f(static_cast<std::ptrdiff_t>(m.pair_j[qq]), m.pair_wax[qq], m.pair_way[qq],
        m.pair_wrx[qq], m.pair_wry[qq], m.pair_w[qq]);
    }
  }
};

struct Grad {
  double xx, xy, yx, yy;
};

/// H_i = sum_j (u_j - u_i) (w A^-1 r0)^T.
template <typename Nb>
HPM_INLINE Grad gradient_at(std::ptrdiff_t i, const Nb& nb, const double* ux, const double* uy) {
  Grad g{0, 0, 0, 0};
  const double uxi = ux[i], uyi = uy[i];
  nb(i, [&](std::ptrdiff_t j, double wax, double way, double, double, double) {
    const double dux = ux[j] - uxi, duy = uy[j] - uyi;
    g.xx += dux * wax;
    g.xy += dux * way;
    g.yx += duy * wax;
    g.yy += duy * way;
  });
  return g;
}

/// Strain E (finite: (H + H^T + H^T H)/2; small: (H + H^T)/2) as xx, yy, xy.
template <bool Nonlinear>
HPM_INLINE void strain_of(const Grad& h, double& exx, double& eyy, double& exy) {
  if constexpr (Nonlinear) {
    exx = h.xx + 0.5 * (h.xx * h.xx + h.yx * h.yx);
    eyy = h.yy + 0.5 * (h.xy * h.xy + h.yy * h.yy);
    exy = 0.5 * (h.xy + h.yx + h.xx * h.xy + h.yx * h.yy);
  } else {
    exx = h.xx;
    eyy = h.yy;
    exy = 0.5 * (h.xy + h.yx);
  }
}

/// M = V P A^-1 - C H with P = (I + H) S (finite strain) or sigma (small strain).
template <bool Nonlinear, bool Artificial>
HPM_INLINE void stress_matrix(const Grad& h, double vlam, double vmu, double c, double axx,
                              double axy, double ayy, double& mxx, double& mxy, double& myx,
                              double& myy) {
  double exx, eyy, exy;
  strain_of<Nonlinear>(h, exx, eyy, exy);
  const double ltr = vlam * (exx + eyy);
  const double sxx = ltr + 2.0 * vmu * exx, syy = ltr + 2.0 * vmu * eyy, sxy = 2.0 * vmu * exy;
  double pxx = sxx, pxy = sxy, pyx = sxy, pyy = syy;
  if constexpr (Nonlinear) {
    pxx = (1.0 + h.xx) * sxx + h.xy * sxy;
    pxy = (1.0 + h.xx) * sxy + h.xy * syy;
    pyx = h.yx * sxx + (1.0 + h.yy) * sxy;
    pyy = h.yx * sxy + (1.0 + h.yy) * syy;
  }
  mxx = pxx * axx + pxy * axy;
  mxy = pxx * axy + pxy * ayy;
  myx = pyx * axx + pyy * axy;
  myy = pyx * axy + pyy * ayy;
  if constexpr (Artificial) {
    mxx -= c * h.xx;
    mxy -= c * h.xy;
    myx -= c * h.yx;
    myy -= c * h.yy;
  }
}

/// f_i = sum_j [ (M_i + M_j) w r0 + (C_i + C_j) w (u_j - u_i) ].
template <bool Artificial, typename Nb>
HPM_INLINE void force_at(std::ptrdiff_t i, const Nb& nb, const double* ux, const double* uy,
                         const double* c, const HpmScratch& s, double& fx, double& fy) {
  const StressScalar* mxx = s.mxx.data();
  const StressScalar* mxy = s.mxy.data();
  const StressScalar* myx = s.myx.data();
  const StressScalar* myy = s.myy.data();
  const double mxxi = mxx[i], mxyi = mxy[i], myxi = myx[i], myyi = myy[i];
  const double uxi = ux[i], uyi = uy[i];
  double gx = 0.0, gy = 0.0;
  nb(i, [&](std::ptrdiff_t j, double, double, double wrx, double wry, double w) {
    gx += (mxxi + mxx[j]) * wrx + (mxyi + mxy[j]) * wry;
    gy += (myxi + myx[j]) * wrx + (myyi + myy[j]) * wry;
    if constexpr (Artificial) {
      const double cw = (c[i] + c[j]) * w;
      gx += cw * (ux[j] - uxi);
      gy += cw * (uy[j] - uyi);
    }
  });
  fx = gx;
  fy = gy;
}

/// Pass 2 at an interior particle: f = sum_k M_k w r0_k + sum_k w_k (C_i + C_k)(u_k - u_i).
template <bool Artificial>
HPM_INLINE void stencil_force_at(std::ptrdiff_t i, const RunOffsets& o, const SymmetricStencil& st,
                                 const double* ux, const double* uy, const double* c,
                                 const StressScalar* mxx, const StressScalar* mxy, const StressScalar* myx,
                                 const StressScalar* myy, double& fx, double& fy) {
  double ax, ay, bx, by;
  stencil_flux(mxx, i, o, st, ax, ay);  // row x of M: mxx along x, mxy along y
  stencil_flux(mxy, i, o, st, bx, by);
  double gx = ax + by;
  stencil_flux(myx, i, o, st, ax, ay);
  stencil_flux(myy, i, o, st, bx, by);
  double gy = ax + by;
  if constexpr (Artificial) {
    // Written out (no inner loops) so that the loop over particles vectorises.
    const double ci = c[i], uxi = ux[i], uyi = uy[i];
    double sx = 0.0, sy = 0.0;
    auto add = [&](std::ptrdiff_t k) {
      const double cc = ci + c[i + k];
      sx += cc * (ux[i + k] - uxi);
      sy += cc * (uy[i + k] - uyi);
    };
    add(o.e);
    add(o.w);
    add(o.n);
    add(o.s);
    const double axis_x = sx, axis_y = sy;
    sx = 0.0;
    sy = 0.0;
    add(o.ne);
    add(o.nw);
    add(o.se);
    add(o.sw);
    gx += st.w1 * axis_x + st.w2 * sx;
    gy += st.w1 * axis_y + st.w2 * sy;
  }
  fx = gx;
  fy = gy;
}

/// The runs and irregular particles a pass visits: all of the model's, or an active region's.
struct PassWork {
  const RegularRun* runs;
  std::ptrdiff_t n_runs;
  const std::int32_t* irr_pos;  ///< positions into m.irregular; null: 0, 1, 2, ...
  std::ptrdiff_t n_irr;
  PassWork(const HpmModel& m, const ActiveWork* a)
      : runs(a ? a->runs.data() : m.runs.data()),
        n_runs(static_cast<std::ptrdiff_t>(a ? a->runs.size() : m.runs.size())),
        irr_pos(a ? a->irregular.data() : nullptr),
        n_irr(static_cast<std::ptrdiff_t>(a ? a->irregular.size() : m.irregular.size())) {}
  std::size_t irregular(std::ptrdiff_t k) const {
    return static_cast<std::size_t>(irr_pos ? irr_pos[k] : k);
  }
};

template <bool Nonlinear, bool Artificial>
void stress_pass(const HpmModel& m, const double* ux, const double* uy, HpmScratch& s,
                 const PassWork& work) {
  const double* vlam = m.vol_lambda.data();
  const double* vmu = m.vol_mu.data();
  const double* c = m.art_coeff.data();
  StressScalar* mxx = s.mxx.data();
  StressScalar* mxy = s.mxy.data();
  StressScalar* myx = s.myx.data();
  StressScalar* myy = s.myy.data();
  const LatticeStencil& st = m.stencil;
  const SymmetricStencil sym(st);
  const std::ptrdiff_t n_runs = work.n_runs, n_irr = work.n_irr;
#pragma omp parallel
  {
    flush_subnormals_to_zero();
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t r = 0; r < n_runs; ++r) {
      const RegularRun run = work.runs[r];
      const RunOffsets o(run);
      const double axx = st.ainv_xx, axy = st.ainv_xy, ayy = st.ainv_yy;
#pragma omp simd
      for (std::ptrdiff_t i = run.begin; i < run.end; ++i) {
        Grad g;
        stencil_gradient(ux, i, o, sym, g.xx, g.xy);
        stencil_gradient(uy, i, o, sym, g.yx, g.yy);
        double a0, a1, a2, a3;
        stress_matrix<Nonlinear, Artificial>(g, vlam[i], vmu[i], c[i], axx, axy, ayy, a0, a1, a2, a3);
        mxx[i] = static_cast<StressScalar>(a0);
        mxy[i] = static_cast<StressScalar>(a1);
        myx[i] = static_cast<StressScalar>(a2);
        myy[i] = static_cast<StressScalar>(a3);
      }
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t p = 0; p < n_irr; ++p) {
      const std::size_t pp = work.irregular(p);
      const std::ptrdiff_t i = m.irregular[pp];
      const PairNeighbours nb{m, m.pair_begin[pp], m.pair_begin[pp + 1]};
      const Grad g = gradient_at(i, nb, ux, uy);
      double a0, a1, a2, a3;
      stress_matrix<Nonlinear, Artificial>(g, vlam[i], vmu[i], c[i], m.irr_ainv_xx[pp],
                                           m.irr_ainv_xy[pp], m.irr_ainv_yy[pp], a0, a1, a2, a3);
      mxx[i] = static_cast<StressScalar>(a0);
      mxy[i] = static_cast<StressScalar>(a1);
      myx[i] = static_cast<StressScalar>(a2);
      myy[i] = static_cast<StressScalar>(a3);
    }
  }
}

template <bool Artificial>
void force_pass(const HpmModel& m, const double* ux, const double* uy, const HpmScratch& s,
                double* ax, double* ay, double* vx, double* vy, double half_dt,
                const PassWork& work) {
  const double* c = m.art_coeff.data();
  const double* im = m.inv_mass.data();
  const StressScalar* mxx = s.mxx.data();
  const StressScalar* mxy = s.mxy.data();
  const StressScalar* myx = s.myx.data();
  const StressScalar* myy = s.myy.data();
  const SymmetricStencil sym(m.stencil);
  const bool kick = half_dt != 0.0;
  const std::ptrdiff_t n_runs = work.n_runs, n_irr = work.n_irr;
#pragma omp parallel
  {
    flush_subnormals_to_zero();
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t r = 0; r < n_runs; ++r) {
      const RegularRun run = work.runs[r];
      const RunOffsets o(run);
      if (kick) {
#pragma omp simd
        for (std::ptrdiff_t i = run.begin; i < run.end; ++i) {
          double fx, fy;
          stencil_force_at<Artificial>(i, o, sym, ux, uy, c, mxx, mxy, myx, myy, fx, fy);
          ax[i] = fx * im[i];
          ay[i] = fy * im[i];
          vx[i] += half_dt * ax[i];
          vy[i] += half_dt * ay[i];
        }
      } else {
#pragma omp simd
        for (std::ptrdiff_t i = run.begin; i < run.end; ++i) {
          double fx, fy;
          stencil_force_at<Artificial>(i, o, sym, ux, uy, c, mxx, mxy, myx, myy, fx, fy);
          ax[i] = fx * im[i];
          ay[i] = fy * im[i];
        }
      }
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t p = 0; p < n_irr; ++p) {
      const std::size_t pp = work.irregular(p);
      const std::ptrdiff_t i = m.irregular[pp];
      const PairNeighbours nb{m, m.pair_begin[pp], m.pair_begin[pp + 1]};
      double fx, fy;
      force_at<Artificial>(i, nb, ux, uy, c, s, fx, fy);
      ax[i] = fx * im[i];
      ay[i] = fy * im[i];
      if (kick) {
        vx[i] += half_dt * ax[i];
        vy[i] += half_dt * ay[i];
      }
    }
  }
}

// ---- The dispersion-free stabiliser (stabiliser.hpp): pair matrices P_ij, two passes ----
//   pass 1, per i:  H_i;  R_ij = u_ij - H_i r0_ij;  T_i = sum_j w_ij P_ij R_ij (x) r0_ij
//                   M_i = (V_i P_i - T_i) A_i^-1      (T_i: the stabiliser's dE/dH_i = -T_i)
//   pass 2, per i:  f_i = sum_j w_ij [ (M_i + M_j) r0_ij + P_ij R_ij - P_ji R_ji ]
// which is -dE/du for E = sum_i V_i W(H_i) + sum_i 1/2 sum_j w_ij R_ij^T P_ij R_ij. On the
// lattice P_ij depends on the direction's shell and on i, and the terms P_ij H_i r0_ij of the
// two opposite neighbours cancel, so pass 2 needs u, M and the stored H_j only.

constexpr double kInvSqrt2 = 0.70710678118654752440;

/// p = (kl n n^T + kt t t^T) r for the unit lattice direction n = (nx, ny), t = (-ny, nx).
HPM_INLINE void apply_pair_matrix(double kl, double kt, double nx, double ny, double rx,
                                  double ry, double& px, double& py) {
  const double rn = rx * nx + ry * ny, rt = ry * nx - rx * ny;
  px = kl * rn * nx - kt * rt * ny;
  py = kl * rn * ny + kt * rt * nx;
}

template <bool Nonlinear>
void stress_pass_df(const HpmModel& m, const double* ux, const double* uy, HpmScratch& s,
                    const PassWork& work) {
  const double* vlam = m.vol_lambda.data();
  const double* vmu = m.vol_mu.data();
  const double* al = m.st_axis_l.data();
  const double* at = m.st_axis_t.data();
  const double* dl = m.st_diag_l.data();
  const double* dt = m.st_diag_t.data();
  StressScalar* mxx = s.mxx.data();
  StressScalar* mxy = s.mxy.data();
  StressScalar* myx = s.myx.data();
  StressScalar* myy = s.myy.data();
  double* hxx = s.hxx.data();
  double* hxy = s.hxy.data();
  double* hyx = s.hyx.data();
  double* hyy = s.hyy.data();
  const std::uint8_t* owned = m.closure_owned.empty() ? nullptr : m.closure_owned.data();
  const LatticeStencil& st = m.stencil;
  const SymmetricStencil sym(st);
  const double h = m.spacing();
  const std::ptrdiff_t n_runs = work.n_runs, n_irr = work.n_irr;
#pragma omp parallel
  {
    flush_subnormals_to_zero();
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t r = 0; r < n_runs; ++r) {
      const RegularRun run = work.runs[r];
      const RunOffsets o(run);
      const double ainv = st.ainv_xx;  // A = alpha I on the lattice
      const double w1 = st.w[4], w2 = st.w[7];
#pragma omp simd
      for (std::ptrdiff_t i = run.begin; i < run.end; ++i) {
        Grad g;
        stencil_gradient(ux, i, o, sym, g.xx, g.xy);
        stencil_gradient(uy, i, o, sym, g.yx, g.yy);
        const double uxi = ux[i], uyi = uy[i];
        double txx = 0.0, txy = 0.0, tyx = 0.0, tyy = 0.0;
        auto pair = [&](std::ptrdiff_t k, double dx, double dy, double w, double kl, double kt,
                        double nx, double ny) {
          const double rx = (ux[i + k] - uxi) - h * (g.xx * dx + g.xy * dy);
          const double ry = (uy[i + k] - uyi) - h * (g.yx * dx + g.yy * dy);
          double px, py;
          apply_pair_matrix(kl, kt, nx, ny, rx, ry, px, py);
          const double wh = w * h;
          txx += wh * px * dx;
          txy += wh * px * dy;
          tyx += wh * py * dx;
          tyy += wh * py * dy;
        };
        const double kla = al[i], kta = at[i], kld = dl[i], ktd = dt[i];
        pair(o.e, 1, 0, w1, kla, kta, 1, 0);
        pair(o.w, -1, 0, w1, kla, kta, 1, 0);
        pair(o.n, 0, 1, w1, kla, kta, 0, 1);
        pair(o.s, 0, -1, w1, kla, kta, 0, 1);
        pair(o.ne, 1, 1, w2, kld, ktd, kInvSqrt2, kInvSqrt2);
        pair(o.sw, -1, -1, w2, kld, ktd, kInvSqrt2, kInvSqrt2);
        pair(o.nw, -1, 1, w2, kld, ktd, -kInvSqrt2, kInvSqrt2);
        pair(o.se, 1, -1, w2, kld, ktd, -kInvSqrt2, kInvSqrt2);
        double a0, a1, a2, a3;
        stress_matrix<Nonlinear, false>(g, vlam[i], vmu[i], 0.0, ainv, 0.0, ainv, a0, a1, a2,
                                        a3);
        mxx[i] = static_cast<StressScalar>(a0 - ainv * txx);
        mxy[i] = static_cast<StressScalar>(a1 - ainv * txy);
        myx[i] = static_cast<StressScalar>(a2 - ainv * tyx);
        myy[i] = static_cast<StressScalar>(a3 - ainv * tyy);
        hxx[i] = g.xx;
        hxy[i] = g.xy;
        hyx[i] = g.yx;
        hyy[i] = g.yy;
      }
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t p = 0; p < n_irr; ++p) {
      const std::size_t pp = work.irregular(p);
      const std::ptrdiff_t i = m.irregular[pp];
      const PairNeighbours nb{m, m.pair_begin[pp], m.pair_begin[pp + 1]};
      const Grad g = gradient_at(i, nb, ux, uy);
      const double uxi = ux[i], uyi = uy[i];
      double txx = 0.0, txy = 0.0, tyx = 0.0, tyy = 0.0;
      for (std::int64_t q = nb.begin; q < nb.end; ++q) {
        const auto qq = static_cast<std::size_t>(q);
        const auto j = static_cast<std::ptrdiff_t>(m.pair_j[qq]);
        const double w = m.pair_w[qq];
        const double r0x = m.pair_wrx[qq] / w, r0y = m.pair_wry[qq] / w;
        const double rx = (ux[j] - uxi) - (g.xx * r0x + g.xy * r0y);
        const double ry = (uy[j] - uyi) - (g.yx * r0x + g.yy * r0y);
        const double px = m.pair_pxx[qq] * rx + m.pair_pxy[qq] * ry;
        const double py = m.pair_pxy[qq] * rx + m.pair_pyy[qq] * ry;
        txx += m.pair_wrx[qq] * px;
        txy += m.pair_wry[qq] * px;
        tyx += m.pair_wrx[qq] * py;
        tyy += m.pair_wry[qq] * py;
      }
      const double axx = m.irr_ainv_xx[pp], axy = m.irr_ainv_xy[pp], ayy = m.irr_ainv_yy[pp];
      double a0, a1, a2, a3;
      stress_matrix<Nonlinear, false>(g, vlam[i], vmu[i], 0.0, axx, axy, ayy, a0, a1, a2, a3);
      if (owned && owned[i]) a0 = a1 = a2 = a3 = 0.0;  // its energy is the closure's (P = 0 too)
      mxx[i] = static_cast<StressScalar>(a0 - (txx * axx + txy * axy));
      mxy[i] = static_cast<StressScalar>(a1 - (txx * axy + txy * ayy));
      myx[i] = static_cast<StressScalar>(a2 - (tyx * axx + tyy * axy));
      myy[i] = static_cast<StressScalar>(a3 - (tyx * axy + tyy * ayy));
      hxx[i] = g.xx;
      hxy[i] = g.xy;
      hyx[i] = g.yx;
      hyy[i] = g.yy;
    }
  }
}

/// Pass 2 at an interior particle with the dispersion-free stabiliser.
HPM_INLINE void stencil_force_df(std::ptrdiff_t i, const RunOffsets& o, const SymmetricStencil& st,
                                 double w1, double w2, double h, const HpmModel& m,
                                 const double* ux, const double* uy, const HpmScratch& s,
                                 double& fx, double& fy) {
  double ax, ay, bx, by;
  stencil_flux(s.mxx.data(), i, o, st, ax, ay);
  stencil_flux(s.mxy.data(), i, o, st, bx, by);
  double gx = ax + by;
  stencil_flux(s.myx.data(), i, o, st, ax, ay);
  stencil_flux(s.myy.data(), i, o, st, bx, by);
  double gy = ax + by;
  const double* al = m.st_axis_l.data();
  const double* at = m.st_axis_t.data();
  const double* dl = m.st_diag_l.data();
  const double* dt = m.st_diag_t.data();
  const double* hxx = s.hxx.data();
  const double* hxy = s.hxy.data();
  const double* hyx = s.hyx.data();
  const double* hyy = s.hyy.data();
  const double uxi = ux[i], uyi = uy[i];
  // w [P_ij u_ij + P_ji (u_ij - H_j r0_ij)] over the 8 neighbours (P_ij H_i r0_ij cancels).
  auto pair = [&](std::ptrdiff_t k, double dx, double dy, double w, double kli, double kti,
                  double klj, double ktj, double nx, double ny) {
    const std::ptrdiff_t j = i + k;
    const double dux = ux[j] - uxi, duy = uy[j] - uyi;
    const double rx = dux - h * (hxx[j] * dx + hxy[j] * dy);
    const double ry = duy - h * (hyx[j] * dx + hyy[j] * dy);
    double p1x, p1y, p2x, p2y;
    apply_pair_matrix(kli, kti, nx, ny, dux, duy, p1x, p1y);
    apply_pair_matrix(klj, ktj, nx, ny, rx, ry, p2x, p2y);
    gx += w * (p1x + p2x);
    gy += w * (p1y + p2y);
  };
  const double kla = al[i], kta = at[i], kld = dl[i], ktd = dt[i];
  pair(o.e, 1, 0, w1, kla, kta, al[i + o.e], at[i + o.e], 1, 0);
  pair(o.w, -1, 0, w1, kla, kta, al[i + o.w], at[i + o.w], 1, 0);
  pair(o.n, 0, 1, w1, kla, kta, al[i + o.n], at[i + o.n], 0, 1);
  pair(o.s, 0, -1, w1, kla, kta, al[i + o.s], at[i + o.s], 0, 1);
  pair(o.ne, 1, 1, w2, kld, ktd, dl[i + o.ne], dt[i + o.ne], kInvSqrt2, kInvSqrt2);
  pair(o.sw, -1, -1, w2, kld, ktd, dl[i + o.sw], dt[i + o.sw], kInvSqrt2, kInvSqrt2);
  pair(o.nw, -1, 1, w2, kld, ktd, dl[i + o.nw], dt[i + o.nw], -kInvSqrt2, kInvSqrt2);
  pair(o.se, 1, -1, w2, kld, ktd, dl[i + o.se], dt[i + o.se], -kInvSqrt2, kInvSqrt2);
  fx = gx;
  fy = gy;
}

/// Pass 2 at a particle with explicit pairs and the dispersion-free stabiliser.
HPM_INLINE void pair_force_df(std::ptrdiff_t i, std::size_t pp, const HpmModel& m,
                              const double* ux, const double* uy, const HpmScratch& s,
                              double& fx, double& fy) {
  const StressScalar* mxx = s.mxx.data();
  const StressScalar* mxy = s.mxy.data();
  const StressScalar* myx = s.myx.data();
  const StressScalar* myy = s.myy.data();
  const double mxxi = mxx[i], mxyi = mxy[i], myxi = myx[i], myyi = myy[i];
  const double hxxi = s.hxx[static_cast<std::size_t>(i)], hxyi = s.hxy[static_cast<std::size_t>(i)];
  const double hyxi = s.hyx[static_cast<std::size_t>(i)], hyyi = s.hyy[static_cast<std::size_t>(i)];
  const double uxi = ux[i], uyi = uy[i];
  double gx = 0.0, gy = 0.0;
  for (auto q = static_cast<std::size_t>(m.pair_begin[pp]);
       q < static_cast<std::size_t>(m.pair_begin[pp + 1]); ++q) {
    const auto j = static_cast<std::ptrdiff_t>(m.pair_j[q]);
    const auto js = static_cast<std::size_t>(j);
    const double wrx = m.pair_wrx[q], wry = m.pair_wry[q], w = m.pair_w[q];
    gx += (mxxi + mxx[j]) * wrx + (mxyi + mxy[j]) * wry;
    gy += (myxi + myx[j]) * wrx + (myyi + myy[j]) * wry;
    const double r0x = wrx / w, r0y = wry / w;
    const double dux = ux[j] - uxi, duy = uy[j] - uyi;
    // R_ij = u_ij - H_i r0 (own) and -R_ji = u_ij - H_j r0 (the neighbour's, seen from i)
    const double rix = dux - (hxxi * r0x + hxyi * r0y), riy = duy - (hyxi * r0x + hyyi * r0y);
    const double rjx = dux - (s.hxx[js] * r0x + s.hxy[js] * r0y);
    const double rjy = duy - (s.hyx[js] * r0x + s.hyy[js] * r0y);
    gx += w * (m.pair_pxx[q] * rix + m.pair_pxy[q] * riy + m.pair_qxx[q] * rjx + m.pair_qxy[q] * rjy);
    gy += w * (m.pair_pxy[q] * rix + m.pair_pyy[q] * riy + m.pair_qxy[q] * rjx + m.pair_qyy[q] * rjy);
  }
  fx = gx;
  fy = gy;
}

void force_pass_df(const HpmModel& m, const double* ux, const double* uy, const HpmScratch& s,
                   double* ax, double* ay, double* vx, double* vy, double half_dt,
                   const PassWork& work) {
  const double* im = m.inv_mass.data();
  const SymmetricStencil sym(m.stencil);
  const double w1 = m.stencil.w[4], w2 = m.stencil.w[7], h = m.spacing();
  const bool kick = half_dt != 0.0;
  const std::ptrdiff_t n_runs = work.n_runs, n_irr = work.n_irr;
#pragma omp parallel
  {
    flush_subnormals_to_zero();
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t r = 0; r < n_runs; ++r) {
      const RegularRun run = work.runs[r];
      const RunOffsets o(run);
#pragma omp simd
      for (std::ptrdiff_t i = run.begin; i < run.end; ++i) {
        double fx, fy;
        stencil_force_df(i, o, sym, w1, w2, h, m, ux, uy, s, fx, fy);
        ax[i] = fx * im[i];
        ay[i] = fy * im[i];
        if (kick) {
          vx[i] += half_dt * ax[i];
          vy[i] += half_dt * ay[i];
        }
      }
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t p = 0; p < n_irr; ++p) {
      const std::size_t pp = work.irregular(p);
      const std::ptrdiff_t i = m.irregular[pp];
      double fx, fy;
      pair_force_df(i, pp, m, ux, uy, s, fx, fy);
      ax[i] = fx * im[i];
      ay[i] = fy * im[i];
      if (kick) {
        vx[i] += half_dt * ax[i];
        vy[i] += half_dt * ay[i];
      }
    }
  }
}

template <bool Nonlinear>
void stress_pass_dispatch(const HpmModel& m, const double* ux, const double* uy, HpmScratch& s,
                          const PassWork& work) {
  if (m.artificial_force_enabled())
    stress_pass<Nonlinear, true>(m, ux, uy, s, work);
  else
    stress_pass<Nonlinear, false>(m, ux, uy, s, work);
}

bool use_nonlinear(const HpmModel& m, Strain strain) {
  return strain == Strain::model && m.parameters().nonlinear;
}

/// Per-particle V W and the non-affine residual q_i = sum_j w_ij |u_ij - H_i r0_ij|^2 (the
/// artificial energy density is C_i q_i / 2).
template <bool Nonlinear, typename Nb>
HPM_INLINE void energy_at(std::ptrdiff_t i, const Nb& nb, const HpmModel& m, const double* ux,
                          const double* uy, double& e_el, double& e_art) {
  const Grad g = gradient_at(i, nb, ux, uy);
  double exx, eyy, exy;
  strain_of<Nonlinear>(g, exx, eyy, exy);
  const double tr = exx + eyy;
  e_el = m.vol_mu[static_cast<std::size_t>(i)] * (exx * exx + eyy * eyy + 2.0 * exy * exy) +
         0.5 * m.vol_lambda[static_cast<std::size_t>(i)] * tr * tr;
  double q = 0.0;
  const double uxi = ux[i], uyi = uy[i];
  nb(i, [&](std::ptrdiff_t j, double, double, double wrx, double wry, double w) {
    // residual u_ij - H r0_ij, with r0 = (w r0) / w
    const double rx = (ux[j] - uxi) - (g.xx * wrx + g.xy * wry) / w;
    const double ry = (uy[j] - uyi) - (g.yx * wrx + g.yy * wry) / w;
    q += w * (rx * rx + ry * ry);
  });
  e_art = q;
}

/// energy_at for an interior particle, written out so the loop over particles vectorises.
template <bool Nonlinear>
HPM_INLINE void stencil_energy_at(std::ptrdiff_t i, const RunOffsets& o, const SymmetricStencil& st,
                                  double h, const HpmModel& m, const double* ux, const double* uy,
                                  double& e_el, double& e_art) {
  Grad g;
  stencil_gradient(ux, i, o, st, g.xx, g.xy);
  stencil_gradient(uy, i, o, st, g.yx, g.yy);
  double exx, eyy, exy;
  strain_of<Nonlinear>(g, exx, eyy, exy);
  const double tr = exx + eyy;
  e_el = m.vol_mu[static_cast<std::size_t>(i)] * (exx * exx + eyy * eyy + 2.0 * exy * exy) +
         0.5 * m.vol_lambda[static_cast<std::size_t>(i)] * tr * tr;
  const double uxi = ux[i], uyi = uy[i];
  double q = 0.0;
  // residual u_ik - H r0_k with r0_k = h (dx, dy)
  auto add = [&](std::ptrdiff_t k, double dx, double dy, double w) {
    const double rx = (ux[i + k] - uxi) - h * (g.xx * dx + g.xy * dy);
    const double ry = (uy[i + k] - uyi) - h * (g.yx * dx + g.yy * dy);
    q += w * (rx * rx + ry * ry);
  };
  add(o.e, 1, 0, st.w1);
  add(o.w, -1, 0, st.w1);
  add(o.n, 0, 1, st.w1);
  add(o.s, 0, -1, st.w1);
  add(o.ne, 1, 1, st.w2);
  add(o.nw, -1, 1, st.w2);
  add(o.se, 1, -1, st.w2);
  add(o.sw, -1, -1, st.w2);
  e_art = q;
}

template <bool Nonlinear>
void energy_pass(const HpmModel& m, const double* ux, const double* uy, double* e_el,
                 double* e_art) {
  const SymmetricStencil sym(m.stencil);
  const double h = m.spacing();
  const auto n_runs = static_cast<std::ptrdiff_t>(m.runs.size());
  const auto n_irr = static_cast<std::ptrdiff_t>(m.irregular.size());
#pragma omp parallel
  {
    flush_subnormals_to_zero();
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t r = 0; r < n_runs; ++r) {
      const RegularRun run = m.runs[static_cast<std::size_t>(r)];
      const RunOffsets o(run);
#pragma omp simd
      for (std::ptrdiff_t i = run.begin; i < run.end; ++i)
        stencil_energy_at<Nonlinear>(i, o, sym, h, m, ux, uy, e_el[i], e_art[i]);
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t p = 0; p < n_irr; ++p) {
      const auto pp = static_cast<std::size_t>(p);
      const std::ptrdiff_t i = m.irregular[pp];
      const PairNeighbours nb{m, m.pair_begin[pp], m.pair_begin[pp + 1]};
      energy_at<Nonlinear>(i, nb, m, ux, uy, e_el[i], e_art[i]);
      if (!m.closure_owned.empty() && m.closure_owned[static_cast<std::size_t>(i)])
        e_el[i] = 0.0;  // the closure's
    }
  }
}

/// Stabiliser energy density (x 2) of the dispersion-free stabiliser: sum_j w R^T P R.
template <bool Nonlinear>
void stabiliser_energy_pass_df(const HpmModel& m, const double* ux, const double* uy,
                               double* e_st) {
  const SymmetricStencil sym(m.stencil);
  const double h = m.spacing(), w1 = m.stencil.w[4], w2 = m.stencil.w[7];
  const auto n_runs = static_cast<std::ptrdiff_t>(m.runs.size());
  const auto n_irr = static_cast<std::ptrdiff_t>(m.irregular.size());
  const double* al = m.st_axis_l.data();
  const double* at = m.st_axis_t.data();
  const double* dl = m.st_diag_l.data();
  const double* dt = m.st_diag_t.data();
#pragma omp parallel
  {
    flush_subnormals_to_zero();
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t r = 0; r < n_runs; ++r) {
      const RegularRun run = m.runs[static_cast<std::size_t>(r)];
      const RunOffsets o(run);
#pragma omp simd
      for (std::ptrdiff_t i = run.begin; i < run.end; ++i) {
        Grad g;
        stencil_gradient(ux, i, o, sym, g.xx, g.xy);
        stencil_gradient(uy, i, o, sym, g.yx, g.yy);
        const double uxi = ux[i], uyi = uy[i];
        double e = 0.0;
        auto pair = [&](std::ptrdiff_t k, double dx, double dy, double w, double kl, double kt,
                        double nx, double ny) {
          const double rx = (ux[i + k] - uxi) - h * (g.xx * dx + g.xy * dy);
          const double ry = (uy[i + k] - uyi) - h * (g.yx * dx + g.yy * dy);
          double px, py;
          apply_pair_matrix(kl, kt, nx, ny, rx, ry, px, py);
          e += w * (rx * px + ry * py);
        };
        const double kla = al[i], kta = at[i], kld = dl[i], ktd = dt[i];
        pair(o.e, 1, 0, w1, kla, kta, 1, 0);
        pair(o.w, -1, 0, w1, kla, kta, 1, 0);
        pair(o.n, 0, 1, w1, kla, kta, 0, 1);
        pair(o.s, 0, -1, w1, kla, kta, 0, 1);
        pair(o.ne, 1, 1, w2, kld, ktd, kInvSqrt2, kInvSqrt2);
        pair(o.sw, -1, -1, w2, kld, ktd, kInvSqrt2, kInvSqrt2);
        pair(o.nw, -1, 1, w2, kld, ktd, -kInvSqrt2, kInvSqrt2);
        pair(o.se, 1, -1, w2, kld, ktd, -kInvSqrt2, kInvSqrt2);
        e_st[i] = e;
      }
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t p = 0; p < n_irr; ++p) {
      const auto pp = static_cast<std::size_t>(p);
      const std::ptrdiff_t i = m.irregular[pp];
      const PairNeighbours nb{m, m.pair_begin[pp], m.pair_begin[pp + 1]};
      const Grad g = gradient_at(i, nb, ux, uy);
      double e = 0.0;
      for (std::int64_t q = nb.begin; q < nb.end; ++q) {
        const auto qq = static_cast<std::size_t>(q);
        const auto j = static_cast<std::ptrdiff_t>(m.pair_j[qq]);
        const double w = m.pair_w[qq];
        const double r0x = m.pair_wrx[qq] / w, r0y = m.pair_wry[qq] / w;
        const double rx = (ux[j] - ux[i]) - (g.xx * r0x + g.xy * r0y);
        const double ry = (uy[j] - uy[i]) - (g.yx * r0x + g.yy * r0y);
        e += w * (rx * (m.pair_pxx[qq] * rx + m.pair_pxy[qq] * ry) +
                  ry * (m.pair_pxy[qq] * rx + m.pair_pyy[qq] * ry));
      }
      e_st[i] = e;
    }
  }
}

}  // namespace

void HpmScratch::prepare(const HpmModel& m) {
  if (mxx.size() != m.size()) resize(m.size());
  if (m.dispersion_free() && hxx.size() != m.size()) {
    hxx.resize(m.size());
    hxy.resize(m.size());
    hyx.resize(m.size());
    hyy.resize(m.size());
  }
}

void internal_acceleration(const HpmModel& m, const double* ux, const double* uy, double* ax,
                           double* ay, double* vx, double* vy, double half_dt, HpmScratch& s,
                           Strain strain, const ActiveWork* active) {
  s.prepare(m);
  const PassWork work(m, active);
  if (m.dispersion_free()) {
    if (use_nonlinear(m, strain))
      stress_pass_df<true>(m, ux, uy, s, work);
    else
      stress_pass_df<false>(m, ux, uy, s, work);
    force_pass_df(m, ux, uy, s, ax, ay, vx, vy, half_dt, work);
    if (m.closure) m.closure->add_accelerations(ux, uy, m.inv_mass.data(), ax, ay, vx, vy, half_dt);
    return;
  }
  if (use_nonlinear(m, strain))
    stress_pass_dispatch<true>(m, ux, uy, s, work);
  else
    stress_pass_dispatch<false>(m, ux, uy, s, work);
  if (m.artificial_force_enabled())
    force_pass<true>(m, ux, uy, s, ax, ay, vx, vy, half_dt, work);
  else
    force_pass<false>(m, ux, uy, s, ax, ay, vx, vy, half_dt, work);
}

void internal_forces(const HpmModel& m, const std::vector<double>& ux,
                     const std::vector<double>& uy, std::vector<double>& fx,
                     std::vector<double>& fy, Strain strain) {
  const std::size_t n = m.size();
  HpmScratch s;
  fx.assign(n, 0.0);
  fy.assign(n, 0.0);
  internal_acceleration(m, ux.data(), uy.data(), fx.data(), fy.data(), nullptr, nullptr, 0.0, s,
                        strain);
  for (std::size_t i = 0; i < n; ++i) {
    fx[i] /= m.inv_mass[i];
    fy[i] /= m.inv_mass[i];
  }
}

void displacement_gradient(const HpmModel& m, const std::vector<double>& ux,
                           const std::vector<double>& uy, std::vector<double>& hxx,
                           std::vector<double>& hxy, std::vector<double>& hyx,
                           std::vector<double>& hyy) {
  const std::size_t n = m.size();
  hxx.assign(n, 0.0);
  hxy.assign(n, 0.0);
  hyx.assign(n, 0.0);
  hyy.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Gradient2 g = mls_gradient(m, ux.data(), uy.data(), i);
    hxx[i] = g.xx;
    hxy[i] = g.xy;
    hyx[i] = g.yx;
    hyy[i] = g.yy;
  }
}

StrainEnergy strain_energy(const HpmModel& m, const double* ux, const double* uy,
                           HpmScratch& s, Strain strain, const double* nonaffine_weight,
                           std::vector<double>* residual) {
  s.prepare(m);
#ifdef HPMSEIS_MIXED_PRECISION
  s.e_el.resize(m.size());
  s.e_art.resize(m.size());
  s.e_st.resize(m.size());
  double* e_el = s.e_el.data();
  double* e_art = s.e_art.data();
  double* e_st = s.e_st.data();
#else
  double* e_el = s.mxx.data();  // the M arrays are free between steps
  double* e_art = s.mxy.data();
  double* e_st = s.myx.data();
#endif
  if (use_nonlinear(m, strain))
    energy_pass<true>(m, ux, uy, e_el, e_art);
  else
    energy_pass<false>(m, ux, uy, e_el, e_art);
  StrainEnergy e;
  e.elastic = deterministic_sum(m.size(), [&](std::size_t i) { return e_el[i]; });
  if (m.dispersion_free()) {
    if (use_nonlinear(m, strain))
      stabiliser_energy_pass_df<true>(m, ux, uy, e_st);
    else
      stabiliser_energy_pass_df<false>(m, ux, uy, e_st);
    e.artificial = deterministic_sum(m.size(), [&](std::size_t i) { return 0.5 * e_st[i]; });
    if (m.closure) e.elastic += m.closure->energy(ux, uy);
  } else {
    const double* c = m.art_coeff.data();
    e.artificial =
        deterministic_sum(m.size(), [&](std::size_t i) { return 0.5 * c[i] * e_art[i]; });
  }
  if (nonaffine_weight)
    e.nonaffine =
        deterministic_sum(m.size(), [&](std::size_t i) { return nonaffine_weight[i] * e_art[i]; });
  if (residual) residual->assign(e_art, e_art + m.size());
  return e;
}

double kinetic_energy(const HpmModel& m, const double* vx, const double* vy) {
  return deterministic_sum(m.size(), [&](std::size_t i) {
    return 0.5 * (vx[i] * vx[i] + vy[i] * vy[i]) / m.inv_mass[i];
  });
}

}  // namespace hpmseis::solver
