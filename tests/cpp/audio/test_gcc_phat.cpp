// GCC-PHAT against a closed form: a fractional delay made exactly in the frequency domain.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <opencv2/core.hpp>
#include <random>

#include "rigsense/audio/gcc_phat.hpp"

namespace rigsense::audio {
namespace {

// x_j = noise, x_i = noise delayed by `delay_samples` (circularly, through the DFT: exact for
// any fraction), so t_i - t_j = delay.
std::pair<std::vector<float>, std::vector<float>> delayed_pair(int n, double delay_samples, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<float> normal;
  cv::Mat x(1, n, CV_64F);
  for (int i = 0; i < n; ++i) x.at<double>(0, i) = normal(random);
  cv::Mat spectrum, shifted_spectrum, shifted;
  cv::dft(x, spectrum, cv::DFT_COMPLEX_OUTPUT);
  shifted_spectrum = spectrum.clone();
  for (int k = 0; k < n; ++k) {
    const int f = k <= n / 2 ? k : k - n;
    const std::complex<double> phase = std::polar(1.0, -2 * M_PI * f * delay_samples / n);
    auto& v = shifted_spectrum.at<cv::Vec2d>(0, k);
    const std::complex<double> z = std::complex<double>(v[0], v[1]) * phase;
    v = cv::Vec2d(z.real(), k == n / 2 ? 0.0 : z.imag());
  }
  cv::dft(shifted_spectrum, shifted, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
  std::vector<float> a(static_cast<size_t>(n)), b(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    a[size_t(i)] = float(shifted.at<double>(0, i)), b[size_t(i)] = float(x.at<double>(0, i));
  return {a, b};
}

TEST(GccPhat, FindsFractionalDelaysToAFewHundredthsOfASample) {
  const double fs = 16000;
  for (double delay : {-7.3, -2.5, -0.4, 0.0, 0.25, 1.6, 6.8}) {
    const auto [a, b] = delayed_pair(1024, delay, 3);
    GccPhatOptions options;
    options.max_frequency_hz = 8000;  // the whole band: the signal is white
    const GccPhatResult r = gcc_phat(a.data(), b.data(), 1024, fs, options);
    ASSERT_TRUE(r.success);
    EXPECT_NEAR(r.delay_s * fs, delay, 0.06) << delay;
    EXPECT_GT(r.peak, 0.3);
    // The naive whole-sample peak is off by up to half a sample (about 2.7 deg on the Kinect).
    const GccPhatResult naive = whole_sample_gcc_phat(a.data(), b.data(), 1024, fs);
    EXPECT_NEAR(naive.delay_s * fs, std::round(delay), 0.51) << delay;
    EXPECT_EQ(naive.delay_s * fs, std::round(naive.delay_s * fs));
  }
}

TEST(GccPhat, SilenceIsNoResultAndBadOptionsThrow) {
  std::vector<float> zeros(512, 0.f);
  EXPECT_FALSE(gcc_phat(zeros.data(), zeros.data(), 512, 16000).success);
  GccPhatOptions bad;
  bad.interpolation = 0;
  EXPECT_THROW(gcc_phat(zeros.data(), zeros.data(), 512, 16000, bad), InvalidArgument);
  EXPECT_THROW(gcc_phat(zeros.data(), zeros.data(), 8, 16000), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::audio
