#pragma once
// Shared fixtures of the audio tests: a speech-like dry signal and the kinect_sim ground truth.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace rigsense::audio::testing {

/// Speech-like dry source: bursts of band-limited noise ("syllables", 80-250 ms, with sharp
/// onsets) separated by short gaps, seeded. Enough structure for onset weighting, no audio file.
inline std::vector<float> syllable_bursts(double duration_s, double sample_rate_hz, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const size_t n = size_t(duration_s * sample_rate_hz);
  std::vector<float> out(n, 0.f);
  size_t t = size_t(0.05 * sample_rate_hz);
  double low = 0, band = 0;
  while (t < n) {
    const size_t on = size_t((0.08 + 0.17 * uniform(random)) * sample_rate_hz);
    const size_t off = size_t((0.03 + 0.12 * uniform(random)) * sample_rate_hz);
    const double amplitude = 0.3 + 0.7 * uniform(random);
    for (size_t i = 0; i < on && t + i < n; ++i) {
      // Two one-pole filters: a gentle low-pass tilt like speech (more energy below 2 kHz).
      const double white = normal(random);
      low += 0.3 * (white - low);
      band = 0.6 * low + 0.4 * white;
      const double envelope = std::min(1.0, double(i) / 40.0) * std::exp(-3.0 * double(i) / double(on));
      out[t + i] = float(amplitude * envelope * band);
    }
    t += on + off;
  }
  return out;
}

struct SimFile {
  std::string file;
  double azimuth_deg, rt60_s, snr_db;
};

inline std::vector<SimFile> read_ground_truth(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header: file,azimuth_deg,side,rt60_s,snr_db,...
  std::vector<SimFile> rows;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string file, azimuth, side, rt60, snr;
    std::getline(fields, file, ',');
    std::getline(fields, azimuth, ',');
    std::getline(fields, side, ',');
    std::getline(fields, rt60, ',');
    std::getline(fields, snr, ',');
    if (!file.empty()) rows.push_back({file, std::stod(azimuth), std::stod(rt60), std::stod(snr)});
  }
  return rows;
}

}  // namespace rigsense::audio::testing
