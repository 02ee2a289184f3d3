#pragma once
// A microphone array as data: one position per channel (metres, in the array's own frame), the
// channel order of the recordings, and the sample rate the recordings must have.
//
// Array frame (the Kinect SDK's user frame): +x = the user's right when the user faces the
// sensor, +y = up, +z = straight out of the sensor towards the user. Azimuth is measured in the
// x-z plane from +z, positive towards +x:  direction(azimuth) = (sin azimuth, 0, cos azimuth).
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::audio {

struct MicArray {
  std::string name;
  std::vector<Eigen::Vector3d> positions_m;  ///< one per channel, in channel order
  double sample_rate_hz = 16000.0;

  int channels() const { return int(positions_m.size()); }

  /// Throws InvalidArgument unless there are >= 2 finite, distinct microphones and a positive rate.
  void check(const char* argument = "array") const {
    require(positions_m.size() >= 2, argument, "needs at least 2 microphones, got ", positions_m.size());
    require(std::isfinite(sample_rate_hz) && sample_rate_hz > 0, argument,
            "sample_rate_hz must be positive, got ", sample_rate_hz);
    for (size_t i = 0; i < positions_m.size(); ++i) {
      require(positions_m[i].allFinite(), argument, "microphone ", i, " has a non-finite position");
      for (size_t j = 0; j < i; ++j) {
        require((positions_m[i] - positions_m[j]).norm() > 1e-4, argument, "microphones ", j, " and ", i,
                " are at the same position");
      }
    }
  }

  /// Largest distance between two microphones (the aperture), metres.
  double aperture_m() const {
    double widest = 0;
    for (const auto& a : positions_m)
      for (const auto& b : positions_m) widest = std::max(widest, (a - b).norm());
    return widest;
  }

  /// True when every microphone lies on the x axis (y = z = 0): such an array cannot tell front
  /// from back, so azimuths are only resolved in [-90, 90] deg.
  bool is_linear_along_x() const {
    for (const auto& p : positions_m)
      if (std::abs(p.y()) > 1e-9 || std::abs(p.z()) > 1e-9) return false;
    return true;
  }

  /// The Kinect v1 (Xbox 360, model 1473) array, channels = libfreenect mics 1..4:
  /// x = -0.113, +0.036, +0.076, +0.113 m (G. Salvi 2013 magnitudes; libfreenect documents mic1 as
  /// the leftmost, the iFixit teardown shows one microphone on the user's left and three on the
  /// right). 16 kHz. The sign is to be confirmed on hardware: clap on the user's left, expect a
  /// negative azimuth (../shared/data/audio/README.txt).
  static MicArray kinect_v1() {
    MicArray array;
    array.name = "kinect_v1";
    for (double x : {-0.113, 0.036, 0.076, 0.113}) array.positions_m.emplace_back(x, 0.0, 0.0);
    array.sample_rate_hz = 16000.0;
    return array;
  }
};

/// Unit vector of a far-field source at `azimuth_rad` in the array frame (x-z plane).
inline Eigen::Vector3d direction_from_azimuth(double azimuth_rad) {
  return {std::sin(azimuth_rad), 0.0, std::cos(azimuth_rad)};
}

}  // namespace rigsense::audio
