#pragma once
// The classic integro-differential operator of Daugman (report 001 eq 3-1, discretised as 3-2):
//   max over (n Δr, x0, y0) of | (1/Δr) Σ_k (G_σ((n-k)Δr) - G_σ((n-k-1)Δr)) Σ_m I(x0 + kΔr cos mΔθ,
//                                                                            y0 + kΔr sin mΔθ) |
// with the contour sum normalised by its sample count (the 1 / 2πr of eq 3-1) and restricted to
// two opposing cones centred on the horizontal (the eyelids). The in-project baseline for the
// improved IDO: same radius range and centre grid, bilinear samples every Δθ.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/detail/eye_centre_patch.hpp"
#include "rigsense/face/eye_centre_result.hpp"
#include "rigsense/face/ido.hpp"

namespace rigsense::face {

struct DaugmanOptions {
  /// Radius range as in ImprovedIdoOptions (0: from the region width by the same ratios).
  double r_min_px = 0, r_max_px = 0;
  double r_min_per_region_width = 0.28, r_max_per_region_width = 0.38;
  double radius_step_px = 1.0;        ///< Δr
  double angle_step_deg = 2.0;        ///< Δθ along the arcs
  double arc_half_angle_deg = 45;     ///< the two 90 deg cones of eq 3-1
  double gaussian_sigma_steps = 1.0;  ///< σ of G_σ in units of Δr (0: no smoothing)
  double pre_blur_sigma_px = 1.0;
  bool subpixel = true;
  double min_contrast = 0.02;  ///< peak derivative / mean intensity below this: success = false
  double contrast_for_full_confidence = 0.3;

  void check() const {
    ImprovedIdoOptions radii;
    radii.r_min_px = r_min_px, radii.r_max_px = r_max_px;
    radii.r_min_per_region_width = r_min_per_region_width,
    radii.r_max_per_region_width = r_max_per_region_width;
    radii.check();
    require(std::isfinite(radius_step_px) && radius_step_px > 0, "radius_step_px", "must be positive, got ",
            radius_step_px);
    require(std::isfinite(angle_step_deg) && angle_step_deg > 0 && angle_step_deg <= 45, "angle_step_deg",
            "must be in (0, 45], got ", angle_step_deg);
    require(std::isfinite(arc_half_angle_deg) && arc_half_angle_deg > 0 && arc_half_angle_deg <= 90,
            "arc_half_angle_deg", "must be in (0, 90], got ", arc_half_angle_deg);
    require(std::isfinite(gaussian_sigma_steps) && gaussian_sigma_steps >= 0, "gaussian_sigma_steps",
            "must be >= 0, got ", gaussian_sigma_steps);
    require(std::isfinite(pre_blur_sigma_px) && pre_blur_sigma_px >= 0, "pre_blur_sigma_px",
            "must be >= 0, got ", pre_blur_sigma_px);
    require(std::isfinite(contrast_for_full_confidence) && contrast_for_full_confidence > 0,
            "contrast_for_full_confidence", "must be positive, got ", contrast_for_full_confidence);
  }

  std::pair<int, int> radius_range(int region_width_px) const {
    ImprovedIdoOptions radii;
    radii.r_min_px = r_min_px, radii.r_max_px = r_max_px;
    radii.r_min_per_region_width = r_min_per_region_width,
    radii.r_max_per_region_width = r_max_per_region_width;
    return radii.radius_range(region_width_px);
  }
};

inline EyeCentreResult daugman_ido(const cv::Mat& gray, const cv::Rect& region,
                                   const DaugmanOptions& options = {}) {
  options.check();
  detail::check_eye_input(gray, region);
  if (!detail::mostly_inside(gray, region)) return detail::failed_at_region_centre(region);
  const auto [r_min, r_max] = options.radius_range(region.width);
  const double dr = options.radius_step_px;
  // Radii sampled: one step below r_min (for the first derivative) up to r_max, plus the
  // Gaussian's support on both sides so the smoothed derivative is defined over [r_min, r_max].
  const int support = int(std::ceil(3 * options.gaussian_sigma_steps));
  const int n_first = int(std::floor(r_min / dr)) - 1 - support,
            n_last = int(std::ceil(r_max / dr)) + support;
  const int margin = int(std::ceil(n_last * dr)) + 2;
  cv::Mat patch = detail::padded_patch(gray, region, margin);
  if (options.pre_blur_sigma_px > 0) {
    cv::GaussianBlur(patch, patch, cv::Size(), options.pre_blur_sigma_px, options.pre_blur_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  // Angles of the two cones: around 0 and around π.
  std::vector<double> cosines, sines;
  const double half = options.arc_half_angle_deg * CV_PI / 180, step = options.angle_step_deg * CV_PI / 180;
  for (double side : {0.0, CV_PI}) {
    for (double a = -half; a <= half + 1e-9; a += step) {
      cosines.push_back(std::cos(side + a));
      sines.push_back(std::sin(side + a));
    }
  }
  auto bilinear = [&](double x, double y) {
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    const float fx = float(x - x0), fy = float(y - y0);
    const float* row0 = patch.ptr<float>(y0);
    const float* row1 = patch.ptr<float>(y0 + 1);
    return (1 - fy) * ((1 - fx) * row0[x0] + fx * row0[x0 + 1]) +
           fy * ((1 - fx) * row1[x0] + fx * row1[x0 + 1]);
  };
  // Gaussian weights over k (the smoothing of eq 3-2), normalised to sum 1.
  std::vector<double> gaussian(2 * support + 1, 1.0);
  if (support > 0) {
    double total = 0;
    for (int k = -support; k <= support; ++k) {
      gaussian[k + support] =
          std::exp(-0.5 * k * k / (options.gaussian_sigma_steps * options.gaussian_sigma_steps));
      total += gaussian[k + support];
    }
    for (double& g : gaussian) g /= total;
  }
  const int n_radii = n_last - n_first + 1;
  std::vector<double> contour(n_radii), derivative(n_radii);
  cv::Mat score(region.size(), CV_64F), best_radius(region.size(), CV_64F), mean_level(region.size(), CV_64F);
  for (int y = 0; y < region.height; ++y) {
    for (int x = 0; x < region.width; ++x) {
      const double cx = margin + x, cy = margin + y;
      for (int i = 0; i < n_radii; ++i) {
        const double radius = std::max(0.0, (n_first + i) * dr);
        double sum = 0;
        for (size_t m = 0; m < cosines.size(); ++m)
          sum += bilinear(cx + radius * cosines[m], cy + radius * sines[m]);
        contour[i] = sum / double(cosines.size());
      }
      for (int i = 1; i < n_radii; ++i) derivative[i] = (contour[i] - contour[i - 1]) / dr;
      double peak = -1, peak_radius = r_min;
      for (int i = 1 + support; i + support < n_radii; ++i) {
        const double radius = (n_first + i) * dr;
        if (radius < r_min || radius > r_max) continue;
        double smoothed = 0;
        for (int k = -support; k <= support; ++k) smoothed += gaussian[k + support] * derivative[i + k];
        if (std::abs(smoothed) > peak) peak = std::abs(smoothed), peak_radius = radius;
      }
      score.at<double>(y, x) = peak;
      best_radius.at<double>(y, x) = peak_radius;
      mean_level.at<double>(y, x) = contour[n_radii - 1];
    }
  }
  cv::Point best;
  double best_score = 0;
  cv::minMaxLoc(score, nullptr, &best_score, nullptr, &best);
  // Contrast: the derivative peak, over a radius step, relative to the outer contour's level.
  const double contrast = best_score * dr / (mean_level.at<double>(best) + 1.0);
  if (!(contrast >= options.min_contrast)) return detail::failed_at_region_centre(region);
  double dx = 0, dy = 0;
  if (options.subpixel) {
    if (best.x > 0 && best.x + 1 < region.width) {
      dx = detail::parabola_offset(score.at<double>(best.y, best.x - 1), best_score,
                                   score.at<double>(best.y, best.x + 1));
    }
    if (best.y > 0 && best.y + 1 < region.height) {
      dy = detail::parabola_offset(score.at<double>(best.y - 1, best.x), best_score,
                                   score.at<double>(best.y + 1, best.x));
    }
  }
  EyeCentreResult result;
  result.success = true;
  result.centre_px = {region.x + best.x + dx, region.y + best.y + dy};
  result.radius_px = best_radius.at<double>(best);
  result.confidence = std::clamp(contrast / options.contrast_for_full_confidence, 0.0, 1.0);
  return result;
}

}  // namespace rigsense::face
