#pragma once
// A vowel-like synthetic voice for the speaker tests and benchmark: glottal pulses at the pitch
// (with +-jitter of it, uniformly per period) through two-pole resonators (bandwidth 100 Hz) at
// the formants, normalised to a peak of 0.3, plus white noise of sigma 1e-3.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace rigsense::testing {

struct SyntheticVoice {
  double pitch_hz;
  std::vector<double> formants_hz;
};

inline std::vector<float> synthetic_speech(const SyntheticVoice& voice, double seconds, unsigned seed,
                                           double rate_hz = 16000, double jitter = 0.03) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 1e-3);
  std::uniform_real_distribution<double> period_jitter(-jitter, jitter);
  const std::size_t n = std::size_t(seconds * rate_hz);
  std::vector<double> x(n, 0.0);
  for (double next = 0; next < double(n); next += rate_hz / (voice.pitch_hz * (1 + period_jitter(rng))))
    x[std::size_t(next)] = 1.0;
  for (double f : voice.formants_hz) {
    const double r = std::exp(-M_PI * 100 / rate_hz), c = 2 * r * std::cos(2 * M_PI * f / rate_hz);
    double y1 = 0, y2 = 0;
    for (double& v : x) {
      const double y = v + c * y1 - r * r * y2;
      y2 = y1, y1 = y, v = y;
    }
  }
  double peak = 0;
  for (double v : x) peak = std::max(peak, std::abs(v));
  std::vector<float> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = float(0.3 * x[i] / peak + noise(rng));
  return out;
}

}  // namespace rigsense::testing
