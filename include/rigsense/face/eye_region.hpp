#pragma once
// Eye regions: the box the eye-centre search runs in (report 001 §3.1.2, "rough eye regions are
// extracted through anthropometric relationships with the face").
//  - from the two corners of one eye (ground truth, or a landmark detector's eye contour):
//    centred on the corners' midpoint, sized by the corner distance L;
//  - from a face box alone (no landmarks): fixed fractions of the face box, the ratios measured
//    for OpenCV's frontal Haar cascade (docs/face-eyes.md). Landmarks replace them once the
//    face front end (issue 4) provides eye contours.
// Regions are pixel boxes (x, y, w, h), x right, y down; they may reach outside the image (the
// eye-centre kernels pad by replication), which is why they are not clipped here.
#include <opencv2/core.hpp>

#include <cmath>
#include <utility>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::face {

/// How big a region is relative to the corner distance L of the eye.
struct EyeRegionFromCornersOptions {
  // Measured on FG-NET's true pupils (all 1580 eyes): the pupil lies within +-0.30 L of the
  // corners' midpoint along the corner line and 0.09 L above it in the median (-0.28 .. +0.08 L),
  // so the region is the band of possible centres, not the whole eye: corners and lid folds,
  // the usual false peaks, stay outside it (the ring samples around it are still read).
  double width_per_corner_distance = 0.7;      ///< region width / L
  double height_per_corner_distance = 0.45;    ///< region height / L
  double up_shift_per_corner_distance = 0.08;  ///< region centre above the corners' midpoint / L

  void check() const {
    require(std::isfinite(width_per_corner_distance) && width_per_corner_distance > 0,
            "width_per_corner_distance", "must be positive, got ", width_per_corner_distance);
    require(std::isfinite(height_per_corner_distance) && height_per_corner_distance > 0,
            "height_per_corner_distance", "must be positive, got ", height_per_corner_distance);
    require(std::isfinite(up_shift_per_corner_distance), "up_shift_per_corner_distance",
            "must be finite, got ", up_shift_per_corner_distance);
  }
};

/// The region of one eye's possible centres from its outer and inner corner (pixels). Throws InvalidArgument
/// when a corner is not finite or the two coincide.
inline cv::Rect eye_region_from_corners(const cv::Point2d& outer_px, const cv::Point2d& inner_px,
                                        const EyeRegionFromCornersOptions& options = {}) {
  options.check();
  require(std::isfinite(outer_px.x) && std::isfinite(outer_px.y), "outer_xy", "must be finite");
  require(std::isfinite(inner_px.x) && std::isfinite(inner_px.y), "inner_xy", "must be finite");
  const double corner_distance_px = std::hypot(outer_px.x - inner_px.x, outer_px.y - inner_px.y);
  require(corner_distance_px >= 2.0, "inner_xy", "must be at least 2 px from outer_xy, got ",
          corner_distance_px, " px");
  // "Up" is the normal of the corner line that points to smaller image y (a tilted head tilts it).
  cv::Point2d up(outer_px.y - inner_px.y, inner_px.x - outer_px.x);
  if (up.y > 0) up = -up;
  const cv::Point2d centre =
      0.5 * (outer_px + inner_px) + up * (options.up_shift_per_corner_distance);  // |up| = L
  const double width = std::max(corner_distance_px * options.width_per_corner_distance, 3.0);
  const double height = std::max(corner_distance_px * options.height_per_corner_distance, 3.0);
  return {int(std::lround(centre.x - 0.5 * width)), int(std::lround(centre.y - 0.5 * height)),
          int(std::lround(width)), int(std::lround(height))};
}

/// The corners of an eye contour (a landmark detector's points around one eye, any order): the
/// two points farthest apart. Throws InvalidArgument for fewer than two points or non-finite ones.
inline std::pair<cv::Point2d, cv::Point2d> eye_corners_from_contour(
    const std::vector<cv::Point2d>& contour_px) {
  require(contour_px.size() >= 2, "contour", "needs at least 2 points, got ", contour_px.size());
  for (const cv::Point2d& p : contour_px)
    require(std::isfinite(p.x) && std::isfinite(p.y), "contour", "must be finite");
  // front/back, not [0]/[1]: GCC 12 cannot see that require() threw for one point and warns
  // -Warray-bounds; the first pair (0, 1) replaces them in the loop anyway.
  std::pair<cv::Point2d, cv::Point2d> corners{contour_px.front(), contour_px.back()};
  double widest = -1;
  for (size_t i = 0; i < contour_px.size(); ++i) {
    for (size_t j = i + 1; j < contour_px.size(); ++j) {
      const double d = cv::norm(contour_px[i] - contour_px[j]);
      if (d > widest) widest = d, corners = {contour_px[i], contour_px[j]};
    }
  }
  return corners;
}

/// The eye's height H for eq 3-4: the contour's extent across its corner line (0 when the
/// contour has no lid points off that line).
inline double eye_height_from_contour(const std::vector<cv::Point2d>& contour_px) {
  const auto [a, b] = eye_corners_from_contour(contour_px);
  const cv::Point2d along = (b - a) / std::max(1e-12, cv::norm(b - a));
  double lo = 0, hi = 0;
  for (const cv::Point2d& p : contour_px) {
    const double across = (p - a).x * -along.y + (p - a).y * along.x;
    lo = std::min(lo, across), hi = std::max(hi, across);
  }
  return hi - lo;
}

/// The region from a landmark detector's eye contour (its two farthest points are the corners).
inline cv::Rect eye_region_from_contour(const std::vector<cv::Point2d>& contour_px,
                                        const EyeRegionFromCornersOptions& options = {}) {
  const auto [a, b] = eye_corners_from_contour(contour_px);
  return eye_region_from_corners(a, b, options);
}

/// Where the eyes sit inside a face box, as fractions of the box (x of the region's centre from
/// the box's left, y from its top, width and height of each region). Defaults: the pupils of
/// FG-NET relative to OpenCV's haarcascade_frontalface_default boxes (769 faces found in 790
/// photographs; medians 0.295 / 0.696 across, 0.375 down; 1st-99th percentiles within the
/// regions), so the same ratios hold for that detector only.
struct EyeRegionFromFaceOptions {
  double centre_x_left = 0.295;   ///< eye on the image's left (the subject's right eye)
  double centre_x_right = 0.696;  ///< eye on the image's right
  double centre_y = 0.375;
  double width = 0.16;
  double height = 0.18;
  /// The eye's corner distance L / face-box width (median 0.166, 5th-95th 0.137-0.200): sizes
  /// the iris radii searched when no corners are known.
  double corner_distance_per_face_width = 0.166;

  void check() const {
    for (auto [value, name] :
         {std::pair{centre_x_left, "centre_x_left"}, std::pair{centre_x_right, "centre_x_right"},
          std::pair{centre_y, "centre_y"}}) {
      require(std::isfinite(value) && value > 0 && value < 1, name, "must be in (0, 1), got ", value);
    }
    for (auto [value, name] : {std::pair{width, "width"}, std::pair{height, "height"}}) {
      require(std::isfinite(value) && value > 0 && value <= 1, name, "must be in (0, 1], got ", value);
    }
    require(centre_x_left < centre_x_right, "centre_x_left", "must be left of centre_x_right");
    require(std::isfinite(corner_distance_per_face_width) && corner_distance_per_face_width > 0,
            "corner_distance_per_face_width", "must be positive, got ", corner_distance_per_face_width);
  }
};

/// Both eye regions from a face box: first the eye on the image's left, then the one on its right.
inline std::pair<cv::Rect, cv::Rect> eye_regions_from_face_box(const cv::Rect& face_box,
                                                               const EyeRegionFromFaceOptions& options = {}) {
  options.check();
  require(face_box.width > 0 && face_box.height > 0, "face_box", "must have a positive size, got ",
          face_box.width, "x", face_box.height);
  auto region_at = [&](double centre_x) {
    const double w = options.width * face_box.width, h = options.height * face_box.height;
    const double cx = face_box.x + centre_x * face_box.width,
                 cy = face_box.y + options.centre_y * face_box.height;
    return cv::Rect(int(std::lround(cx - 0.5 * w)), int(std::lround(cy - 0.5 * h)),
                    std::max(1, int(std::lround(w))), std::max(1, int(std::lround(h))));
  };
  return {region_at(options.centre_x_left), region_at(options.centre_x_right)};
}

}  // namespace rigsense::face
