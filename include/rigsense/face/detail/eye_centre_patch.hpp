#pragma once
// Shared by the eye-centre kernels: a float copy of the region with a replicated margin (so ring
// and contour samples near the region's or the image's edge stay defined), and the parabola
// peak refinement used for sub-pixel positions.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/eye_centre_result.hpp"

namespace rigsense::face::detail {

/// The region plus `margin` pixels on each side as CV_32F; pixels outside the image replicate
/// its border. `region` must overlap the image (checked by the caller).
inline cv::Mat padded_patch(const cv::Mat& gray, const cv::Rect& region, int margin) {
  const cv::Rect wanted(region.x - margin, region.y - margin, region.width + 2 * margin,
                        region.height + 2 * margin);
  const cv::Rect image_box(0, 0, gray.cols, gray.rows);
  const cv::Rect inside = wanted & image_box;
  cv::Mat patch;
  cv::copyMakeBorder(gray(inside), patch, inside.y - wanted.y, wanted.br().y - inside.br().y,
                     inside.x - wanted.x, wanted.br().x - inside.br().x, cv::BORDER_REPLICATE);
  cv::Mat out;
  patch.convertTo(out, CV_32F);
  return out;
}

/// Checks the image (2-D uint8) and region (positive size); throws InvalidArgument otherwise.
inline void check_eye_input(const cv::Mat& gray, const cv::Rect& region) {
  require(!gray.empty(), "gray", "is empty");
  require(gray.type() == CV_8UC1, "gray", "must be a single-channel 8-bit image, got type ", gray.type());
  require(region.width > 0 && region.height > 0, "region", "must have a positive size, got ", region.width,
          "x", region.height);
}

/// True when the region overlaps the image by at least half its area (else the search would
/// run on replicated border pixels only).
inline bool mostly_inside(const cv::Mat& gray, const cv::Rect& region) {
  const cv::Rect inside = region & cv::Rect(0, 0, gray.cols, gray.rows);
  return 2.0 * inside.area() >= double(region.area());
}

/// Offset in (-0.5, 0.5) of the vertex of the parabola through (-1, left), (0, centre), (1, right).
inline double parabola_offset(double left, double centre, double right) {
  const double curvature = left - 2 * centre + right;
  if (!(curvature < 0) || !std::isfinite(curvature)) return 0;
  return std::clamp(0.5 * (left - right) / curvature, -0.5, 0.5);
}

/// The result every kernel gives when it finds nothing: the region's centre, confidence 0.
inline EyeCentreResult failed_at_region_centre(const cv::Rect& region) {
  EyeCentreResult result;
  result.centre_px = {region.x + 0.5 * (region.width - 1), region.y + 0.5 * (region.height - 1)};
  return result;
}

}  // namespace rigsense::face::detail
