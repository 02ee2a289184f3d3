#pragma once
// A small shoebox room simulator for tests and evaluations (the model of
// ../shared/reference/audio_sim/sim_kinect_doa.py, Allen & Berkley 1979):
//   - image sources up to `max_order` reflections, wall reflection coefficient
//     beta = sqrt(1 - alpha), alpha from Sabine's RT60 = 0.161 V / (S alpha);
//   - each image is a fractional delay (Hann-windowed sinc, `sinc_taps` taps) with gain beta^n / (4 pi d);
//   - an exponentially decaying diffuse tail, independent per microphone, scaled so the
//     reverberant / direct energy is (r / r_crit)^2 with r_crit = 0.057 sqrt(V / RT60);
//   - white noise, independent per microphone, at `snr_db` below the mean signal power.
// Every random draw comes from `seed`. Not a replacement for measured responses.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "rigsense/audio/audio_clip.hpp"
#include "rigsense/audio/mic_array.hpp"
#include "rigsense/core/errors.hpp"

namespace rigsense::audio {

struct RoomOptions {
  Eigen::Vector3d room_size_m{6.0, 5.0, 3.0};
  Eigen::Vector3d array_centre_m{3.0, 1.0, 1.2};  ///< the array faces +y of the room
  double rt60_s = 0.3;                            ///< 0: anechoic
  int max_order = 3;
  double snr_db = 20.0;  ///< infinity: no noise
  double speed_of_sound_m_per_s = 343.0;
  int sinc_taps = 41;
  unsigned seed = 1;

  void check(const char* argument = "room") const {
    require(room_size_m.allFinite() && room_size_m.minCoeff() > 0, argument, "room_size_m must be positive");
    require(std::isfinite(rt60_s) && rt60_s >= 0, argument, "rt60_s must be >= 0, got ", rt60_s);
    require(max_order >= 0 && max_order <= 12, argument, "max_order must be in [0, 12], got ", max_order);
    require(!std::isnan(snr_db), argument, "snr_db must not be NaN");
    require(sinc_taps >= 3 && sinc_taps % 2 == 1, argument, "sinc_taps must be odd and >= 3, got ",
            sinc_taps);
  }
};

namespace detail {
inline void add_fractional_delay(std::vector<double>& h, double delay_samples, double gain, int taps) {
  const long whole = long(std::floor(delay_samples));
  const double fraction = delay_samples - double(whole);
  const int half = taps / 2;
  for (int i = -half; i <= half; ++i) {
    const long k = whole + i;
    if (k < 0 || k >= long(h.size())) continue;
    const double x = double(i) - fraction;
    const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(M_PI * x) / (M_PI * x);
    const double window = 0.5 - 0.5 * std::cos(2 * M_PI * (i + half + 1) / double(taps + 1));
    h[size_t(k)] += gain * sinc * window;
  }
}

/// Linear convolution y = x * h truncated to x's length, through one FFT of optimal size.
inline std::vector<double> convolve_same_length(const std::vector<float>& x, const std::vector<double>& h) {
  const int n = cv::getOptimalDFTSize(int(x.size() + h.size()));
  cv::Mat a = cv::Mat::zeros(1, n, CV_64F), b = cv::Mat::zeros(1, n, CV_64F), fa, fb, product, y;
  for (size_t i = 0; i < x.size(); ++i) a.at<double>(0, int(i)) = x[i];
  for (size_t i = 0; i < h.size(); ++i) b.at<double>(0, int(i)) = h[i];
  cv::dft(a, fa);
  cv::dft(b, fb);
  cv::mulSpectrums(fa, fb, product, 0);
  cv::dft(product, y, cv::DFT_INVERSE | cv::DFT_SCALE);
  return std::vector<double>(y.ptr<double>(0), y.ptr<double>(0) + x.size());
}
}  // namespace detail

/// Room impulse responses from `source_m` to each microphone at `mics_m` (room coordinates).
inline std::vector<std::vector<double>> shoebox_impulse_responses(const std::vector<Eigen::Vector3d>& mics_m,
                                                                  const Eigen::Vector3d& source_m,
                                                                  double sample_rate_hz,
                                                                  const RoomOptions& room,
                                                                  std::mt19937_64& random) {
  room.check();
  const Eigen::Vector3d L = room.room_size_m;
  const double volume = L.prod(), surface = 2 * (L.x() * L.y() + L.x() * L.z() + L.y() * L.z());
  const bool anechoic = room.rt60_s <= 0;
  const double alpha = anechoic ? 1.0 : std::min(0.161 * volume / (surface * room.rt60_s), 0.99);
  const double beta = std::sqrt(1 - alpha);
  const int order = anechoic ? 0 : room.max_order;
  const size_t length = size_t(std::max(room.rt60_s, 0.05) * sample_rate_hz * 1.2) + 400;
  std::normal_distribution<double> normal;
  std::vector<std::vector<double>> responses;
  for (const Eigen::Vector3d& mic : mics_m) {
    std::vector<double> direct(length, 0.0), reverberant(length, 0.0);
    for (int nx = -order; nx <= order; ++nx)
      for (int ny = -order; ny <= order; ++ny)
        for (int nz = -order; nz <= order; ++nz) {
          if (std::abs(nx) + std::abs(ny) + std::abs(nz) > order) continue;
          for (int px = 0; px < 2; ++px)
            for (int py = 0; py < 2; ++py)
              for (int pz = 0; pz < 2; ++pz) {
                const int reflections = std::abs(2 * nx - px) + std::abs(2 * ny - py) + std::abs(2 * nz - pz);
                if (anechoic && reflections > 0) continue;
                const Eigen::Vector3d image((1 - 2 * px) * source_m.x() + 2 * nx * L.x(),
                                            (1 - 2 * py) * source_m.y() + 2 * ny * L.y(),
                                            (1 - 2 * pz) * source_m.z() + 2 * nz * L.z());
                const double distance = (image - mic).norm();
                const double delay = distance / room.speed_of_sound_m_per_s * sample_rate_hz;
                if (delay >= double(length) - 30) continue;
                detail::add_fractional_delay(reflections == 0 ? direct : reverberant, delay,
                                             std::pow(beta, reflections) / (4 * M_PI * distance),
                                             room.sinc_taps);
              }
        }
    if (!anechoic) {
      // Diffuse tail after the last simulated order, matched to the critical-distance energy.
      const double r = (source_m - mic).norm(), critical = 0.057 * std::sqrt(volume / room.rt60_s);
      double direct_energy = 0, image_energy = 0, tail_energy = 0;
      for (size_t i = 0; i < length; ++i)
        direct_energy += direct[i] * direct[i], image_energy += reverberant[i] * reverberant[i];
      const size_t tail_start =
          size_t((order + 1) * L.minCoeff() / room.speed_of_sound_m_per_s * sample_rate_hz);
      std::vector<double> tail(length, 0.0);
      for (size_t i = tail_start; i < length; ++i) {
        tail[i] = normal(random) * std::exp(-6.9078 * double(i) / (room.rt60_s * sample_rate_hz));
        tail_energy += tail[i] * tail[i];
      }
      const double missing = std::max(direct_energy * (r / critical) * (r / critical) - image_energy, 0.0);
      const double scale = std::sqrt(missing / (tail_energy + 1e-20));
      for (size_t i = 0; i < length; ++i) reverberant[i] += scale * tail[i];
    }
    for (size_t i = 0; i < length; ++i) direct[i] += reverberant[i];
    responses.push_back(std::move(direct));
  }
  return responses;
}

/// `dry` (mono, at the array's rate) played from azimuth `azimuth_deg` (array frame, positive
/// towards +x) at `distance_m` from the array centre, at the array's height, recorded by `array`
/// (its x axis along the room's x, its z axis along the room's +y). Returns the recording.
inline AudioClip simulate_room(const std::vector<float>& dry, const MicArray& array, double azimuth_deg,
                               double distance_m, const RoomOptions& room = {}) {
  array.check();
  room.check();
  require(!dry.empty(), "dry", "is empty");
  require(std::isfinite(azimuth_deg), "azimuth_deg", "must be finite, got ", azimuth_deg);
  require(std::isfinite(distance_m) && distance_m > 0.05, "distance_m", "must be > 0.05, got ", distance_m);
  const auto room_from_array = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(room.array_centre_m.x() + p.x(), room.array_centre_m.y() + p.z(),
                           room.array_centre_m.z() + p.y());
  };
  std::vector<Eigen::Vector3d> mics;
  for (const auto& p : array.positions_m) mics.push_back(room_from_array(p));
  const double a = azimuth_deg * M_PI / 180.0;
  const Eigen::Vector3d source = room_from_array(distance_m * direction_from_azimuth(a));
  for (const auto& point : {source}) {
    require((point.array() > 0).all() && (point.array() < room.room_size_m.array()).all(), "distance_m",
            "puts the source outside the room");
  }
  std::mt19937_64 random(room.seed);
  const auto responses = shoebox_impulse_responses(mics, source, array.sample_rate_hz, room, random);
  const size_t frames = dry.size();
  const int channels = array.channels();
  AudioClip clip;
  clip.channels = channels;
  clip.sample_rate_hz = array.sample_rate_hz;
  clip.samples.assign(frames * size_t(channels), 0.f);
  std::vector<std::vector<double>> wet;
  double power = 0;
  for (int c = 0; c < channels; ++c) {
    wet.push_back(detail::convolve_same_length(dry, responses[size_t(c)]));
    for (double v : wet.back()) power += v * v;
  }
  power /= double(frames * size_t(channels));
  const double noise_sigma =
      std::isfinite(room.snr_db) ? std::sqrt(power / std::pow(10.0, room.snr_db / 10.0)) : 0.0;
  std::normal_distribution<double> normal;
  double peak = 0;
  std::vector<double> mixed(frames * size_t(channels));
  for (size_t i = 0; i < frames; ++i)
    for (int c = 0; c < channels; ++c) {
      const double v = wet[size_t(c)][i] + noise_sigma * normal(random);
      mixed[i * size_t(channels) + size_t(c)] = v;
      peak = std::max(peak, std::abs(v));
    }
  // Peak-normalise to 0.7 of full scale, like the reference set.
  const double gain = peak > 0 ? 0.7 / peak : 0.0;
  for (size_t i = 0; i < mixed.size(); ++i) clip.samples[i] = float(mixed[i] * gain);
  return clip;
}

}  // namespace rigsense::audio
