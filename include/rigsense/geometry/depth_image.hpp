#pragma once
// How a depth image encodes metres, shared by back-projection and registration.
//   CV_16U: z = raw / depth_scale   (1000 for millimetres, 5000 for TUM), raw 0 = no reading
//   CV_32F: z in metres already     (depth_scale ignored), 0 or NaN = no reading
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>

#include "rigsense/core/errors.hpp"

namespace rigsense::geometry {

struct DepthEncoding {
  double depth_scale = 1000.0;  ///< raw units per metre for uint16 images
  double min_depth_m = 0.0;     ///< readings at or below this are invalid (0 is always invalid)
  double max_depth_m = std::numeric_limits<double>::infinity();  ///< readings above are invalid

  void check() const {
    require(std::isfinite(depth_scale) && depth_scale > 0, "depth_scale", "must be finite and positive, got ",
            depth_scale);
    require(std::isfinite(min_depth_m) && min_depth_m >= 0, "min_depth_m", "must be finite and >= 0, got ",
            min_depth_m);
    require(!std::isnan(max_depth_m) && max_depth_m > min_depth_m, "max_depth_m",
            "must exceed min_depth_m, got ", max_depth_m);
  }
};

/// Throws InvalidArgument naming `argument` unless `depth` is a non-empty single-channel
/// uint16 or float32 image.
inline void require_depth_image(const cv::Mat& depth, const char* argument = "depth") {
  require(!depth.empty(), argument, "is empty");
  require(depth.dims == 2, argument, "must be a 2-D image, got ", depth.dims, " dimensions");
  require(depth.type() == CV_16UC1 || depth.type() == CV_32FC1, argument,
          "must be uint16 (raw units, see depth_scale) or float32 (metres) with one channel, got "
          "OpenCV type ",
          cv::typeToString(depth.type()));
}

/// The validity rule for raw uint16 readings as an integer range, so the hot loops compare
/// integers: valid iff raw_min < raw <= raw_max (raw 0 is never valid).
struct RawDepthRange {
  uint16_t raw_exclusive_min = 0;
  uint16_t raw_inclusive_max = 65535;
  float metres_per_raw = 1e-3f;

  explicit RawDepthRange(const DepthEncoding& encoding) {
    encoding.check();
    const double lo = std::floor(encoding.min_depth_m * encoding.depth_scale);
    const double hi = std::floor(encoding.max_depth_m * encoding.depth_scale);
    raw_exclusive_min = uint16_t(std::clamp(lo, 0.0, 65535.0));
    raw_inclusive_max = uint16_t(std::clamp(hi, 0.0, 65535.0));
    metres_per_raw = float(1.0 / encoding.depth_scale);
  }
  float metres(uint16_t raw) const {
    const bool valid = raw > raw_exclusive_min && raw <= raw_inclusive_max;
    return valid ? float(raw) * metres_per_raw : std::numeric_limits<float>::quiet_NaN();
  }
};

/// Metres from a float reading, NaN where invalid.
inline float valid_depth_or_nan(float z, const DepthEncoding& encoding) {
  return (z > encoding.min_depth_m && z <= encoding.max_depth_m) ? z
                                                                 : std::numeric_limits<float>::quiet_NaN();
}

}  // namespace rigsense::geometry
