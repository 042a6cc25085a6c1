#pragma once
// Removal of Stormer-Verlet's time dispersion from seismograms after the run (the inverse
// time-dispersion transform of Koene, Robertsson, Broggini & Andersson 2018, GJI 213:169).
//
// Every solver steps M u'' = -K u + f(t) with kick-drift-kick Verlet, the force sampled at the
// kicks, t_n = n dt: u^{n+1} - 2 u^n + u^{n-1} = dt^2 M^-1 (-K u^n + f^n). With the spectra
// X_d(w) = dt sum_n x^n e^{-i w n dt} this is U_d(w) = G(w~) F_d(w), w~ = (2/dt) sin(w dt / 2),
// G(W) = (K - W^2 M)^-1 the transfer function of the space-discrete system exact in time; the
// time-exact solution is U(W) = G(W) F(W), F(W) = int_0^inf f(t) e^{-i W t} dt. Setting w~ = W,
// i.e. evaluating the recorded spectrum at the warped frequency w(W) = (2/dt) asin(W dt / 2)
// (W < 2/dt), gives
//     U(W) = U_d(w(W)) F(W) / F_d(w(W))                       (displacement-like columns)
//     V(W) = V_d(w(W)) F(W) / F_d(w(W)) / cos(w(W) dt / 2)     (the synchronised velocity)
// for any K: the correction needs only dt and the source wavelet, provided every source shares
// one time function s(t) (any amplitude, direction, position). "Displacement-like" is every
// recorded quantity that is a fixed linear function of u^n: displacement, strain, pressure and
// the method's acceleration a^n = (u^{n+1} - 2 u^n + u^{n-1}) / dt^2. The velocity the solvers
// record is v^n = v^{n-1/2} + (dt/2) a^n = (u^{n+1} - u^{n-1}) / (2 dt), whose symbol
// i sin(w dt) / dt = i W cos(w dt / 2) gives the extra 1/cos.
//
// Numerics (docs/method.md, "Removing the time dispersion"): the trace is continued past its
// end by its faded mirror image and zero-padded to a power of two at least twice as long; on
// that frequency grid the recorded spectrum at the warped frequencies is a direct DFT of the
// samples (exact to rounding, no interpolation), the rest FFTs. The corrected trace is the
// recorded one plus the inverse DFT of w(W) [U_corrected(W) - U_d(W)], so that the content
// outside the correction band (where the source spectrum is below 1e-8 of its peak, or above
// 0.95 of what the sampling and Verlet can represent) is left exactly as recorded. w(W) = 1
// up to where min(|F(W)|, |F_d(w(W))|) falls below 1e-5 of the peak of |F| (above its peak
// frequency) and goes to 0 by a half cosine where it falls below 1e-8 (at most 1.5 times that
// edge). Cost: O(n_samples x n_band_frequencies) per column.
#include <complex>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace hpmseis::postproc {

/// How a recorded column transforms (see the file comment).
enum class TraceKind {
  displacement,  ///< any fixed linear function of u^n: u, strain, pressure, the acceleration a^n
  velocity       ///< the synchronised v^n = (u^{n+1} - u^{n-1}) / (2 dt)
};

/// The source time function as the run applied it: s(t_n) at t_n = n dt, n >= 0.
struct SourceTimeFunction {
  std::function<double(double)> value;  ///< s(t)
  /// s(t) = 0 (to rounding) outside [t_begin, t_end] (s); the part before t = 0 is not applied.
  double t_begin = 0.0, t_end = 0.0;
  /// Times where s is not smooth (a sampled wavelet's samples), for the quadrature of F.
  std::vector<double> breaks;
  /// The weight of s(0) in the run's recursion: 1/2 for forces and moments (applied at the
  /// opening half kick of the first step), 0 for the velocity injection (first at step 1).
  double first_weight = 0.5;
};

/// F(W) = int_0^inf s(t) e^{-i W t} dt for each W (rad/s): composite 16-point Gauss-Legendre
/// between the breaks, panels of at most 4 / max|W| s (relative accuracy ~1e-13).
std::vector<std::complex<double>> continuous_spectrum(const SourceTimeFunction& s,
                                                      const std::vector<double>& omegas);

/// F_d(w) = dt [first_weight s(0) + sum_{n >= 1} s(n dt) e^{-i w n dt}] for each w (rad/s).
std::vector<std::complex<double>> discrete_spectrum(const SourceTimeFunction& s, double dt,
                                                    const std::vector<double>& omegas);

/// The frequency w of the recorded trace that carries the time-exact frequency W:
/// (2/dt) asin(W dt / 2), for 0 <= W <= 2/dt.
double verlet_frequency(double omega_exact, double dt);

/// Where the correction acts (rad/s).
struct TimeDispersionBand {
  double taper_start = 0.0;  ///< the full correction up to here
  double end = 0.0;          ///< none from here on (the recorded content is kept)
  /// The source band (|F| >= 1e-5 of its peak) reaches past what the trace can represent
  /// (0.95 of 2/dt, or of the sampling's Nyquist after warping): the band ends there, where
  /// |F| is `clip_level` of its peak (the content beyond is kept uncorrected).
  bool clipped = false;
  double clip_level = 0.0;
};

/// The correction for traces of one length and sampling (the frequency grid, the source factor
/// R(W) = F(W) / F_d(w(W)) and the taper computed once, applied to any number of columns).
class TimeDispersionFilter {
 public:
  using Ratio = std::function<std::complex<double>(double omega_exact)>;

  /// Traces of `n_samples` samples at t_k = k sample_every dt (t_0 = 0); `ratio` is
  /// F(W) / F_d(w(W)), evaluated on the grid inside `band`. Throws InputError for bad sizes
  /// or a band beyond 2/dt or beyond the sampling's Nyquist after warping.
  TimeDispersionFilter(double dt, int sample_every, std::size_t n_samples, const Ratio& ratio,
                       TimeDispersionBand band);

  /// The ratio and band from the source time function, computed numerically (F by quadrature,
  /// F_d by its sum; the band as the file comment says). Below the peak frequency where |F| is
  /// under 1e-5 of its peak (a Ricker's W -> 0, where both spectra vanish and R -> 1) R is
  /// taken as 1.
  static TimeDispersionFilter for_source(double dt, int sample_every, std::size_t n_samples,
                                         const SourceTimeFunction& s);

  /// Corrects the columns (each of n_samples values) of one receiver; the result is in the same
  /// order. Deterministic for any thread count. Cost: FFTs on the grid, and direct sums at the
  /// warped frequencies, O(n_samples x n_band) (measured on 2 shared cores: 4 columns of
  /// 10^4 samples 0.12 s, of 10^5 samples 3.6 s, for a 20 Hz Ricker at dt = 1e-4 s).
  std::vector<std::vector<double>> apply(const std::vector<const std::vector<double>*>& columns,
                                         const std::vector<TraceKind>& kinds) const;
  std::vector<double> apply(const std::vector<double>& trace, TraceKind kind) const;

  const TimeDispersionBand& band() const { return band_; }
  double dt() const { return dt_; }
  int sample_every() const { return sample_every_; }
  std::size_t n_samples() const { return n_; }
  /// "corrected up to 250 Hz (taper from 196 Hz) ..." for file headers and logs.
  std::string describe() const;

 private:
  double dt_ = 0.0;
  int sample_every_ = 1;
  std::size_t n_ = 0, n_padded_ = 0;
  TimeDispersionBand band_;
  // Grid W_j = 2 pi j / (n_padded dt_sample), j = 0 .. factor_.size() - 1 (those below band end).
  std::vector<double> warped_;  ///< w(W_j) (rad/s)
  std::vector<double> weight_;  ///< taper w(W_j)
  std::vector<std::complex<double>> factor_;  ///< w(W_j) R(W_j) (displacement-like)
  std::vector<double> velocity_factor_;       ///< 1 / cos(w(W_j) dt / 2)
};

/// One trace on its own: TimeDispersionFilter::for_source(...).apply(trace, kind).
std::vector<double> remove_time_dispersion(const std::vector<double>& trace, double dt,
                                           int sample_every, const SourceTimeFunction& s,
                                           TraceKind kind);

}  // namespace hpmseis::postproc
