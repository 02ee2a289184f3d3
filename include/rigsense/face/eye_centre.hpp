#pragma once
// One entry point for the three eye-centre kernels, so callers (and the FG-NET evaluation)
// compare them on the same regions: the improved IDO (eq 3-3, the default), the classic
// Daugman IDO (eq 3-1/3-2) and the gradient means of Timm and Barth 2011.
#include <opencv2/core.hpp>

#include <string>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/daugman.hpp"
#include "rigsense/face/eye_centre_result.hpp"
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

}  // namespace rigsense::face
