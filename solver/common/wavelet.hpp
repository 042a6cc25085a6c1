#pragma once
// Source time functions s(t) (dimensionless for the analytic ones, peak 1; a user file's values
// are used as they are). t0 is the time of the peak for the Ricker and the Gaussian, the zero
// crossing (the centre) of the Gaussian's first derivative, and a shift of a user file
// (s(t) = file(t - t0)).
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace hpmseis::solver {

enum class WaveletType { ricker, gaussian, gaussian_derivative, sampled };

/// A wavelet given as samples at increasing times (a user file), evaluated by cubic
/// (Catmull-Rom) interpolation between them, zero outside [t.front(), t.back()].
struct SampledWavelet {
  std::string origin;         ///< file name, for banners
  std::vector<double> t, s;   ///< s, value
  double max_frequency = 0.0; ///< highest frequency with >= 1 % of the peak amplitude (Hz)
  double value(double time) const;
};

struct Wavelet {
  Wavelet() = default;
  /// An analytic wavelet.
  Wavelet(WaveletType type_, double f0_, double t0_) : type(type_), f0(f0_), t0(t0_) {}

  WaveletType type = WaveletType::ricker;
  double f0 = 0.0;  ///< centre frequency (Hz); a sampled wavelet's band edge after validation
  double t0 = 0.0;  ///< see the file comment (s)
  std::shared_ptr<const SampledWavelet> samples;  ///< sampled only

  double value(double t) const {
    if (type == WaveletType::sampled) return samples->value(t - t0);
    const double a = M_PI * M_PI * f0 * f0 * (t - t0) * (t - t0);
    if (a > 700.0) return 0.0;  // below 1e-300; also keeps inf * 0 out
    switch (type) {
      case WaveletType::gaussian:  // exp(-pi^2 f0^2 (t - t0)^2)
        return std::exp(-a);
      case WaveletType::gaussian_derivative:
        // d/dt of the Gaussian, scaled to peak 1: -(t - t0) pi f0 sqrt(2e) exp(-a); its
        // extrema +-1 lie at t0 -+ 1 / (sqrt(2) pi f0).
        return -(t - t0) * M_PI * f0 * std::sqrt(2.0 * M_E) * std::exp(-a);
      default:  // Ricker: (1 - 2 pi^2 f0^2 (t - t0)^2) exp(-pi^2 f0^2 (t - t0)^2)
        return (1.0 - 2.0 * a) * std::exp(-a);
    }
  }
  /// Highest frequency with significant energy, used for points-per-wavelength (Hz).
  /// Ricker: 2.5 f0 (the convention of the paper's resolution rule); Gaussian: 2.1 f0 (its
  /// spectrum exp(-f^2/f0^2) is 1.2 % of its peak there); first derivative of the Gaussian:
  /// 2.5 f0 (1.1 %); a file: its own band edge (1 % of its peak spectrum).
  double max_frequency() const {
    switch (type) {
      case WaveletType::gaussian: return 2.1 * f0;
      case WaveletType::sampled: return samples->max_frequency;
      default: return 2.5 * f0;
    }
  }
  /// "Ricker f0 50 Hz, t0 0.024 s" and the like, for banners.
  std::string describe() const;
};

/// "ricker", "gaussian", "gaussian_derivative", "file".
const char* wavelet_name(WaveletType t);

/// Reads a two-column file (time in s, value; '#' comments, an optional header line, commas or
/// blanks), checks it (at least 4 samples, increasing times, finite values, starts and ends
/// at rest) and finds its band edge from the spectrum. InputError names the file and line.
std::shared_ptr<const SampledWavelet> read_wavelet_file(const std::string& path);

}  // namespace hpmseis::solver
