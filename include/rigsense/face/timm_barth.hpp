#pragma once
// Eye centre by means of gradients (F. Timm, E. Barth, "Accurate eye centre localisation by
// means of gradients", VISAPP 2011), the in-project baseline beside the two IDOs:
//   c* = argmax_c  w_c (1/N) Σ_i max(0, d_i(c) · g_i)^2,   d_i(c) = (x_i - c) / |x_i - c|
// over the N pixels whose gradient magnitude exceeds mean + k std (g_i unit gradients), with the
// prior w_c = 255 - (smoothed image at c) favouring a dark centre (the paper's eq 3/4; the
// max(0, .) keeps only gradients pointing away from the centre, i.e. a dark disc). As in the
// authors' practice the region is first scaled to a fixed width for speed.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/detail/eye_centre_patch.hpp"
#include "rigsense/face/eye_centre_result.hpp"

namespace rigsense::face {

struct TimmBarthOptions {
  int scaled_width_px = 50;  ///< gradient window resampled to this width first (0: native)
  /// Gradients come from the region plus this share of its width on every side (the iris edge of
  /// a centre near the region's border lies outside it); centres are searched in the region only.
  double gradient_margin_per_region_width = 0.2;
  double gradient_threshold_std = 0.3;  ///< keep gradients above mean + this * std of the magnitude
  double weight_blur_sigma_px = 1.5;    ///< smoothing of the dark-centre prior (scaled pixels)
  bool use_dark_centre_weight = true;   ///< the w_c prior of the paper
  bool subpixel = true;
  double objective_for_full_confidence = 0.5;

  void check() const {
    require(scaled_width_px == 0 || scaled_width_px >= 8, "scaled_width_px", "must be 0 or >= 8, got ",
            scaled_width_px);
    require(std::isfinite(gradient_margin_per_region_width) && gradient_margin_per_region_width >= 0,
            "gradient_margin_per_region_width", "must be >= 0, got ", gradient_margin_per_region_width);
    require(std::isfinite(gradient_threshold_std), "gradient_threshold_std", "must be finite, got ",
            gradient_threshold_std);
    require(std::isfinite(weight_blur_sigma_px) && weight_blur_sigma_px >= 0, "weight_blur_sigma_px",
            "must be >= 0, got ", weight_blur_sigma_px);
    require(std::isfinite(objective_for_full_confidence) && objective_for_full_confidence > 0,
            "objective_for_full_confidence", "must be positive, got ", objective_for_full_confidence);
  }
};

inline EyeCentreResult timm_barth_centre(const cv::Mat& gray, const cv::Rect& region,
                                         const TimmBarthOptions& options = {}) {
  options.check();
  detail::check_eye_input(gray, region);
  if (!detail::mostly_inside(gray, region) || region.width < 3 || region.height < 3) {
    return detail::failed_at_region_centre(region);
  }
  const int margin = int(std::lround(options.gradient_margin_per_region_width * region.width));
  const cv::Rect window(region.x - margin, region.y - margin, region.width + 2 * margin,
                        region.height + 2 * margin);
  cv::Mat eye = detail::padded_patch(gray, region, margin);
  const double scale = options.scaled_width_px > 0 ? double(options.scaled_width_px) / window.width : 1.0;
  if (scale != 1.0) {
    cv::resize(eye, eye,
               cv::Size(options.scaled_width_px, std::max(3, int(std::lround(window.height * scale)))), 0, 0,
               scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  const double scale_x = double(eye.cols) / window.width, scale_y = double(eye.rows) / window.height;
  // Candidate centres: the region, in the scaled window's pixels.
  const int x_first = std::clamp(int(std::floor(margin * scale_x)), 0, eye.cols - 1);
  const int y_first = std::clamp(int(std::floor(margin * scale_y)), 0, eye.rows - 1);
  const int x_last = std::clamp(int(std::ceil((margin + region.width) * scale_x)) - 1, x_first, eye.cols - 1);
  const int y_last =
      std::clamp(int(std::ceil((margin + region.height) * scale_y)) - 1, y_first, eye.rows - 1);
  // Central differences, one-sided at the edges (as the authors' implementation).
  cv::Mat gx(eye.size(), CV_32F), gy(eye.size(), CV_32F);
  for (int y = 0; y < eye.rows; ++y) {
    for (int x = 0; x < eye.cols; ++x) {
      const int xl = std::max(0, x - 1), xr = std::min(eye.cols - 1, x + 1);
      const int yu = std::max(0, y - 1), yd = std::min(eye.rows - 1, y + 1);
      gx.at<float>(y, x) = (eye.at<float>(y, xr) - eye.at<float>(y, xl)) / float(xr - xl);
      gy.at<float>(y, x) = (eye.at<float>(yd, x) - eye.at<float>(yu, x)) / float(yd - yu);
    }
  }
  cv::Mat magnitude;
  cv::magnitude(gx, gy, magnitude);
  cv::Scalar mean, stddev;
  cv::meanStdDev(magnitude, mean, stddev);
  const double threshold = mean[0] + options.gradient_threshold_std * stddev[0];
  struct Gradient {
    float x, y, gx, gy;
  };
  std::vector<Gradient> gradients;
  for (int y = 0; y < eye.rows; ++y) {
    for (int x = 0; x < eye.cols; ++x) {
      const float m = magnitude.at<float>(y, x);
      if (m > threshold && m > 1e-3f) {
        gradients.push_back({float(x), float(y), gx.at<float>(y, x) / m, gy.at<float>(y, x) / m});
      }
    }
  }
  if (gradients.size() < 3) return detail::failed_at_region_centre(region);
  cv::Mat weight;
  if (options.use_dark_centre_weight) {
    cv::Mat smooth = eye;
    if (options.weight_blur_sigma_px > 0) {
      cv::GaussianBlur(eye, smooth, cv::Size(), options.weight_blur_sigma_px, options.weight_blur_sigma_px,
                       cv::BORDER_REPLICATE);
    }
    weight = 255.0f - smooth;
  }
  cv::Mat objective(eye.size(), CV_32F, cv::Scalar(0)), mean_cosine(eye.size(), CV_32F, cv::Scalar(0));
  for (int cy = y_first; cy <= y_last; ++cy) {
    for (int cx = x_first; cx <= x_last; ++cx) {
      float sum = 0;
      for (const Gradient& g : gradients) {
        const float dx = g.x - cx, dy = g.y - cy;
        const float length_sq = dx * dx + dy * dy;
        if (length_sq == 0) continue;
        const float dot = (dx * g.gx + dy * g.gy) / std::sqrt(length_sq);
        if (dot > 0) sum += dot * dot;
      }
      const float value = sum / float(gradients.size());
      mean_cosine.at<float>(cy, cx) = value;
      objective.at<float>(cy, cx) = options.use_dark_centre_weight ? value * weight.at<float>(cy, cx) : value;
    }
  }
  cv::Point best;
  double best_value = 0;
  cv::minMaxLoc(objective, nullptr, &best_value, nullptr, &best);
  if (!(best_value > 0)) return detail::failed_at_region_centre(region);
  double dx = 0, dy = 0;
  if (options.subpixel) {
    if (best.x > x_first && best.x < x_last) {
      dx = detail::parabola_offset(objective.at<float>(best.y, best.x - 1), best_value,
                                   objective.at<float>(best.y, best.x + 1));
    }
    if (best.y > y_first && best.y < y_last) {
      dy = detail::parabola_offset(objective.at<float>(best.y - 1, best.x), best_value,
                                   objective.at<float>(best.y + 1, best.x));
    }
  }
  EyeCentreResult result;
  result.success = true;
  // Scaled pixel centres map back through the resize's pixel-centre convention.
  result.centre_px = {window.x + (best.x + dx + 0.5) / scale_x - 0.5,
                      window.y + (best.y + dy + 0.5) / scale_y - 0.5};
  result.radius_px = 0;
  result.confidence =
      std::clamp(mean_cosine.at<float>(best) / options.objective_for_full_confidence, 0.0, 1.0);
  return result;
}

}  // namespace rigsense::face
