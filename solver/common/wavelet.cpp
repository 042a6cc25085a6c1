#include "solver/common/wavelet.hpp"

#include <algorithm>
#include <complex>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::solver {
namespace {

/// In-place radix-2 FFT (size a power of two), forward sign e^{-i w t}.
void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double ang = -2.0 * M_PI / static_cast<double>(len);
    const std::complex<double> wl(std::cos(ang), std::sin(ang));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0, 0.0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const std::complex<double> u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
}

}  // namespace

double SampledWavelet::value(double time) const {
  if (!(time >= t.front() && time <= t.back())) return 0.0;
  const std::size_t k1 = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin());
  const std::size_t k = std::min(k1 == 0 ? 0 : k1 - 1, t.size() - 2);
  // Cubic Hermite on [t_k, t_k+1] with Catmull-Rom slopes (one-sided at the ends).
  auto slope = [&](std::size_t i) {
    if (i == 0) return (s[1] - s[0]) / (t[1] - t[0]);
    if (i + 1 == t.size()) return (s[i] - s[i - 1]) / (t[i] - t[i - 1]);
    return (s[i + 1] - s[i - 1]) / (t[i + 1] - t[i - 1]);
  };
  const double h = t[k + 1] - t[k], u = (time - t[k]) / h;
  const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u);
  const double h01 = u * u * (3 - 2 * u), h11 = u * u * (u - 1);
  return h00 * s[k] + h10 * h * slope(k) + h01 * s[k + 1] + h11 * h * slope(k + 1);
}

const char* wavelet_name(WaveletType t) {
  switch (t) {
    case WaveletType::gaussian: return "gaussian";
    case WaveletType::gaussian_derivative: return "gaussian_derivative";
    case WaveletType::sampled: return "file";
    case WaveletType::ricker: break;
  }
  return "ricker";
}

std::string Wavelet::describe() const {
  switch (type) {
    case WaveletType::gaussian:
      return strprintf("Gaussian f0 %s Hz, peak at t0 %s s", num(f0).c_str(), num(t0).c_str());
    case WaveletType::gaussian_derivative:
      return strprintf("first derivative of a Gaussian, f0 %s Hz, centre t0 %s s",
                       num(f0).c_str(), num(t0).c_str());
    case WaveletType::sampled:
      return strprintf("wavelet file %s (%zu samples, %s..%s s, shifted by t0 %s s; band to %s Hz)",
                       samples->origin.c_str(), samples->t.size(), num(samples->t.front()).c_str(),
                       num(samples->t.back()).c_str(), num(t0).c_str(),
                       num(samples->max_frequency).c_str());
    case WaveletType::ricker: break;
  }
  return strprintf("Ricker f0 %s Hz, t0 %s s", num(f0).c_str(), num(t0).c_str());
}

std::shared_ptr<const SampledWavelet> read_wavelet_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the wavelet file; check the path (relative "
                                   "paths are taken from the scene's folder)");
  auto w = std::make_shared<SampledWavelet>();
  w->origin = path;
  std::string line;
  std::size_t lineno = 0;
  bool header_allowed = true;
  while (std::getline(in, line)) {
    ++lineno;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::string a, b, extra;
    if (!(fields >> a)) continue;  // blank
    if (!(fields >> b) || (fields >> extra))
      throw InputError(strprintf("%s:%zu: expected two columns, time (s) and value", path.c_str(), lineno));
    char* end_a = nullptr;
    char* end_b = nullptr;
    const double tv = std::strtod(a.c_str(), &end_a), sv = std::strtod(b.c_str(), &end_b);
    if (*end_a != '\0' || *end_b != '\0') {
      if (header_allowed) {  // one header line such as "t,s"
        header_allowed = false;
        continue;
      }
      throw InputError(strprintf("%s:%zu: '%s %s' is not two numbers (time in s, value)",
                                 path.c_str(), lineno, a.c_str(), b.c_str()));
    }
    header_allowed = false;
    if (!std::isfinite(tv) || !std::isfinite(sv))
      throw InputError(strprintf("%s:%zu: time and value must be finite", path.c_str(), lineno));
    if (!w->t.empty() && !(tv > w->t.back()))
      throw InputError(strprintf("%s:%zu: time %s s is not after the previous %s s; the times "
                                 "must increase",
                                 path.c_str(), lineno, num(tv).c_str(), num(w->t.back()).c_str()));
    w->t.push_back(tv);
    w->s.push_back(sv);
  }
  if (w->t.size() < 4)
    throw InputError(strprintf("%s: %zu sample(s); a wavelet file needs at least 4", path.c_str(), w->t.size()));
  double peak = 0.0;
  for (double v : w->s) peak = std::max(peak, std::fabs(v));
  if (peak == 0.0) throw InputError(path + ": every value is zero: the source would do nothing");
  for (std::size_t k : {std::size_t{0}, w->s.size() - 1})
    if (std::fabs(w->s[k]) > 1e-3 * peak)
      throw InputError(strprintf(
          "%s: the wavelet %s at %s (|s| = %s of its peak %s); it must start and end at rest "
          "(|s| <= 1e-3 of the peak), or the source would switch on or off abruptly; pad it with "
          "zeros",
          path.c_str(), k == 0 ? "starts" : "ends", num(w->t[k]).c_str(),
          num(std::fabs(w->s[k]) / peak).c_str(), num(peak).c_str()));
  // Band edge: the spectrum of the interpolated wavelet on a uniform grid of the finest sample
  // interval (zero-padded to 4x, a power of two), the highest frequency with >= 1 % of its peak.
  double dt = INFINITY;
  for (std::size_t k = 1; k < w->t.size(); ++k) dt = std::min(dt, w->t[k] - w->t[k - 1]);
  const double span = w->t.back() - w->t.front();
  const double n_needed = 4.0 * span / dt + 1.0;
  if (n_needed > 1 << 24)
    throw InputError(strprintf("%s: the samples span %s s at intervals down to %s s: more than "
                               "4 million points; resample the file more evenly",
                               path.c_str(), num(span).c_str(), num(dt).c_str()));
  std::size_t n = 1;
  while (static_cast<double>(n) < n_needed) n <<= 1;
  std::vector<std::complex<double>> spec(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double tk = w->t.front() + static_cast<double>(k) * dt;
    if (tk > w->t.back()) break;
    spec[k] = w->value(tk);
  }
  fft(spec);
  double amax = 0.0;
  for (std::size_t k = 0; k <= n / 2; ++k) amax = std::max(amax, std::abs(spec[k]));
  std::size_t edge = 0;
  for (std::size_t k = 0; k <= n / 2; ++k)
    if (std::abs(spec[k]) >= 0.01 * amax) edge = k;
  w->max_frequency = static_cast<double>(std::max<std::size_t>(edge, 1)) / (static_cast<double>(n) * dt);
  return w;
}

}  // namespace hpmseis::solver
