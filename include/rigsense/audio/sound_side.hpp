#pragma once
// Sound side: the child's left, middle or right from an azimuth (report 001, section 3.5: "if the
// angle of the source of sound is between -5 degrees and 5 degrees, then this sound could be
// regarded as a middle sound").
// Sign convention: by default a positive azimuth is the user's RIGHT, as the Kinect SDK's
// SoundSourceAngle ("positive = left side of the sensor = right side of the user") and the array
// frame of mic_array.hpp. Set positive_azimuth_is_right = false for the opposite convention
// (e.g. angles measured from the sensor's point of view).
#include <cmath>
#include <string>

#include "rigsense/core/errors.hpp"

namespace rigsense::audio {

enum class SoundSide { left, middle, right };

inline const char* to_string(SoundSide side) {
  switch (side) {
    case SoundSide::left:
      return "left";
    case SoundSide::middle:
      return "middle";
    case SoundSide::right:
      return "right";
  }
  return "unknown";
}

struct SoundSideOptions {
  double band_deg = 5.0;        ///< |azimuth| <= band is the middle
  double hysteresis_deg = 1.0;  ///< the tracker leaves a side only this far past the boundary
  bool positive_azimuth_is_right = true;

  void check(const char* argument = "side_options") const {
    require(std::isfinite(band_deg) && band_deg >= 0 && band_deg < 90, argument,
            "band_deg must be in [0, 90), got ", band_deg);
    require(std::isfinite(hysteresis_deg) && hysteresis_deg >= 0 && hysteresis_deg <= band_deg + 1e-12,
            argument, "hysteresis_deg must be in [0, band_deg], got ", hysteresis_deg);
  }
};

/// left (< -band), middle [-band, band], right (> band) for the default sign convention.
inline SoundSide classify_sound_side(double azimuth_deg, double band_deg = 5.0,
                                     bool positive_azimuth_is_right = true) {
  require(std::isfinite(azimuth_deg), "azimuth_deg", "must be finite, got ", azimuth_deg);
  require(std::isfinite(band_deg) && band_deg >= 0, "band_deg", "must be >= 0, got ", band_deg);
  const double towards_right = positive_azimuth_is_right ? azimuth_deg : -azimuth_deg;
  if (towards_right > band_deg) return SoundSide::right;
  if (towards_right < -band_deg) return SoundSide::left;
  return SoundSide::middle;
}

/// The side with hysteresis, so an estimate wandering around +-band does not flicker: from the
/// middle it takes |azimuth| > band + h to change side, from a side |azimuth| < band - h to come
/// back (and crossing straight to the other side always switches).
class SoundSideTracker {
 public:
  explicit SoundSideTracker(const SoundSideOptions& options = {}) : options_((options.check(), options)) {}

  SoundSide update(double azimuth_deg) {
    require(std::isfinite(azimuth_deg), "azimuth_deg", "must be finite, got ", azimuth_deg);
    const double x = options_.positive_azimuth_is_right ? azimuth_deg : -azimuth_deg;
    const double band = options_.band_deg, h = options_.hysteresis_deg;
    if (!has_side_) {
      side_ = classify_sound_side(x, band);
      has_side_ = true;
      return side_;
    }
    switch (side_) {
      case SoundSide::middle:
        if (x > band + h)
          side_ = SoundSide::right;
        else if (x < -band - h)
          side_ = SoundSide::left;
        break;
      case SoundSide::right:
        if (x < -band)
          side_ = SoundSide::left;
        else if (x < band - h)
          side_ = SoundSide::middle;
        break;
      case SoundSide::left:
        if (x > band)
          side_ = SoundSide::right;
        else if (x > -band + h)
          side_ = SoundSide::middle;
        break;
    }
    return side_;
  }

  bool has_side() const { return has_side_; }
  SoundSide side() const { return side_; }
  void reset() { has_side_ = false; }

 private:
  SoundSideOptions options_;
  SoundSide side_ = SoundSide::middle;
  bool has_side_ = false;
};

}  // namespace rigsense::audio
