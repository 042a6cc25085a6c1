#include "postproc/green2d.hpp"

// Exact 2D plane-strain full-space response to a Ricker line force, two ways.
//
// Notation: r = |x_r - x_s| (m), g = (x_r - x_s)/r, d = src.direction, A = src.amplitude
// (N/m), tau_p = r/vp, tau_s = r/vs (s), a = pi^2 f0^2 (1/s^2),
// Ricker s(t) = (1 - 2a(t-t0)^2) exp(-a(t-t0)^2) (dimensionless).
//
// The Green's tensor is isotropic in the frame (g, g_perp), G_ij = g_i g_j G_rr +
// (delta_ij - g_i g_j) G_tt, so both methods compute two scalar traces, the radial response
// (force along g) and the transverse one (force across g), and
//   u = A [ (d.g) g u_rr(t) + (d - (d.g) g) u_tt(t) ],  and the same for v.
//
// Both methods take the wavelet on the whole line (-inf, inf), not cut at t = 0: the
// frequency-domain method cannot represent the cut. With t0 = 1.2/f0 the wavelet is -1.8e-5
// at t = 0; cutting it there (integrating tau only up to t) changes the traces by ~6e-6 (u)
// and ~2.5e-5 (v) relative L2, more than the two methods otherwise differ by.
// Units: SI throughout (m, s, kg, N/m for the line force); u in m, v in m/s.

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <vector>

#include "core/error.hpp"
#include "core/format.hpp"
#include "postproc/gauss_legendre.hpp"
#include "postproc/ricker.hpp"

namespace hpmseis::postproc {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------
// Shared pieces
// ---------------------------------------------------------------------------------------

/// The two scalar responses per unit force amplitude (m per N/m, and m/s per N/m).
struct ScalarTraces {
  std::vector<double> u_radial, u_transverse, v_radial, v_transverse;
  explicit ScalarTraces(std::size_t n)
      : u_radial(n), u_transverse(n), v_radial(n), v_transverse(n) {}
};

// ---------------------------------------------------------------------------------------
// Frequency domain
// ---------------------------------------------------------------------------------------
//
// G_ij(r, w) = i/(4 rho) { delta_ij H0(ks r)/vs^2 - g_i g_j [H0(ks r)/vs^2 - H0(kp r)/vp^2]
//              + (2 g_i g_j - delta_ij)/(w r) [H1(ks r)/vs - H1(kp r)/vp] }   (m^2/N),
// H_n = H_n^(1), k = w/c, time factor e^{-i w t}.  In the (g, g_perp) frame:
//   G_rr = i/(4 rho) { H0(kp r)/vp^2 + [H1(ks r)/vs - H1(kp r)/vp]/(w r) },
//   G_tt = i/(4 rho) { H0(ks r)/vs^2 - [H1(ks r)/vs - H1(kp r)/vp]/(w r) }.
// Ricker spectrum S(w) = int s(t) e^{i w t} dt = sqrt(pi/a) w^2/(2a) exp(-w^2/(4a)) e^{i w t0}.
// u(t) = (1/pi) Re int_0^inf G(w) S(w) e^{-i w t} dw,  v(t): integrand times (-i w).
//
// The integral is the trapezoidal rule on w_k = k dw, k = 1..N (the k = 0 term is zero since
// S ~ w^2). By Poisson summation that is exact for the periodised trace sum_n u(t + n T),
// T = 2 pi/dw, so the only errors are the wrap-around of the late 2D tail (u ~ t^-3 for a
// Ricker) and the cut at w_max, both made negligible below.

/// exp(-w_max^2/(4a)) = exp(-46) ~ 1e-20.
constexpr double kSpectrumExponentCut = 46.0;
/// The discrete sum returns sum_n u(t + n T), T = 2 pi/dw. T = t_max + kTailFactor *
/// (tau_s + t0 + wavelet half width): the copy from t - T is still at rest for every
/// t <= t_max, and the copies from t + T are the 2D tail (~t^-3) at least kTailFactor
/// pulse-times late (doubling the factor changes the traces by < 1e-8 of their peak).
/// T does not scale with t_max alone: the copies only have to come late, not t_max-late.
constexpr double kTailFactor = 80.0;
/// Above this argument the Hankel asymptotic series is accurate to ~1e-17 and far cheaper
/// than libstdc++'s Bessel functions (which iterate ~x times there).
constexpr double kHankelAsymptoticFrom = 25.0;
/// The phasor e^{-i w_k t} is advanced by complex multiplication and reset exactly this
/// often, keeping its rounding drift at the 1e-14 level.
constexpr std::size_t kPhasorReset = 256;
constexpr std::size_t kTimeLanes = 4;
using Lanes = std::array<double, kTimeLanes>;

struct Hankel01 {
  Complex h0, h1;  ///< H0^(1)(x), H1^(1)(x)
};

/// Hankel asymptotic series for large x (DLMF 10.17.5):
///   H_nu(x) ~ sqrt(2/(pi x)) e^{i(x - nu pi/2 - pi/4)} sum_k i^k a_k(nu)/x^k,
///   a_k = a_{k-1} (4 nu^2 - (2k-1)^2)/(8k);  for real x the error is below the first
///   omitted term, ~1e-18 at x = 25 when stopped at the smallest term.
Complex hankel_series_sum(double nu, double x) {
  const double mu = 4.0 * nu * nu;
  Complex sum = 1.0;
  Complex term = 1.0;
  double previous_size = 1.0;
  for (int k = 1; k < 60; ++k) {
    const double odd = 2.0 * k - 1.0;
    term *= Complex(0.0, (mu - odd * odd) / (8.0 * k * x));
    const double size = std::abs(term);
    if (size > previous_size) break;  // the series is asymptotic: stop at its smallest term
    sum += term;
    if (size < 1e-17 * std::abs(sum)) break;
    previous_size = size;
  }
  return sum;
}

Hankel01 hankel01(double x) {
  if (x >= kHankelAsymptoticFrom) {
    const Complex phase = std::polar(std::sqrt(2.0 / (kPi * x)), x - 0.25 * kPi);
    // H1's phase is H0's times e^{-i pi/2} = -i.
    return {phase * hankel_series_sum(0.0, x),
            Complex(0.0, -1.0) * phase * hankel_series_sum(1.0, x)};
  }
  return {Complex(std::cyl_bessel_j(0.0, x), std::cyl_neumann(0.0, x)),
          Complex(std::cyl_bessel_j(1.0, x), std::cyl_neumann(1.0, x))};
}

ScalarTraces frequency_domain_traces(const FullSpaceMedium& medium, const Ricker& wavelet, double r,
                                     const std::vector<double>& times) {
  const double t_max = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
  const double period = t_max + kTailFactor * (r / medium.vs + wavelet.t0 + wavelet.half_width());
  const double dw = 2.0 * kPi / period;
  const double w_max = std::sqrt(4.0 * wavelet.a * kSpectrumExponentCut);
  const std::size_t n_freq = static_cast<std::size_t>(std::ceil(w_max / dw));

  // Per frequency: G(w) |S(w)| dw (the S phase e^{i w t0} goes into the phasor), for the
  // radial and the transverse component, real and imaginary parts kept apart.
  std::vector<double> rr_re(n_freq), rr_im(n_freq), tt_re(n_freq), tt_im(n_freq), w_k(n_freq);
  const Complex i_over_4rho(0.0, 0.25 / medium.rho);
  const double spectrum_scale = std::sqrt(kPi / wavelet.a) / (2.0 * wavelet.a);
  for (std::size_t k = 0; k < n_freq; ++k) {
    const double w = static_cast<double>(k + 1) * dw;
    const Hankel01 hp = hankel01(w * r / medium.vp);
    const Hankel01 hs = hankel01(w * r / medium.vs);
    const Complex near = (hs.h1 / medium.vs - hp.h1 / medium.vp) / (w * r);
    const Complex g_rr = i_over_4rho * (hp.h0 / (medium.vp * medium.vp) + near);
    const Complex g_tt = i_over_4rho * (hs.h0 / (medium.vs * medium.vs) - near);
    const double weight = spectrum_scale * w * w * std::exp(-w * w / (4.0 * wavelet.a)) * dw;
    rr_re[k] = weight * g_rr.real();
    rr_im[k] = weight * g_rr.imag();
    tt_re[k] = weight * g_tt.real();
    tt_im[k] = weight * g_tt.imag();
    w_k[k] = w;
  }

  // Four sample times at a time: their phasor recurrences are independent, which keeps the
  // floating-point units busy (one recurrence alone is latency-bound).
  ScalarTraces out(times.size());
  for (std::size_t first = 0; first < times.size(); first += kTimeLanes) {
    const std::size_t lanes = std::min(kTimeLanes, times.size() - first);
    Lanes shifted_t{}, step_re{}, step_im{}, p_re{}, p_im{}, u_rr{}, u_tt{}, v_rr{}, v_tt{};
    for (std::size_t l = 0; l < kTimeLanes; ++l) {
      // e^{i w t0} e^{-i w t}; unused lanes repeat the last time and are not stored.
      shifted_t[l] = times[first + std::min(l, lanes - 1)] - wavelet.t0;
      step_re[l] = std::cos(dw * shifted_t[l]);
      step_im[l] = -std::sin(dw * shifted_t[l]);
    }
    for (std::size_t k0 = 0; k0 < n_freq; k0 += kPhasorReset) {
      for (std::size_t l = 0; l < kTimeLanes; ++l) {  // exact e^{-i w_k0 (t - t0)}
        p_re[l] = std::cos(w_k[k0] * shifted_t[l]);
        p_im[l] = -std::sin(w_k[k0] * shifted_t[l]);
      }
      const std::size_t k_end = std::min(n_freq, k0 + kPhasorReset);
      for (std::size_t k = k0; k < k_end; ++k) {
        for (std::size_t l = 0; l < kTimeLanes; ++l) {
          // Re(G p) for u; Re(-i w G p) = w Im(G p) for v.
          u_rr[l] += rr_re[k] * p_re[l] - rr_im[k] * p_im[l];
          u_tt[l] += tt_re[k] * p_re[l] - tt_im[k] * p_im[l];
          v_rr[l] += w_k[k] * (rr_re[k] * p_im[l] + rr_im[k] * p_re[l]);
          v_tt[l] += w_k[k] * (tt_re[k] * p_im[l] + tt_im[k] * p_re[l]);
          const double next_re = p_re[l] * step_re[l] - p_im[l] * step_im[l];
          p_im[l] = p_re[l] * step_im[l] + p_im[l] * step_re[l];
          p_re[l] = next_re;
        }
      }
    }
    for (std::size_t l = 0; l < lanes; ++l) {
      out.u_radial[first + l] = u_rr[l] / kPi;
      out.u_transverse[first + l] = u_tt[l] / kPi;
      out.v_radial[first + l] = v_rr[l] / kPi;
      out.v_transverse[first + l] = v_tt[l] / kPi;
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Time domain
// ---------------------------------------------------------------------------------------
//
// G_ij(t) = (1/rho) [ delta_ij g_s(t)/vs^2 - d_i d_j (psi_s - psi_p)(r, t) ]   (m^2/(N s)),
//   g_c   = c H(ct - r) / (2 pi sqrt(c^2 t^2 - r^2))          (scalar 2D Green's function),
//   psi_c = (1/2pi) [t acosh(ct/r) - sqrt(t^2 - r^2/c^2)] H(ct - r)   (its double time
//           integral: the 1/w^2 of the frequency form),
// with d_i d_j psi = (delta_ij - g_i g_j) psi'/r + g_i g_j psi'' and (checked by
// differentiation)  psi_c' = -(1/2pi) R_c / r,  psi_c'' = (1/2pi) [1/(c^2 R_c) + R_c/r^2],
// R_c = sqrt(t^2 - tau_c^2) H(t - tau_c).  Hence, with A_c = H/(c^2 R_c) and
// D = (R_s - R_p)/r^2:
//   G_rr = (1/(2 pi rho)) [A_p - D],   G_tt = (1/(2 pi rho)) [A_s + D].
// A_c has an integrable 1/sqrt(t - tau_c) singularity at its front; D is bounded, and for
// t > tau_s it is evaluated as (1/vp^2 - 1/vs^2)/(R_s + R_p), free of the cancellation of
// two growing square roots. (With S = sqrt(c^2 t^2 - r^2) = c R_c these read
// psi_c' = -S/(2 pi c r), psi_c'' = (1/(2 pi c)) [1/S + S/r^2].)
//
// u(t) = int G(tau) s(t - tau) d tau,  v(t) = int G(tau) s'(t - tau) d tau, over
// tau in [tau_p, inf) restricted to where the wavelet is non-negligible. Gauss-Legendre
// panels are anchored at the fronts: the first panel after each front uses tau = tau_c +
// sigma^2 (which turns 1/sqrt(tau - tau_c) d tau into a smooth 2 d sigma / ...), and the
// next ones grow geometrically from the front so that every panel is at least its own width
// away from any singularity, up to a width set by the wavelet.
// The kernel at the nodes does not depend on t, so it is tabulated once per trace.

/// Panel width (in units of 1/f0) once away from the fronts.
constexpr double kPanelWidthPeriods = 0.25;


/// The kernel's quadrature nodes, sorted by tau, with weight * G_rr and weight * G_tt
/// (in units of 1/(2 pi rho); the weight includes the substitution's Jacobian).
struct KernelTable {
  std::vector<double> tau, radial, transverse;
};

class TimeDomainKernel {
 public:
  TimeDomainKernel(const FullSpaceMedium& m, double r)
      : tau_p_(r / m.vp),
        tau_s_(r / m.vs),
        inv_vp2_(1.0 / (m.vp * m.vp)),
        inv_vs2_(1.0 / (m.vs * m.vs)),
        inv_r2_(1.0 / (r * r)) {}

  double tau_p() const { return tau_p_; }
  double tau_s() const { return tau_s_; }

  /// Adds the nodes of one panel [tau_c + lo, tau_c + hi] after the front tau_c (the P front
  /// when s_wave is false, else the S front); `substitute` selects tau = tau_c + sigma^2.
  void add_panel(bool s_wave, double lo, double hi, bool substitute, KernelTable& table) const {
    const GaussRule& rule = gauss_legendre();
    const double front = s_wave ? tau_s_ : tau_p_;
    // Variable x: x = tau - front, or sigma = sqrt(tau - front).
    const double x0 = substitute ? std::sqrt(lo) : lo;
    const double x1 = substitute ? std::sqrt(hi) : hi;
    const double mid = 0.5 * (x0 + x1), half = 0.5 * (x1 - x0);
    for (std::size_t q = 0; q < rule.node.size(); ++q) {
      const double x = mid + half * rule.node[q];
      const double after_front = substitute ? x * x : x;  // tau - front, exact
      const double jacobian = substitute ? 2.0 * x : 1.0;
      const double tau = front + after_front;
      const double after_p = s_wave ? after_front + (tau_s_ - tau_p_) : after_front;
      const double root_p = std::sqrt(after_p * (tau + tau_p_));  // R_p
      const double a_p = inv_vp2_ / root_p;
      double a_s = 0.0, d = -root_p * inv_r2_;
      if (s_wave) {
        const double root_s = std::sqrt(after_front * (tau + tau_s_));  // R_s
        a_s = inv_vs2_ / root_s;
        d = (inv_vp2_ - inv_vs2_) / (root_s + root_p);
      }
      const double w = half * rule.weight[q] * jacobian;
      table.tau.push_back(tau);
      table.radial.push_back(w * (a_p - d));
      table.transverse.push_back(w * (a_s + d));
    }
  }

  /// Panels covering [front, front + length]: a substituted first panel of width `first`,
  /// then widths doubling up to `width`.
  void add_segment(bool s_wave, double length, double first, double width,
                   KernelTable& table) const {
    double lo = 0.0;
    double step = std::min(first, length);
    bool substitute = true;
    while (lo < length) {
      const double hi = std::min(lo + step, length);
      add_panel(s_wave, lo, hi, substitute, table);
      substitute = false;
      lo = hi;
      step = std::min(width, lo);  // each panel starts at least its width after the front
    }
  }

 private:
  double tau_p_, tau_s_, inv_vp2_, inv_vs2_, inv_r2_;
};

ScalarTraces time_domain_traces(const FullSpaceMedium& medium, const Ricker& wavelet, double f0,
                                double r, const std::vector<double>& times) {
  const TimeDomainKernel kernel(medium, r);
  const double tau_p = kernel.tau_p(), tau_s = kernel.tau_s();
  const double half_width = wavelet.half_width();
  const double t_max = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
  const double tau_end = t_max - wavelet.t0 + half_width;  // no wavelet beyond this lag

  ScalarTraces out(times.size());
  if (tau_end <= tau_p) return out;  // nothing arrives within the requested times

  const double width = kPanelWidthPeriods / f0;
  KernelTable table;
  // First panels: at most half the distance to the next singular point, so that sigma
  // (or tau) stays well inside the region where the kernel is analytic: A_p is singular
  // at tau = -tau_p, and behind the S front lies the P front.
  const double p_length = std::min(tau_s, tau_end) - tau_p;
  kernel.add_segment(false, p_length, std::min(width, 0.5 * std::min(tau_p, tau_s - tau_p)), width,
                     table);
  if (tau_end > tau_s)
    kernel.add_segment(true, tau_end - tau_s, std::min(width, 0.5 * (tau_s - tau_p)), width, table);

  const double scale = 1.0 / (2.0 * kPi * medium.rho);
  for (std::size_t it = 0; it < times.size(); ++it) {
    const double t = times[it];
    // Lags tau where s(t - tau) is non-negligible: |t - tau - t0| < half_width.
    const auto first =
        std::lower_bound(table.tau.begin(), table.tau.end(), t - wavelet.t0 - half_width);
    const auto last = std::upper_bound(first, table.tau.end(), t - wavelet.t0 + half_width);
    double u_rr = 0.0, u_tt = 0.0, v_rr = 0.0, v_tt = 0.0;
    for (auto q = static_cast<std::size_t>(first - table.tau.begin()),
              q_end = static_cast<std::size_t>(last - table.tau.begin());
         q < q_end; ++q) {
      const double s = wavelet.value(t - table.tau[q]);
      const double ds = wavelet.derivative(t - table.tau[q]);
      u_rr += table.radial[q] * s;
      u_tt += table.transverse[q] * s;
      v_rr += table.radial[q] * ds;
      v_tt += table.transverse[q] * ds;
    }
    out.u_radial[it] = scale * u_rr;
    out.u_transverse[it] = scale * u_tt;
    out.v_radial[it] = scale * v_rr;
    out.v_transverse[it] = scale * v_tt;
  }
  return out;
}

// ---------------------------------------------------------------------------------------

void check_inputs(const FullSpaceMedium& m, const LineForceRicker& src, double r,
                  const std::vector<double>& times) {
  const auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!finite_positive(m.vp) || !finite_positive(m.vs) || !finite_positive(m.rho))
    throw InputError(
        strprintf("exact full-space solution: vp, vs and rho must be positive "
                  "(got vp = %s, vs = %s, rho = %s)",
                  num(m.vp).c_str(), num(m.vs).c_str(), num(m.rho).c_str()));
  if (!(m.vs < m.vp))
    throw InputError(
        strprintf("exact full-space solution: vs = %s m/s must be below "
                  "vp = %s m/s",
                  num(m.vs).c_str(), num(m.vp).c_str()));
  if (!finite_positive(src.f0) || !std::isfinite(src.t0) || !std::isfinite(src.amplitude) ||
      !std::isfinite(src.direction.x) || !std::isfinite(src.direction.y))
    throw InputError(
        strprintf("exact full-space solution: the source needs f0 > 0 and "
                  "finite t0, amplitude and direction (got f0 = %s, t0 = %s)",
                  num(src.f0).c_str(), num(src.t0).c_str()));
  if (!(r > 0.0) || !std::isfinite(r))
    throw InputError(
        "exact full-space solution: the receiver must not sit on the source "
        "(the 2D line-force response is singular there); move it off by at "
        "least a fraction of a wavelength");
  for (double t : times)
    if (!std::isfinite(t) || t < 0.0)
      throw InputError(
          strprintf("exact full-space solution: sample times must be finite "
                    "and >= 0 (got %s s)",
                    num(t).c_str()));
}

}  // namespace

ExactSeismogram full_space_line_force(const FullSpaceMedium& medium, const LineForceRicker& src,
                                      Vec2 receiver, const std::vector<double>& times,
                                      GreenMethod method) {
  const Vec2 offset = receiver - src.position;
  const double r = norm(offset);
  check_inputs(medium, src, r, times);
  const Vec2 g = (1.0 / r) * offset;
  const Ricker wavelet{kPi * kPi * src.f0 * src.f0, src.t0};

  const ScalarTraces traces = method == GreenMethod::frequency_domain
                                  ? frequency_domain_traces(medium, wavelet, r, times)
                                  : time_domain_traces(medium, wavelet, src.f0, r, times);

  // Force split into its component along g and the rest (across g).
  const Vec2 force = src.amplitude * src.direction;
  const double force_radial = dot(force, g);
  const Vec2 force_transverse = force - force_radial * g;  // N/m

  ExactSeismogram out;
  out.t = times;
  const std::size_t n = times.size();
  out.ux.resize(n);
  out.uy.resize(n);
  out.vx.resize(n);
  out.vy.resize(n);
  const Vec2 along = force_radial * g;
  for (std::size_t k = 0; k < n; ++k) {
    out.ux[k] = along.x * traces.u_radial[k] + force_transverse.x * traces.u_transverse[k];
    out.uy[k] = along.y * traces.u_radial[k] + force_transverse.y * traces.u_transverse[k];
    out.vx[k] = along.x * traces.v_radial[k] + force_transverse.x * traces.v_transverse[k];
    out.vy[k] = along.y * traces.v_radial[k] + force_transverse.y * traces.v_transverse[k];
  }
  return out;
}

ExactSeismogram full_space_moment(const FullSpaceMedium& medium, const MomentRicker& src,
                                  Vec2 receiver, const std::vector<double>& times,
                                  GreenMethod method) {
  ExactSeismogram out;
  out.t = times;
  out.ux.assign(times.size(), 0.0);
  out.uy.assign(times.size(), 0.0);
  out.vx.assign(times.size(), 0.0);
  out.vy.assign(times.size(), 0.0);
  const double d = medium.vs / (200.0 * src.f0);
  // Column k of M is the force whose derivative along e_k the moment's response is:
  // u = sum_k d/dx_s,k [G (M_xk, M_yk)], f'(0) ~ [8 (f(d) - f(-d)) - (f(2d) - f(-2d))] / (12 d).
  const Vec2 columns[2] = {{src.mxx, src.mxy}, {src.mxy, src.myy}};
  const Vec2 axes[2] = {{1.0, 0.0}, {0.0, 1.0}};
  for (int k = 0; k < 2; ++k) {
    const double a = norm(columns[k]);
    if (a == 0.0) continue;
    const Vec2 dir = (1.0 / a) * columns[k];
    const double steps[4] = {d, -d, 2 * d, -2 * d}, coef[4] = {8.0, -8.0, -1.0, 1.0};
    for (int q = 0; q < 4; ++q) {
      const LineForceRicker f{src.position + steps[q] * axes[k], dir, a, src.f0, src.t0};
      const ExactSeismogram e = full_space_line_force(medium, f, receiver, times, method);
      const double c = coef[q] / (12.0 * d);
      for (std::size_t i = 0; i < times.size(); ++i) {
        out.ux[i] += c * e.ux[i];
        out.uy[i] += c * e.uy[i];
        out.vx[i] += c * e.vx[i];
        out.vy[i] += c * e.vy[i];
      }
    }
  }
  return out;
}

}  // namespace hpmseis::postproc
