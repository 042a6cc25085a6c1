// Seismic Unix and SAC binary seismograms: file sizes, the SU time axis (whole microseconds,
// cubic resampling and its accuracy on a Ricker wavelet) and the refused inputs. The headers
// are read field by field by the independent reader tests/python/read_su_sac.py.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <stdexcept>

#include "core/error.hpp"
#include "postproc/ricker.hpp"
#include "postproc/seismogram_sac.hpp"
#include "postproc/seismogram_su.hpp"
#include "tests/support/temp_files.hpp"
#include "tests/support/traces.hpp"

using namespace hpmseis;
namespace fs = std::filesystem;
namespace support = hpmseis::testing;

namespace {

constexpr double kPi = 3.14159265358979323846;

postproc::Ricker ricker(double f0) { return {kPi * kPi * f0 * f0, 1.5 / f0}; }

std::vector<double> sampled(const postproc::Ricker& w, double dt, std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = w.value(static_cast<double>(k) * dt);
  return v;
}

postproc::TraceSet receivers(std::size_t count, double dt) {
  postproc::TraceSet set;
  set.method = "hpm";
  set.source = {0.0, -50.0};
  set.dt = dt;
  for (std::size_t r = 0; r < count; ++r) {
    set.names.push_back("R" + std::to_string(r + 1));
    set.positions.push_back({10.0 * static_cast<double>(r), 0.0});
  }
  return set;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <typename T>
T word_at(const std::string& bytes, std::size_t offset) {
  T v;
  std::memcpy(&v, &bytes[offset], sizeof v);
  return v;
}

std::string input_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError thrown)";
}

/// Relative L2 error of resampling a 50 Hz Ricker sampled every dt over `duration` s to the SU
/// interval, against the exact wavelet at the new sample times.
double su_resampling_error(double dt, double duration) {
  const postproc::Ricker w = ricker(50.0);
  const auto n = static_cast<std::size_t>(duration / dt) + 1;
  const postproc::SuSampling s = postproc::su_sampling(dt, n);
  const double new_dt = s.interval_us * 1e-6;
  const std::vector<double> got =
      postproc::resample_cubic(sampled(w, dt, n), dt, new_dt, s.n_samples);
  const std::vector<double> exact = sampled(w, new_dt, s.n_samples);
  return support::l2_difference(got, exact) / support::l2(exact);
}

/// The same at the midpoints between the samples, where the cubic is least accurate: the bound
/// for any resampling of a 50 Hz Ricker sampled every dt.
double midpoint_error(double dt) {
  const postproc::Ricker w = ricker(50.0);
  const auto n = static_cast<std::size_t>(0.1 / dt) + 1;
  const std::vector<double> halves =
      postproc::resample_cubic(sampled(w, dt, n), dt, dt / 2, 2 * n - 1);
  std::vector<double> got, exact;
  for (std::size_t k = 1; k < halves.size(); k += 2) {
    got.push_back(halves[k]);
    exact.push_back(w.value((static_cast<double>(k) / 2) * dt));
  }
  return support::l2_difference(got, exact) / support::l2(exact);
}

}  // namespace

TEST(SeismogramFormats, SuFileHoldsOneHeaderAndNsFloatsPerTrace) {
  const fs::path file = support::scratch_dir("formats") / "vy.su";
  const postproc::TraceSet set = receivers(3, 1e-4);  // 100 us: written as it is
  const std::vector<std::vector<double>> traces(3, sampled(ricker(50.0), set.dt, 1001));
  postproc::write_su(file.string(), set, traces);
  const std::string bytes = read_bytes(file);
  ASSERT_EQ(bytes.size(), 3 * (240 + 4 * 1001u));
  for (std::size_t r = 0; r < 3; ++r) {
    const std::size_t start = r * (240 + 4 * 1001);
    EXPECT_EQ(word_at<std::int32_t>(bytes, start), static_cast<std::int32_t>(r + 1));  // tracl
    EXPECT_EQ(word_at<std::uint16_t>(bytes, start + 114), 1001);                      // ns
    EXPECT_EQ(word_at<std::uint16_t>(bytes, start + 116), 100);                       // dt, us
    EXPECT_EQ(word_at<float>(bytes, start + 240 + 4 * 30), static_cast<float>(traces[r][30]));
  }
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
}

TEST(SeismogramFormats, SuResamplesToTheLargestWholeMicrosecondOverTheSameSpan) {
  const double dt = 21.739e-6;
  const std::size_t n = 4601;  // 0.1 s
  const postproc::SuSampling s = postproc::su_sampling(dt, n);
  EXPECT_TRUE(s.resampled);
  EXPECT_EQ(s.interval_us, 21u);
  // The last sample time is within one interval of the last input sample, not beyond it.
  const double span = (n - 1) * dt;
  EXPECT_LE((s.n_samples - 1) * 21e-6, span);
  EXPECT_GT(s.n_samples * 21e-6, span);

  const fs::path file = support::scratch_dir("formats") / "ux.su";
  const postproc::TraceSet set = receivers(2, dt);
  const std::vector<double> trace = sampled(ricker(50.0), dt, n);
  postproc::write_su(file.string(), set, {trace, trace});
  EXPECT_EQ(fs::file_size(file), 2 * (240 + 4 * s.n_samples));
}

TEST(SeismogramFormats, SuKeepsAnIntervalThatIsWholeMicrosecondsUpToRounding) {
  for (const double dt : {1e-4, 2e-5, 3e-6, 0.065535, 1e-6 * (1 + 1e-12)}) {
    const postproc::SuSampling s = postproc::su_sampling(dt, 500);
    EXPECT_FALSE(s.resampled) << dt;
    EXPECT_EQ(s.n_samples, 500u) << dt;
  }
}

TEST(SeismogramFormats, CubicResamplingErrorOnA50HzRickerAt21739NsIsBelowOneMillionth) {
  const double error = su_resampling_error(21.739e-6, 0.2);
  std::printf("relative L2 error of SU resampling, 50 Hz Ricker, 21.739 us -> 21 us: %.3e\n",
              error);
  EXPECT_LT(error, 1e-6);

  // What reaches the file: the same error plus float32 rounding.
  const double dt = 21.739e-6;
  const std::size_t n = 9201;
  const fs::path file = support::scratch_dir("formats") / "resampled.su";
  postproc::write_su(file.string(), receivers(1, dt), {sampled(ricker(50.0), dt, n)});
  const std::string bytes = read_bytes(file);
  const std::size_t ns = word_at<std::uint16_t>(bytes, 114);
  ASSERT_EQ(bytes.size(), 240 + 4 * ns);
  std::vector<double> stored(ns);
  for (std::size_t k = 0; k < ns; ++k) stored[k] = word_at<float>(bytes, 240 + 4 * k);
  const std::vector<double> exact = sampled(ricker(50.0), 21e-6, ns);
  const double file_error = support::l2_difference(stored, exact) / support::l2(exact);
  std::printf("the same read back from the float32 file: %.3e\n", file_error);
  EXPECT_LT(file_error, 1e-6);
}

TEST(SeismogramFormats, CubicResamplingIsExactForCubicsAndFourthOrderOtherwise) {
  auto cubic = [](double t) { return 2.0 - t + 0.5 * t * t - 0.25 * t * t * t; };
  std::vector<double> c(40);
  for (std::size_t k = 0; k < c.size(); ++k) c[k] = cubic(0.1 * k);
  const std::vector<double> r = postproc::resample_cubic(c, 0.1, 0.07, 56);
  for (std::size_t k = 0; k < r.size(); ++k) EXPECT_NEAR(r[k], cubic(0.07 * k), 1e-12) << k;
  // Halving dt divides the error by 2^4.
  EXPECT_NEAR(midpoint_error(2e-4) / midpoint_error(1e-4), 16.0, 0.5);
  // The worst case (midway between samples) at 10, 20, 46 and 920 samples per period of f0,
  // for docs/formats.md; 10 is the coarsest sampling a run allows (Nyquist = 5 f0).
  const double at_10 = midpoint_error(2e-3), at_20 = midpoint_error(1e-3);
  const double at_46 = midpoint_error(1.0 / 46 / 50), at_920 = midpoint_error(21.739e-6);
  std::printf("midpoint error, 50 Hz Ricker, 10 / 20 / 46 / 920 samples per period: "
              "%.2e / %.2e / %.2e / %.2e\n", at_10, at_20, at_46, at_920);
  EXPECT_LT(at_920, 1e-9);
}

TEST(SeismogramFormats, SuRefusesMoreThan65535SamplesAndSaysWhichIntervalFits) {
  EXPECT_NO_THROW(postproc::su_sampling(1e-5, 65535));
  const std::string whole = input_error_of([] { postproc::su_sampling(1e-5, 65536); });
  EXPECT_NE(whole.find("set output.sample_interval to at least 1.1e-05 s"), std::string::npos)
      << whole;
  // 2 s at 21.739 us become 95238 samples at 21 us; 31 us (ceil(2 s / 65534)) fit.
  const std::size_t n = 92001;
  const std::string resampled = input_error_of([&] { postproc::su_sampling(21.739e-6, n); });
  EXPECT_NE(resampled.find("95238 samples of 21 us"), std::string::npos) << resampled;
  EXPECT_NE(resampled.find("at least 3.1e-05 s"), std::string::npos) << resampled;
  EXPECT_LE(postproc::su_sampling(3.1e-5, static_cast<std::size_t>(2.0 / 3.1e-5) + 1).n_samples,
            65535u);
  const postproc::TraceSet set = receivers(1, 21.739e-6);
  const fs::path file = support::scratch_dir("formats") / "long.su";
  EXPECT_THROW(postproc::write_su(file.string(), set, {std::vector<double>(n)}), InputError);
  EXPECT_FALSE(fs::exists(file));
}

TEST(SeismogramFormats, SuRefusesIntervalsOutside1To65535Microseconds) {
  const std::string small = input_error_of([] { postproc::su_sampling(0.5e-6, 10); });
  EXPECT_NE(small.find("below SU's 1 us"), std::string::npos) << small;
  const std::string large = input_error_of([] { postproc::su_sampling(0.0655361, 10); });
  EXPECT_NE(large.find("at most 0.065535 s"), std::string::npos) << large;
  EXPECT_THROW(postproc::su_sampling(0.0, 10), std::invalid_argument);
}

TEST(SeismogramFormats, SuRefusesMismatchedTracesAndFarCoordinates) {
  const fs::path file = support::scratch_dir("formats") / "bad.su";
  postproc::TraceSet set = receivers(2, 1e-4);
  EXPECT_THROW(postproc::write_su(file.string(), set, {std::vector<double>(10)}),
               std::invalid_argument);
  EXPECT_THROW(postproc::write_su(file.string(), set,
                                  {std::vector<double>(10), std::vector<double>(11)}),
               std::invalid_argument);
  set.positions[1].x = 3e6;  // 3000 km: beyond int32 mm
  const std::vector<std::vector<double>> two_traces(2, std::vector<double>(10));
  const std::string far =
      input_error_of([&] { postproc::write_su(file.string(), set, two_traces); });
  EXPECT_NE(far.find("receiver x = 3e+06 m"), std::string::npos) << far;
}

TEST(SeismogramFormats, SacFileHoldsTheHeaderAndNptsFloatsAtTheExactInterval) {
  const fs::path dir = support::scratch_dir("formats");
  postproc::TraceSet set = receivers(2, 21.739e-6);
  set.names[1] = "SURFACE_LONG";
  const std::vector<double> trace = sampled(ricker(50.0), set.dt, 4601);
  postproc::write_sac((dir / "R2.vy.sac").string(), set, 1, "vy", trace);
  const std::string bytes = read_bytes(dir / "R2.vy.sac");
  ASSERT_EQ(bytes.size(), 632 + 4 * trace.size());
  EXPECT_EQ(word_at<float>(bytes, 0), static_cast<float>(21.739e-6));  // delta, not resampled
  EXPECT_EQ(word_at<std::int32_t>(bytes, 4 * 76), 6);                   // nvhdr
  EXPECT_EQ(word_at<std::int32_t>(bytes, 4 * 79), 4601);                // npts
  EXPECT_EQ(bytes.substr(440, 8), "SURFACE_");                           // kstnm, truncated
  EXPECT_EQ(word_at<float>(bytes, 632 + 4 * 4600), static_cast<float>(trace[4600]));
  EXPECT_FALSE(fs::exists(dir / "R2.vy.sac.tmp"));
}

TEST(SeismogramFormats, SacRefusesAnUnknownComponentAndAReceiverOutOfRange) {
  const fs::path file = support::scratch_dir("formats") / "bad.sac";
  const postproc::TraceSet set = receivers(1, 1e-4);
  const std::string m = input_error_of(
      [&] { postproc::write_sac(file.string(), set, 0, "vz", std::vector<double>(10)); });
  EXPECT_NE(m.find("use vx, vy, ux or uy"), std::string::npos) << m;
  EXPECT_THROW(postproc::write_sac(file.string(), set, 1, "vx", std::vector<double>(10)),
               std::invalid_argument);
  EXPECT_THROW(postproc::write_sac(file.string(), set, 0, "vx", {}), std::invalid_argument);
  EXPECT_FALSE(fs::exists(file));
}
