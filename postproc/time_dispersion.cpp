#include "postproc/time_dispersion.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/format.hpp"
#include "postproc/gauss_legendre.hpp"

namespace hpmseis::postproc {
namespace {

using cplx = std::complex<double>;

/// Block length of the phasor tables: e^{-i theta k} = e^{-i theta k0} e^{-i theta m},
/// k = k0 + m, both factors from sin/cos directly (no recurrence, so no drift).
constexpr std::size_t kBlock = 64;

/// sum_k x_c[k] e^{-i theta k}, k = 0 .. n-1, for every column c (real data).
void dft_at(const std::vector<const double*>& x, std::size_t n, double theta, cplx* out) {
  double re[kBlock], im[kBlock];
  for (std::size_t m = 0; m < kBlock; ++m) {
    re[m] = std::cos(theta * static_cast<double>(m));
    im[m] = -std::sin(theta * static_cast<double>(m));
  }
  for (std::size_t c = 0; c < x.size(); ++c) out[c] = 0.0;
  for (std::size_t k0 = 0; k0 < n; k0 += kBlock) {
    const cplx base = std::polar(1.0, -theta * static_cast<double>(k0));
    const std::size_t m_end = std::min(kBlock, n - k0);
    for (std::size_t c = 0; c < x.size(); ++c) {
      const double* v = x[c] + k0;
      double sr = 0.0, si = 0.0;
#pragma omp simd reduction(+ : sr, si)
      for (std::size_t m = 0; m < m_end; ++m) {
        sr += v[m] * re[m];
        si += v[m] * im[m];
      }
      out[c] += base * cplx(sr, si);
    }
  }
}

/// The largest time-exact frequency a trace of this sampling can carry after warping: 0.95 of
/// Verlet's 2/dt, and the W whose warped w is 0.95 of the sampling's Nyquist pi / (M dt).
double frequency_cap(double dt, int sample_every) {
  const double nyquist_warped = 0.95 * M_PI / (sample_every * dt);
  return (2.0 / dt) * std::min(0.95, std::sin(0.5 * nyquist_warped * dt));
}

/// The trace is continued past its end by its mirror image u(T + tau) = u(T - tau), faded out
/// by a smooth step over half the trace's length: a trace that ends while the waves still pass
/// would otherwise end in a jump, whose broadband content the correction moves (in the band)
/// or keeps (above it) differently, which spoiled the last ~30 ms of a 20 Hz trace (HPM full
/// space of tests/verification/test_time_dispersion.cpp against dt/8 over the whole 0.2 s:
/// 3.2e-3 with zero padding, 2.9e-4 with the mirror image; docs/method.md).
std::size_t extension_length(std::size_t n) { return (n + 1) / 2; }
/// The DFT length: the continued trace zero-padded to at least twice its length, a power of
/// two (the FFT's).
std::size_t padded_length(std::size_t n) {
  std::size_t p = 1;
  while (p < 2 * (n + extension_length(n))) p <<= 1;
  return p;
}

/// In-place radix-2 FFT of a (size a power of two), a_j <- sum_k a_k e^{-2 pi i jk / N}, with
/// the twiddles e^{-2 pi i k / N} from sin/cos (no recurrence).
void fft(std::vector<cplx>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  std::vector<cplx> tw(n / 2);
  for (std::size_t k = 0; k < n / 2; ++k)
    tw[k] = std::polar(1.0, -2.0 * M_PI * static_cast<double>(k) / static_cast<double>(n));
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t stride = n / len, half = len / 2;
    for (std::size_t i = 0; i < n; i += len)
      for (std::size_t k = 0; k < half; ++k) {
        const cplx u = a[i + k], v = a[i + k + half] * tw[k * stride];
        a[i + k] = u + v;
        a[i + k + half] = u - v;
      }
  }
}

/// 1 at x <= 0 to 0 at x >= 1 with every derivative 0 at both ends.
double fade(double x) {
  if (x <= 0.0) return 1.0;
  if (x >= 1.0) return 0.0;
  const double a = std::exp(-1.0 / x), b = std::exp(-1.0 / (1.0 - x));
  return b / (a + b);
}

/// Half-cosine taper: 1 up to `start`, 0 from `end` on.
double taper(double omega, const TimeDispersionBand& b) {
  if (omega <= b.taper_start) return 1.0;
  if (omega >= b.end) return 0.0;
  return 0.5 * (1.0 + std::cos(M_PI * (omega - b.taper_start) / (b.end - b.taper_start)));
}

}  // namespace

double verlet_frequency(double omega_exact, double dt) {
  const double x = 0.5 * omega_exact * dt;
  if (!(x >= 0.0 && x <= 1.0))
    throw InputError(strprintf("verlet_frequency: W = %s rad/s lies outside [0, 2/dt = %s rad/s]",
                               num(omega_exact).c_str(), num(2.0 / dt).c_str()));
  return 2.0 / dt * std::asin(x);
}

std::vector<cplx> continuous_spectrum(const SourceTimeFunction& s,
                                      const std::vector<double>& omegas) {
  std::vector<cplx> out(omegas.size(), 0.0);
  const double a = std::max(0.0, s.t_begin), b = s.t_end;
  if (!(b > a)) return out;
  double w_max = 0.0;
  for (double w : omegas) w_max = std::max(w_max, std::fabs(w));
  // Panels short enough for e^{-iWt} (|W| h <= 8: the 16-point rule's error there is below
  // 1e-16) and for s itself (at least 64 over the support).
  double h_max = (b - a) / 64.0;
  if (w_max > 0.0) h_max = std::min(h_max, 8.0 / w_max);
  std::vector<double> edges{a};
  std::vector<double> breaks = s.breaks;
  std::sort(breaks.begin(), breaks.end());
  for (double t : breaks)
    if (t > a && t < b && t > edges.back()) edges.push_back(t);
  edges.push_back(b);
  // Between two breaks: equal panels of length h; node q of a panel at its middle + c_q, so
  // e^{-iWt} = e^{-iW mid} e^{-iW c_q} (16 + one sin/cos per panel and frequency).
  struct Interval {
    double h = 0.0;
    std::vector<double> mid;   ///< panel middles
    std::vector<double> ws;    ///< 16 per panel: Gauss weight x s(node)
  };
  const GaussRule& g = gauss_legendre();
  std::vector<Interval> intervals;
  for (std::size_t e = 0; e + 1 < edges.size(); ++e) {
    const double len = edges[e + 1] - edges[e];
    if (!(len > 0.0)) continue;
    const auto panels = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(len / h_max - 1e-9)));
    Interval iv;
    iv.h = len / static_cast<double>(panels);
    for (std::size_t p = 0; p < panels; ++p) {
      const double mid = edges[e] + (static_cast<double>(p) + 0.5) * iv.h;
      iv.mid.push_back(mid);
      for (int q = 0; q < kGaussOrder; ++q) {
        const auto qq = static_cast<std::size_t>(q);
        iv.ws.push_back(0.5 * iv.h * g.weight[qq] * s.value(mid + 0.5 * iv.h * g.node[qq]));
      }
    }
    intervals.push_back(std::move(iv));
  }
  const auto n_w = static_cast<std::ptrdiff_t>(omegas.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t j = 0; j < n_w; ++j) {
    const double w = omegas[static_cast<std::size_t>(j)];
    cplx sum = 0.0;
    for (const Interval& iv : intervals) {
      double re[kGaussOrder], im[kGaussOrder];
      for (int q = 0; q < kGaussOrder; ++q) {
        const double c = 0.5 * iv.h * g.node[static_cast<std::size_t>(q)];
        re[q] = std::cos(w * c);
        im[q] = -std::sin(w * c);
      }
      for (std::size_t p = 0; p < iv.mid.size(); ++p) {
        const double* v = iv.ws.data() + p * kGaussOrder;
        double sr = 0.0, si = 0.0;
        for (int q = 0; q < kGaussOrder; ++q) {
          sr += v[q] * re[q];
          si += v[q] * im[q];
        }
        sum += std::polar(1.0, -w * iv.mid[p]) * cplx(sr, si);
      }
    }
    out[static_cast<std::size_t>(j)] = sum;
  }
  return out;
}

std::vector<cplx> discrete_spectrum(const SourceTimeFunction& s, double dt,
                                    const std::vector<double>& omegas) {
  std::vector<cplx> out(omegas.size(), 0.0);
  if (!(dt > 0.0)) throw InputError("discrete_spectrum: dt must be > 0");
  const double a = std::max(0.0, s.t_begin), b = s.t_end;
  if (!(b >= a)) return out;
  const auto n0 = static_cast<std::size_t>(std::ceil(a / dt));
  const auto n1 = static_cast<std::size_t>(std::floor(b / dt));
  if (n1 < n0) return out;
  std::vector<double> samples(n1 - n0 + 1);
  for (std::size_t n = n0; n <= n1; ++n)
    samples[n - n0] = s.value(static_cast<double>(n) * dt) * (n == 0 ? s.first_weight : 1.0);
  const std::vector<const double*> cols{samples.data()};
  const auto n_w = static_cast<std::ptrdiff_t>(omegas.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t j = 0; j < n_w; ++j) {
    const double w = omegas[static_cast<std::size_t>(j)];
    cplx sum;
    dft_at(cols, samples.size(), w * dt, &sum);
    out[static_cast<std::size_t>(j)] =
        dt * std::polar(1.0, -w * dt * static_cast<double>(n0)) * sum;
  }
  return out;
}

TimeDispersionFilter::TimeDispersionFilter(double dt, int sample_every, std::size_t n_samples,
                                           const Ratio& ratio, TimeDispersionBand band)
    : dt_(dt), sample_every_(sample_every), n_(n_samples), band_(band) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw InputError("time-dispersion removal: dt = " + num(dt) + " s must be > 0");
  if (sample_every < 1)
    throw InputError("time-dispersion removal: the sample interval must be a whole number >= 1 "
                     "of time steps");
  if (n_samples < 2) throw InputError("time-dispersion removal: a trace needs at least 2 samples");
  const double cap = (2.0 / dt) * std::min(1.0, std::sin(0.5 * M_PI / sample_every));
  if (!(band.end > 0.0) || band.end > cap * (1.0 + 1e-12) || !(band.taper_start <= band.end))
    throw InputError(strprintf(
        "time-dispersion removal: the band [%s, %s] rad/s is empty or reaches past %s rad/s, "
        "the most that Verlet (2/dt) and the sampling (Nyquist %s rad/s after warping) carry",
        num(band.taper_start).c_str(), num(band.end).c_str(), num(cap).c_str(),
        num(M_PI / (sample_every * dt)).c_str()));
  n_padded_ = padded_length(n_samples);
  const double d_omega = 2.0 * M_PI / (static_cast<double>(n_padded_) * sample_every * dt);
  for (std::size_t j = 0;; ++j) {
    const double w = static_cast<double>(j) * d_omega;
    if (!(w < band.end) || 2 * j >= n_padded_) break;
    const double weight = taper(w, band);
    const double x = 0.5 * w * dt;
    warped_.push_back(verlet_frequency(w, dt));
    weight_.push_back(weight);
    factor_.push_back(weight == 0.0 ? cplx(0.0) : weight * ratio(w));
    velocity_factor_.push_back(1.0 / std::sqrt(1.0 - x * x));
  }
}

TimeDispersionFilter TimeDispersionFilter::for_source(double dt, int sample_every,
                                                      std::size_t n_samples,
                                                      const SourceTimeFunction& s) {
  if (!(dt > 0.0) || sample_every < 1 || n_samples < 2)
    return TimeDispersionFilter(dt, sample_every, n_samples, nullptr, {});  // throws
  const std::size_t n_padded = padded_length(n_samples);
  const double d_omega = 2.0 * M_PI / (static_cast<double>(n_padded) * sample_every * dt);
  const double cap = frequency_cap(dt, sample_every);
  // The band from |F| and |F_d| on a grid fine enough for the spectrum of a function that
  // lasts `support` (it varies on the scale 2 pi / support): 8 points per 2 pi / support, and
  // at least 256 below the cap.
  const double support = s.t_end - std::max(0.0, s.t_begin);
  const double d_search =
      support > 0.0 ? std::min(2.0 * M_PI / (8.0 * support), cap / 256.0) : cap / 256.0;
  std::vector<double> search, search_warped;
  for (std::size_t j = 0; static_cast<double>(j) * d_search <= cap; ++j) {
    search.push_back(static_cast<double>(j) * d_search);
    search_warped.push_back(verlet_frequency(search.back(), dt));
  }
  const std::vector<cplx> f = continuous_spectrum(s, search);
  const std::vector<cplx> fd = discrete_spectrum(s, dt, search_warped);
  double peak = 0.0;
  std::size_t j_peak = 0;
  for (std::size_t j = 0; j < f.size(); ++j)
    if (std::abs(f[j]) > peak) {
      peak = std::abs(f[j]);
      j_peak = j;
    }
  if (!(peak > 0.0) || !std::isfinite(peak))
    throw InputError("time-dispersion removal: the source time function has no spectrum below "
                     + num(cap / (2.0 * M_PI)) + " Hz (it is zero, or not finite, for t >= 0)");
  const double omega_peak = search[j_peak];
  // The band: where both the time-exact source spectrum |F(W)| and the recorded one
  // |F_d(w(W))| are at least 1e-5 (full correction) and 1e-8 (taper) of the peak. Requiring
  // the recorded one too keeps R = F / F_d bounded where it would lift what the trace holds
  // besides the source's response (rounding, the end of a trace) far above it.
  std::size_t j_full = j_peak, j_any = j_peak;
  for (std::size_t j = j_peak; j < f.size(); ++j) {
    const double level = std::min(std::abs(f[j]), std::abs(fd[j]));
    if (level >= 1e-5 * peak) j_full = j;
    if (level >= 1e-8 * peak) j_any = j;
  }
  // The taper ends where the level falls below 1e-8, at most 1.5 times the full band's edge:
  // a wavelet cut at t = 0 (a jump of 1e-5 of its peak for a Ricker with t0 = 1.2 / f0) has a
  // spectrum ~ s(0) / W that would stretch the taper far into what the trace holds besides
  // the source's response, for content below 1e-5 of the peak.
  TimeDispersionBand band;
  const double full_edge = std::min(cap, static_cast<double>(j_full + 1) * d_search);
  band.end = std::min({cap, static_cast<double>(j_any + 1) * d_search, 1.5 * full_edge});
  band.taper_start = std::min(full_edge, 0.9 * band.end);
  if (j_full + 1 >= f.size()) {  // the full band reaches the cap
    band.clipped = true;
    band.clip_level = std::abs(f.back()) / peak;
  }
  // R = F(W) / F_d(w(W)) on the trace's grid inside the band. Below the peak where |F| < 1e-5
  // of it (a Ricker's W -> 0: both spectra vanish, R -> 1 + O((W dt)^2), but their computed
  // ratio is dominated by the cut at t = 0) R = 1; in a notch of F_d above, 0.
  std::vector<double> grid, warped;
  for (std::size_t j = 0; static_cast<double>(j) * d_omega < band.end; ++j) {
    grid.push_back(static_cast<double>(j) * d_omega);
    warped.push_back(verlet_frequency(grid.back(), dt));
  }
  const std::vector<cplx> fg = continuous_spectrum(s, grid);
  const std::vector<cplx> fdg = discrete_spectrum(s, dt, warped);
  std::vector<cplx> ratio;
  for (std::size_t j = 0; j < grid.size(); ++j) {
    const bool below = grid[j] < omega_peak;
    ratio.push_back(below && std::abs(fg[j]) < 1e-5 * peak ? cplx(1.0)
                    : std::abs(fdg[j]) < 1e-8 * peak       ? cplx(below ? 1.0 : 0.0)
                                                            : fg[j] / fdg[j]);
  }
  return TimeDispersionFilter(
      dt, sample_every, n_samples,
      [&](double w) {
        const auto j = static_cast<std::size_t>(std::llround(w / d_omega));
        return j < ratio.size() ? ratio[j] : cplx(0.0);
      },
      band);
}

std::vector<std::vector<double>> TimeDispersionFilter::apply(
    const std::vector<const std::vector<double>*>& columns,
    const std::vector<TraceKind>& kinds) const {
  if (kinds.size() != columns.size())
    throw InputError("time-dispersion removal: one kind per column expected");
  // Each column continued by its faded mirror image (extension_length).
  const std::size_t n_ext = extension_length(n_), n_in = n_ + n_ext;
  std::vector<std::vector<double>> continued(columns.size());
  std::vector<const double*> x;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::vector<double>& u = *columns[c];
    if (u.size() != n_)
      throw InputError(strprintf("time-dispersion removal: a column has %zu samples, the filter "
                                 "was set up for %zu",
                                 u.size(), n_));
    continued[c].resize(n_in);
    std::copy(u.begin(), u.end(), continued[c].begin());
    for (std::size_t e = 1; e <= n_ext; ++e)
      continued[c][n_ - 1 + e] =
          u[n_ - 1 - e] * fade(static_cast<double>(e) / static_cast<double>(n_ext));
    x.push_back(continued[c].data());
  }
  const std::size_t n_cols = columns.size(), n_freq = factor_.size();
  const double delta = sample_every_ * dt_;
  // U_d(W_j) on the grid: FFTs of the continued columns zero-padded to n_padded.
  std::vector<std::vector<cplx>> grid_spectrum(n_cols);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t cc = 0; cc < static_cast<std::ptrdiff_t>(n_cols); ++cc) {
    const auto c = static_cast<std::size_t>(cc);
    std::vector<cplx> a(n_padded_, 0.0);
    for (std::size_t k = 0; k < n_in; ++k) a[k] = x[c][k];
    fft(a);
    a.resize(n_freq);
    grid_spectrum[c] = std::move(a);
  }
  // U_d at the warped frequencies by direct sums (exact to rounding; O(n x n_freq)).
  std::vector<std::vector<cplx>> at_warped(n_cols, std::vector<cplx>(n_freq, 0.0));
  const auto n_f = static_cast<std::ptrdiff_t>(n_freq);
#pragma omp parallel
  {
    std::vector<cplx> sums_j(n_cols);
#pragma omp for schedule(dynamic, 4)
    for (std::ptrdiff_t jj = 0; jj < n_f; ++jj) {
      const auto j = static_cast<std::size_t>(jj);
      if (weight_[j] == 0.0) continue;
      dft_at(x, n_in, warped_[j] * delta, sums_j.data());
      for (std::size_t c = 0; c < n_cols; ++c) at_warped[c][j] = sums_j[c];
    }
  }
  // D_c(W_j) = w R [c] U_d(w(W_j)) - w U_d(W_j): the change of the spectrum.
  std::vector<std::vector<cplx>> change(n_cols, std::vector<cplx>(n_freq));
  for (std::size_t c = 0; c < n_cols; ++c)
    for (std::size_t j = 0; j < n_freq; ++j) {
      const cplx f = kinds[c] == TraceKind::velocity ? factor_[j] * velocity_factor_[j] : factor_[j];
      change[c][j] = delta * (f * at_warped[c][j] - weight_[j] * grid_spectrum[c][j]);
    }
  // u_k += (1 / T_p) [D_0 + 2 Re sum_{j >= 1} D_j e^{i W_j t_k}], T_p = n_padded delta: the
  // sum as conj(FFT(conj(D))).
  std::vector<std::vector<double>> out(n_cols);
  const double scale = 2.0 / (static_cast<double>(n_padded_) * delta);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t cc = 0; cc < static_cast<std::ptrdiff_t>(n_cols); ++cc) {
    const auto c = static_cast<std::size_t>(cc);
    std::vector<cplx> a(n_padded_, 0.0);
    for (std::size_t j = 0; j < n_freq; ++j) a[j] = std::conj(change[c][j]);
    if (n_freq > 0) a[0] *= 0.5;
    fft(a);
    out[c] = *columns[c];
    for (std::size_t k = 0; k < n_; ++k) out[c][k] += scale * a[k].real();  // Re conj = Re
  }
  return out;
}

std::vector<double> TimeDispersionFilter::apply(const std::vector<double>& trace,
                                                TraceKind kind) const {
  return apply(std::vector<const std::vector<double>*>{&trace}, std::vector<TraceKind>{kind})
      .front();
}

std::string TimeDispersionFilter::describe() const {
  std::string s = strprintf(
      "Stormer-Verlet time dispersion removed (Koene et al. 2018) for dt = %s s, sample interval "
      "%s s: corrected up to %s Hz (full correction below %s Hz, half-cosine taper between), "
      "the recorded content above kept",
      num(dt_).c_str(), num(sample_every_ * dt_).c_str(), num(band_.end / (2.0 * M_PI)).c_str(),
      num(band_.taper_start / (2.0 * M_PI)).c_str());
  if (band_.clipped)
    s += strprintf("; the source spectrum is still %.2g of its peak there (0.95 of 2/dt or of the "
                   "sampling's Nyquist after warping): its content above is not corrected",
                   band_.clip_level);
  return s;
}

std::vector<double> remove_time_dispersion(const std::vector<double>& trace, double dt,
                                           int sample_every, const SourceTimeFunction& s,
                                           TraceKind kind) {
  return TimeDispersionFilter::for_source(dt, sample_every, trace.size(), s).apply(trace, kind);
}

}  // namespace hpmseis::postproc
