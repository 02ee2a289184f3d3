#pragma once
// GCC-PHAT time difference of arrival of one microphone pair (Knapp & Carter 1976):
//   R_ij(tau) = sum_f W(f) X_i(f) X_j*(f) / |X_i X_j*| exp(+j 2 pi f tau),   tau_ij = argmax R
// where tau_ij = t_i - t_j (positive when the sound reaches microphone i later). The peak of the
// zero-padded inverse FFT is refined with a parabola through its neighbours (sub-sample), which
// matters here: one whole sample is 62.5 us, about 5.4 deg at broadside on the Kinect array.
// `whole_sample_gcc_phat` is the naive peak without interpolation, kept as the benchmark peer.
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::audio {

struct GccPhatOptions {
  double min_frequency_hz = 200.0;
  double max_frequency_hz = 7000.0;
  int interpolation = 4;       ///< zero-padding factor of the inverse FFT (1: whole samples)
  bool parabolic_peak = true;  ///< refine the peak with a parabola (sub-sample)
  double max_delay_s = 0;      ///< search |tau| <= this (0: half the signal)

  void check(const char* argument = "gcc_options") const {
    require(min_frequency_hz >= 0 && max_frequency_hz > min_frequency_hz, argument,
            "need 0 <= min_frequency_hz < max_frequency_hz, got ", min_frequency_hz, " and ",
            max_frequency_hz);
    require(interpolation >= 1 && interpolation <= 64, argument, "interpolation must be in [1, 64], got ",
            interpolation);
    require(std::isfinite(max_delay_s) && max_delay_s >= 0, argument, "max_delay_s must be >= 0, got ",
            max_delay_s);
  }
};

struct GccPhatResult {
  bool success = false;  ///< false for silent input (no phase to compare)
  double delay_s = std::numeric_limits<double>::quiet_NaN();  ///< t_i - t_j
  double peak = 0;  ///< R at the peak divided by the number of bins used: 1 for a pure delay
};

/// GCC-PHAT delay t_i - t_j between `x_i` and `x_j` (`count` samples each, rectangular window).
inline GccPhatResult gcc_phat(const float* x_i, const float* x_j, int count, double sample_rate_hz,
                              const GccPhatOptions& options = {}) {
  options.check();
  require(count >= 16, "count", "needs at least 16 samples, got ", count);
  require(sample_rate_hz > 0, "sample_rate_hz", "must be positive, got ", sample_rate_hz);
  // Zero-pad to twice the length so the correlation is linear, not circular.
  const int n = cv::getOptimalDFTSize(2 * count);
  cv::Mat signals = cv::Mat::zeros(2, n, CV_32F), spectra;
  std::copy(x_i, x_i + count, signals.ptr<float>(0));
  std::copy(x_j, x_j + count, signals.ptr<float>(1));
  cv::dft(signals, spectra, cv::DFT_ROWS | cv::DFT_COMPLEX_OUTPUT);
  const int up = n * options.interpolation;
  cv::Mat cross = cv::Mat::zeros(1, up, CV_32FC2), correlation;
  const auto* a = spectra.ptr<std::complex<float>>(0);
  const auto* b = spectra.ptr<std::complex<float>>(1);
  auto* g = cross.ptr<std::complex<float>>(0);
  int used = 0;
  for (int k = 1; k < n / 2; ++k) {
    const double f = double(k) * sample_rate_hz / n;
    if (f < options.min_frequency_hz || f > options.max_frequency_hz) continue;
    const std::complex<float> c = a[k] * std::conj(b[k]);
    const float magnitude = std::abs(c);
    if (magnitude <= 1e-30f) continue;
    g[k] = c / magnitude;
    g[up - k] = std::conj(g[k]);  // Hermitian, so the inverse is real
    ++used;
  }
  GccPhatResult result;
  if (used == 0) return result;
  cv::dft(cross, correlation, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT);
  const float* r = correlation.ptr<float>(0);
  const double max_lag =
      options.max_delay_s > 0 ? options.max_delay_s * sample_rate_hz * options.interpolation : double(up) / 4;
  const int reach = std::min(int(std::floor(max_lag)), up / 2 - 1);
  const auto at = [&](int lag) { return r[(lag % up + up) % up]; };
  int best = 0;
  for (int lag = -reach; lag <= reach; ++lag)
    if (at(lag) > at(best)) best = lag;
  double offset = 0;
  if (options.parabolic_peak) {
    const double left = at(best - 1), centre = at(best), right = at(best + 1);
    const double curvature = left - 2 * centre + right;
    if (curvature < 0) offset = std::clamp(0.5 * (left - right) / curvature, -0.5, 0.5);
  }
  // X_i X_j* = |S|^2 exp(-j w tau_ij) with the +j inverse transform peaks at lag = tau_ij.
  result.success = true;
  result.delay_s = (best + offset) / (sample_rate_hz * options.interpolation);
  result.peak = at(best) / (2.0 * used);
  return result;
}

/// The naive peer: whole-sample peak of GCC-PHAT (no zero padding, no interpolation).
inline GccPhatResult whole_sample_gcc_phat(const float* x_i, const float* x_j, int count,
                                           double sample_rate_hz, double max_delay_s = 0) {
  GccPhatOptions options;
  options.interpolation = 1;
  options.parabolic_peak = false;
  options.max_delay_s = max_delay_s;
  return gcc_phat(x_i, x_j, count, sample_rate_hz, options);
}

}  // namespace rigsense::audio
