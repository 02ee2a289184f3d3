#pragma once
// What every eye-centre kernel returns (improved IDO, classic Daugman IDO, Timm-Barth gradients).
#include <opencv2/core.hpp>

namespace rigsense::face {

struct EyeCentreResult {
  /// False when no centre could be found (region too small or outside the image, a uniform or
  /// featureless region). Position and radius are then the region's centre and 0, never NaN.
  bool success = false;
  cv::Point2d centre_px{0, 0};  ///< image pixels (x right, y down), sub-pixel
  double radius_px = 0;         ///< iris radius found by the search (0 for methods without one)
  double confidence = 0;        ///< in [0, 1], from the peak's contrast (0 when success is false)
};

}  // namespace rigsense::face
