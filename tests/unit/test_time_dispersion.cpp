// Removal of Stormer-Verlet's time dispersion (postproc/time_dispersion): a single oscillator
// and a spring chain stepped exactly as the solvers step (kick-drift-kick, the force sampled at
// the kicks, v and u recorded at t_n), at coarse time steps, corrected, against their
// time-exact (continuous-time) solutions; the source spectra against the analytic Ricker
// spectrum; the band, the taper and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/error.hpp"
#include "postproc/gauss_legendre.hpp"
#include "postproc/time_dispersion.hpp"

using namespace hpmseis;
using postproc::SourceTimeFunction;
using postproc::TimeDispersionFilter;
using postproc::TraceKind;

namespace {

double ricker(double t, double f0, double t0) {
  const double a = M_PI * M_PI * f0 * f0 * (t - t0) * (t - t0);
  return (1.0 - 2.0 * a) * std::exp(-a);
}

/// The Ricker as the solvers apply it: zero below 1e-17 of its peak (|t - t0| > sqrt(45) /
/// (pi f0)), forces at the kicks (weight 1/2 at t = 0).
SourceTimeFunction ricker_source(double f0, double t0) {
  SourceTimeFunction s;
  s.value = [f0, t0](double t) { return ricker(t, f0, t0); };
  const double half = std::sqrt(45.0) / (M_PI * f0);
  s.t_begin = t0 - half;
  s.t_end = t0 + half;
  return s;
}

struct Traces {
  std::vector<double> t, u, v;
};

/// Modal system q_m'' = -w_m^2 q_m + s(t), observed as y = sum_m c_m q_m (a single oscillator:
/// one mode; a chain: its eigenvectors at the source and the receiver).
struct Modes {
  std::vector<double> omega, coupling;
};

/// Verlet exactly as the solvers do it (solver/hpm/hpm_simulation.cpp step()): a^0 = f(0); per
/// step v += dt/2 a, u += dt v, a = -w^2 u + f(t_{n+1}), v += dt/2 a; samples every
/// `sample_every` steps from t = 0.
/// With `inject`, the source is the paper's velocity injection instead (v += s(t_n) after the
/// closing half kick, from the first step on; apply_point_sources).
Traces verlet(const Modes& m, const SourceTimeFunction& s, double dt, std::size_t n_steps,
              int sample_every, bool inject = false) {
  const std::size_t n_modes = m.omega.size();
  std::vector<double> q(n_modes, 0.0), p(n_modes, 0.0), a(n_modes);
  for (std::size_t i = 0; i < n_modes; ++i) a[i] = inject ? 0.0 : s.value(0.0);
  Traces out;
  auto record = [&](double t) {
    double u = 0.0, v = 0.0;
    for (std::size_t i = 0; i < n_modes; ++i) {
      u += m.coupling[i] * q[i];
      v += m.coupling[i] * p[i];
    }
    out.t.push_back(t);
    out.u.push_back(u);
    out.v.push_back(v);
  };
  record(0.0);
  for (std::size_t n = 1; n <= n_steps; ++n) {
    const double t = static_cast<double>(n) * dt, f = s.value(t);
    for (std::size_t i = 0; i < n_modes; ++i) {
      p[i] += 0.5 * dt * a[i];
      q[i] += dt * p[i];
      a[i] = -m.omega[i] * m.omega[i] * q[i] + (inject ? 0.0 : f);
      p[i] += 0.5 * dt * a[i];
      if (inject) p[i] += f;
    }
    if (n % static_cast<std::size_t>(sample_every) == 0) record(t);
  }
  return out;
}

/// The continuous-time solution from rest at t = 0: q(t) = int_0^t sin(w (t - tau)) / w
/// s(tau) dtau = [sin(wt) C(t) - cos(wt) S(t)] / w and q'(t) = cos(wt) C(t) + sin(wt) S(t),
/// C, S = int_0^t {cos, sin}(w tau) s(tau) dtau by 16-point Gauss-Legendre between the sample
/// times (and the support's ends).
Traces exact(const Modes& m, const SourceTimeFunction& s, const std::vector<double>& times) {
  const postproc::GaussRule& g = postproc::gauss_legendre();
  Traces out;
  out.t = times;
  out.u.assign(times.size(), 0.0);
  out.v.assign(times.size(), 0.0);
  const double a = std::max(0.0, s.t_begin), b = s.t_end;
  for (std::size_t i = 0; i < m.omega.size(); ++i) {
    const double w = m.omega[i];
    double c = 0.0, sn = 0.0, t_prev = 0.0;
    for (std::size_t k = 0; k < times.size(); ++k) {
      const double lo = std::max(t_prev, a), hi = std::min(times[k], b);
      if (hi > lo) {
        const int panels = static_cast<int>(std::ceil((hi - lo) * std::max(w, 1.0 / (b - a) * 40.0) / 2.0)) + 1;
        const double h = (hi - lo) / panels;
        for (int p = 0; p < panels; ++p)
          for (int q = 0; q < postproc::kGaussOrder; ++q) {
            const double tau = lo + (p + 0.5) * h + 0.5 * h * g.node[static_cast<std::size_t>(q)];
            const double ws = 0.5 * h * g.weight[static_cast<std::size_t>(q)] * s.value(tau);
            c += ws * std::cos(w * tau);
            sn += ws * std::sin(w * tau);
          }
      }
      t_prev = times[k];
      const double t = times[k];
      out.u[k] += m.coupling[i] * (std::sin(w * t) * c - std::cos(w * t) * sn) / w;
      out.v[k] += m.coupling[i] * (std::cos(w * t) * c + std::sin(w * t) * sn);
    }
  }
  return out;
}

/// ||a - b|| / ||b|| over the samples with t <= t_max.
double misfit(const std::vector<double>& t, const std::vector<double>& a,
              const std::vector<double>& b, double t_max) {
  double d = 0.0, r = 0.0;
  for (std::size_t k = 0; k < t.size() && t[k] <= t_max + 1e-12; ++k) {
    d += (a[k] - b[k]) * (a[k] - b[k]);
    r += b[k] * b[k];
  }
  return std::sqrt(d / r);
}

/// A fixed-end chain of n unit masses and unit springs (c = h = 1): modes
/// phi_m(j) = sqrt(2 / (n + 1)) sin(m pi j / (n + 1)), w_m = 2 sin(m pi / (2 (n + 1))); force at
/// node `src`, receiver at node `rec`.
Modes chain(int n, int src, int rec) {
  Modes m;
  for (int k = 1; k <= n; ++k) {
    const double x = M_PI * k / (n + 1.0);
    m.omega.push_back(2.0 * std::sin(0.5 * x));
    m.coupling.push_back(2.0 / (n + 1.0) * std::sin(x * src) * std::sin(x * rec));
  }
  return m;
}

struct Result {
  double raw_u, raw_v, corrected_u, corrected_v;
};

Result measure(const Modes& modes, const SourceTimeFunction& s, double dt, std::size_t n_steps,
               int sample_every, double t_max, const char* what) {
  const Traces num = verlet(modes, s, dt, n_steps, sample_every);
  const Traces ex = exact(modes, s, num.t);
  const TimeDispersionFilter filter =
      TimeDispersionFilter::for_source(dt, sample_every, num.t.size(), s);
  const auto c = filter.apply({&num.u, &num.v}, {TraceKind::displacement, TraceKind::velocity});
  const Result r{misfit(num.t, num.u, ex.u, t_max), misfit(num.t, num.v, ex.v, t_max),
                 misfit(num.t, c[0], ex.u, t_max), misfit(num.t, c[1], ex.v, t_max)};
  std::printf("%s: raw misfit u %.3e v %.3e, corrected u %.3e v %.3e (band %.3g Hz)\n", what,
              r.raw_u, r.raw_v, r.corrected_u, r.corrected_v, filter.band().end / (2 * M_PI));
  return r;
}

}  // namespace

TEST(TimeDispersion, ContinuousAndDiscreteSpectraOfARicker) {
  // F(W) = (2 / sqrt(pi)) f^2 / f0^3 exp(-f^2 / f0^2) e^{-i W t0} (f = W / 2 pi) for the whole
  // wavelet, and the sampled sum is the same to aliasing, which is nil at dt = 1 / (40 f0).
  // t0 = 2.5 / f0 puts the part cut off at t = 0 below 1e-25 of the peak.
  const double f0 = 2.0, t0 = 2.5 / f0, dt = 1.0 / (40.0 * f0);
  const SourceTimeFunction s = ricker_source(f0, t0);
  std::vector<double> w;
  for (double f = 0.1 * f0; f <= 4.0 * f0; f += 0.3 * f0) w.push_back(2.0 * M_PI * f);
  const auto fc = postproc::continuous_spectrum(s, w);
  const auto fd = postproc::discrete_spectrum(s, dt, w);
  double worst_c = 0.0, worst_d = 0.0;
  for (std::size_t j = 0; j < w.size(); ++j) {
    const double f = w[j] / (2.0 * M_PI);
    const std::complex<double> ref =
        2.0 / std::sqrt(M_PI) * f * f / (f0 * f0 * f0) * std::exp(-f * f / (f0 * f0)) *
        std::polar(1.0, -w[j] * t0);
    worst_c = std::max(worst_c, std::abs(fc[j] - ref) / std::abs(ref));
    worst_d = std::max(worst_d, std::abs(fd[j] - ref) / std::abs(ref));
  }
  std::printf("Ricker spectrum: quadrature %.2e, sampled sum %.2e (relative, worst)\n", worst_c, worst_d);
  // Measured 6.6e-11 and 3.0e-11 (at 4 f0, where |F| is 1e-6 of its peak: rounding).
  EXPECT_LT(worst_c, 2e-10);
  EXPECT_LT(worst_d, 2e-10);
}

TEST(TimeDispersion, SingleOscillatorAtCoarseSteps) {
  // Ricker f0 = 1 Hz, t0 = 1.5 s; dt = 0.05 s; oscillators at w dt = 0.3 and 0.63 (0.95 and
  // 2 Hz, inside the source band). Verlet rings at w with (2/dt) sin(w dt/2) = W: 0.4 % and
  // 1.7 % too fast, a phase error that grows without bound; corrected, the traces are the
  // time-exact ones. The oscillator rings on when the trace ends (24 s), which disturbs the
  // corrected trace near its end (docs/method.md): compared up to 8 s.
  const double f0 = 1.0, t0 = 1.5, dt = 0.05;
  const SourceTimeFunction s = ricker_source(f0, t0);
  for (double w_dt : {0.3, 0.63}) {
    const Modes one{{w_dt / dt}, {1.0}};
    const Result r = measure(one, s, dt, 480, 1, 8.0,
                             w_dt < 0.5 ? "oscillator w dt 0.3" : "oscillator w dt 0.63");
    // Measured: raw 0.089 / 0.69 (u), corrected u 3.6e-6 / 6.7e-6, v 2.1e-6 / 6.2e-6.
    EXPECT_GT(r.raw_u, w_dt < 0.5 ? 0.08 : 0.6);
    EXPECT_GT(r.raw_v, w_dt < 0.5 ? 0.08 : 0.6);
    EXPECT_LT(r.corrected_u, 1.5e-5);
    EXPECT_LT(r.corrected_v, 1.5e-5);
  }
}

TEST(TimeDispersion, SpringChainPulseAndDecimatedSamples) {
  // A pulse travels 150 nodes along a chain of 600 unit masses (c = h = 1, f0 = 0.04: 10
  // nodes per wavelength at 2.5 f0) stepped at dt = 0.9 (0.9 of the stability limit 2 /
  // w_max = 1): Verlet's error moves it early by a few % of its misfit; corrected, the traces
  // equal the chain's time-exact solution (its strong spatial dispersion included), also when
  // only every 2nd step is recorded.
  const double f0 = 0.04, t0 = 1.5 / f0, dt = 0.9;
  const SourceTimeFunction s = ricker_source(f0, t0);
  const Modes modes = chain(600, 200, 350);
  for (int every : {1, 2}) {
    const Result r = measure(modes, s, dt, 360, every, 324.0,
                             every == 1 ? "chain, every step" : "chain, every 2nd step");
    // Measured: raw 0.106 (u) and 0.181 (v); corrected 6.8e-8 / 3.1e-7 (every step), 7.1e-8 /
    // 3.2e-7 (every 2nd).
    EXPECT_GT(r.raw_u, 0.09);
    EXPECT_GT(r.raw_v, 0.15);
    EXPECT_LT(r.corrected_u, 3e-7);
    EXPECT_LT(r.corrected_v, 1e-6);
  }
}

TEST(TimeDispersion, ContentOutsideTheBandIsKeptAndBadInputRefused) {
  // A 3 Hz wave packet under a 0.3 Hz-centred source band: above the band end, so the
  // correction leaves it as recorded (measured change 8.1e-10 of its peak: the faded mirror
  // image that continues the trace past its end leaks that much of it into the band).
  const double dt = 0.05;
  const SourceTimeFunction s = ricker_source(0.3, 5.0);
  const TimeDispersionFilter f = TimeDispersionFilter::for_source(dt, 1, 400, s);
  ASSERT_LT(f.band().end, 2.0 * M_PI * 2.0);
  std::vector<double> x(400);
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double t = static_cast<double>(k) * dt - 10.0;
    x[k] = std::exp(-t * t / 2.0) * std::sin(2.0 * M_PI * 3.0 * t);
  }
  const std::vector<double> y = f.apply(x, TraceKind::velocity);
  double worst = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) worst = std::max(worst, std::fabs(y[k] - x[k]));
  std::printf("out-of-band packet changed by at most %.2e (peak 1)\n", worst);
  EXPECT_LT(worst, 3e-9);

  EXPECT_THROW(TimeDispersionFilter::for_source(dt, 0, 400, s), InputError);
  EXPECT_THROW(TimeDispersionFilter::for_source(0.0, 1, 400, s), InputError);
  EXPECT_THROW(TimeDispersionFilter::for_source(dt, 1, 1, s), InputError);
  // A band past what Verlet carries (2 / dt), or past the sampling's Nyquist after warping.
  postproc::TimeDispersionBand beyond{10.0, 2.5 / dt};
  EXPECT_THROW(TimeDispersionFilter(dt, 1, 400, [](double) { return std::complex<double>(1.0); }, beyond),
               InputError);
  postproc::TimeDispersionBand nyquist{10.0, 0.9 * M_PI / (4 * dt) * 1.2};
  EXPECT_THROW(TimeDispersionFilter(dt, 4, 400, [](double) { return std::complex<double>(1.0); }, nyquist),
               InputError);
  SourceTimeFunction silent = s;
  silent.value = [](double) { return 0.0; };
  EXPECT_THROW(TimeDispersionFilter::for_source(dt, 1, 400, silent), InputError);
  const std::vector<double> short_trace(300, 0.0);
  EXPECT_THROW(f.apply(short_trace, TraceKind::displacement), InputError);
}

TEST(TimeDispersion, VelocityInjectionIsTheForceSDividedByDt) {
  // The paper's injection v += s(t_n) (from step 1 on) is Verlet driven by the force s(t_n) / dt
  // with no share at t = 0 (SourceTimeFunction::first_weight = 0): corrected, the chain's trace
  // is the time-exact answer to the force s(t) / dt.
  const double f0 = 0.04, t0 = 1.5 / f0, dt = 0.9;
  SourceTimeFunction s = ricker_source(f0, t0);
  s.first_weight = 0.0;
  const Modes modes = chain(600, 200, 350);
  const Traces num = verlet(modes, s, dt, 360, 1, true);
  SourceTimeFunction force = s;
  force.value = [f0, t0, dt](double t) { return ricker(t, f0, t0) / dt; };
  const Traces ex = exact(modes, force, num.t);
  const TimeDispersionFilter filter = TimeDispersionFilter::for_source(dt, 1, num.t.size(), s);
  const auto c = filter.apply({&num.u, &num.v}, {TraceKind::displacement, TraceKind::velocity});
  const double raw = misfit(num.t, num.v, ex.v, 324.0), corrected = misfit(num.t, c[1], ex.v, 324.0);
  const double corrected_u = misfit(num.t, c[0], ex.u, 324.0);
  std::printf("velocity injection: raw misfit v %.3e, corrected v %.3e u %.3e\n", raw, corrected,
              corrected_u);
  // Measured: raw 0.181, corrected v 3.1e-7, u 6.8e-8 (as the force's).
  EXPECT_GT(raw, 0.15);
  EXPECT_LT(corrected, 1e-6);
  EXPECT_LT(corrected_u, 3e-7);
}

TEST(TimeDispersion, TheEndOfATraceAndTheBand) {
  // The oscillator (w dt = 0.63) rings on past the end of its trace: the corrected trace is
  // disturbed near the end only, compared up to 8 s: 12 s, 24 s and 48 s long traces.
  const double f0 = 1.0, dt = 0.05;
  const SourceTimeFunction s = ricker_source(f0, 1.5);
  const Modes one{{0.63 / dt}, {1.0}};
  double last = 1.0;
  const double want[3] = {1.5e-4, 6.7e-6, 6.6e-7};  // measured corrected u misfits
  int i = 0;
  for (std::size_t steps : {240, 480, 960}) {
    const Result r = measure(one, s, dt, steps, 1, 8.0, "oscillator, end of the trace");
    EXPECT_LT(r.corrected_u, 2.0 * want[i]) << steps << " steps";
    EXPECT_LT(r.corrected_u, 0.2 * last) << "the disturbance must fall off away from the end";
    last = r.corrected_u;
    ++i;
  }
  // The band of a Ricker (f0 = 20 Hz, dt = 4.4e-4 s as in the full-space verification): full
  // correction up to where its spectrum is 1e-5 of its peak (measured 3.92 f0), the taper to
  // where the recorded one |F_d(w(W))| is 1e-8 (4.74 f0); cut at t = 0 with t0 = 1.2 / f0 (a
  // jump of 1.9e-5 of its peak) it stays above 1e-8 far up, and the taper ends at 1.5 x 3.9 f0
  // (measured 3.94 f0 and 5.90 f0).
  const double f = 20.0, step = 4.4e-4;
  for (double t0 : {2.5 / f, 1.2 / f}) {
    const TimeDispersionFilter filter =
        TimeDispersionFilter::for_source(step, 1, 500, ricker_source(f, t0));
    const double start = filter.band().taper_start / (2.0 * M_PI * f);
    const double end = filter.band().end / (2.0 * M_PI * f);
    std::printf("Ricker t0 = %.2f / f0: full correction to %.3f f0, taper to %.3f f0\n", t0 * f,
                start, end);
    EXPECT_NEAR(start, 3.93, 0.03);
    EXPECT_NEAR(end, t0 * f > 2.0 ? 4.74 : 1.5 * start, 0.03);
    EXPECT_FALSE(filter.band().clipped);
  }
}
