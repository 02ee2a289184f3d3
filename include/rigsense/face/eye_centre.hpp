#pragma once
// One entry point for the three eye-centre kernels, so callers (and the FG-NET evaluation)
// compare them on the same regions: the improved IDO (eq 3-3, the default), the classic
// Daugman IDO (eq 3-1/3-2) and the gradient means of Timm and Barth 2011.
#include <opencv2/core.hpp>

#include <string>
#include <tuple>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/daugman.hpp"
#include "rigsense/face/eye_cascade_regions.hpp"
#include "rigsense/face/eye_centre_result.hpp"
#include "rigsense/face/eye_region.hpp"
#include "rigsense/face/ido.hpp"
#include "rigsense/face/timm_barth.hpp"

namespace rigsense::face {

enum class EyeCentreMethod { improved_ido, daugman, gradient };

/// "ido", "daugman" or "gradient" (the Python names); throws InvalidArgument naming `method`.
inline EyeCentreMethod eye_centre_method_from_name(const std::string& name) {
  if (name == "ido") return EyeCentreMethod::improved_ido;
  if (name == "daugman") return EyeCentreMethod::daugman;
  if (name == "gradient") return EyeCentreMethod::gradient;
  throw InvalidArgument("method: must be 'ido', 'daugman' or 'gradient', got '" + name + "'");
}

inline EyeCentreResult locate_eye_centre(const cv::Mat& gray, const cv::Rect& region,
                                         EyeCentreMethod method = EyeCentreMethod::improved_ido,
                                         const ImprovedIdoOptions& ido = {},
                                         const DaugmanOptions& daugman = {},
                                         const TimmBarthOptions& gradient = {}) {
  switch (method) {
    case EyeCentreMethod::daugman:
      return daugman_ido(gray, region, daugman);
    case EyeCentreMethod::gradient:
      return timm_barth_centre(gray, region, gradient);
    case EyeCentreMethod::improved_ido:
    default:
      return improved_ido(gray, region, ido);
  }
}

/// The radius range of a region from corners (a share of its width 0.7 L), for an eye whose
/// corner distance is only estimated, widened by `spread` on both ends for the estimate's error.
template <typename Options>
Options with_radii_for_corner_distance(Options options, double corner_distance_px, double spread = 0.15) {
  const EyeRegionFromCornersOptions corners;
  const double region_width = corners.width_per_corner_distance * corner_distance_px;
  options.r_min_px = std::max(1.0, (1 - spread) * options.r_min_per_region_width * region_width);
  options.r_max_px = std::max(options.r_min_px, (1 + spread) * options.r_max_per_region_width * region_width);
  return options;
}

/// Both eye centres from a face box alone (protocol (b): no landmarks): the anthropometric
/// regions of eye_regions_from_face_box, radii from the corner distance the box implies.
/// First the eye on the image's left. Landmarks' eye corners, when they exist, give better
/// regions through eye_region_from_corners.
/// With `eye_cascade` (may be null) the regions come from OpenCV's eye cascade where it finds an
/// eye (eye_cascade_regions.hpp), else from the face box's proportions.
inline std::pair<EyeCentreResult, EyeCentreResult> locate_eyes_in_face_box(
    const cv::Mat& gray, const cv::Rect& face_box, EyeCentreMethod method = EyeCentreMethod::improved_ido,
    const EyeRegionFromFaceOptions& regions = {}, const ImprovedIdoOptions& ido = {},
    const DaugmanOptions& daugman = {}, const TimmBarthOptions& gradient = {},
    EyeCascadeRegions* eye_cascade = nullptr) {
  detail::check_eye_input(gray, face_box);
  cv::Rect left, right;
  if (eye_cascade) {
    const EyeRegionsInFace found = eye_cascade->regions(gray, face_box, regions);
    left = found.left, right = found.right;
  } else {
    std::tie(left, right) = eye_regions_from_face_box(face_box, regions);
  }
  const double corner_distance_px = regions.corner_distance_per_face_width * face_box.width;
  const ImprovedIdoOptions ido_sized = with_radii_for_corner_distance(ido, corner_distance_px);
  const DaugmanOptions daugman_sized = with_radii_for_corner_distance(daugman, corner_distance_px);
  // Timm-Barth has no radius; its gradient window grows with the wider region on its own.
  return {locate_eye_centre(gray, left, method, ido_sized, daugman_sized, gradient),
          locate_eye_centre(gray, right, method, ido_sized, daugman_sized, gradient)};
}

}  // namespace rigsense::face
