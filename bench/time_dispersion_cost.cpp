// Cost of removing the time dispersion (postproc/time_dispersion): the set-up (source spectra,
// band) and the correction of 4 columns of one receiver, for traces of 1e4 and 1e5 samples of a
// 20 Hz Ricker at dt = 1e-4 s. Prints one JSON object per length; docs/method.md cites them.
//
//   time_dispersion_cost [n_samples ...]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "postproc/time_dispersion.hpp"

using namespace hpmseis;

int main(int argc, char** argv) {
  std::vector<std::size_t> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(static_cast<std::size_t>(std::atof(argv[i])));
  if (sizes.empty()) sizes = {10000, 100000};
  const double dt = 1e-4, f0 = 20.0, t0 = 0.06;
  postproc::SourceTimeFunction s;
  s.value = [&](double t) {
    const double a = M_PI * M_PI * f0 * f0 * (t - t0) * (t - t0);
    return (1.0 - 2.0 * a) * std::exp(-a);
  };
  const double half = std::sqrt(45.0) / (M_PI * f0);
  s.t_begin = t0 - half;
  s.t_end = t0 + half;
  using clock = std::chrono::steady_clock;
  for (std::size_t n : sizes) {
    const auto c0 = clock::now();
    const postproc::TimeDispersionFilter f = postproc::TimeDispersionFilter::for_source(dt, 1, n, s);
    const auto c1 = clock::now();
    std::vector<double> x(n);
    for (std::size_t k = 0; k < n; ++k) x[k] = std::sin(0.01 * k) * std::exp(-1e-7 * k);
    const auto y = f.apply({&x, &x, &x, &x},
                           {postproc::TraceKind::velocity, postproc::TraceKind::velocity,
                            postproc::TraceKind::displacement, postproc::TraceKind::displacement});
    const auto c2 = clock::now();
    std::printf("{\"n_samples\": %zu, \"band_hz\": %.4g, \"setup_seconds\": %.3f, "
                "\"apply_4_columns_seconds\": %.3f, \"check\": %.6g}\n",
                n, f.band().end / (2.0 * M_PI), std::chrono::duration<double>(c1 - c0).count(),
                std::chrono::duration<double>(c2 - c1).count(), y[0][n / 2]);
  }
  return 0;
}
