#pragma once
// Synthetic eyes with a known iris centre, for tests and benchmarks: skin, an elliptic eye
// opening (the lids) with a bright sclera, a dark iris and darker pupil clipped by the lids,
// a glint, Gaussian noise (seeded) and a blur.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>

namespace rigsense::face::detail {

struct SyntheticEye {
  cv::Size image_size{160, 120};
  cv::Point2d opening_centre_px{80, 60};  ///< centre of the eye opening (the corners' midpoint)
  double corner_distance_px = 60;         ///< L: width of the opening
  double opening_height_px = 24;          ///< lid to lid
  cv::Point2d iris_centre_px{80, 60};
  double iris_radius_px = 12;
  double skin = 160, sclera = 215, iris = 75, pupil = 35;
  double noise_sigma = 4;
  double blur_sigma_px = 0.8;
  bool glint = true;
  std::uint64_t seed = 1;

  cv::Point2d outer_corner_px() const { return opening_centre_px - cv::Point2d(0.5 * corner_distance_px, 0); }
  cv::Point2d inner_corner_px() const { return opening_centre_px + cv::Point2d(0.5 * corner_distance_px, 0); }

  /// Renders at 4x supersampling (anti-aliased edges), then adds blur and noise.
  cv::Mat render() const {
    const int s = 4;
    cv::Mat big(image_size.height * s, image_size.width * s, CV_32F, cv::Scalar(skin));
    const double a = 0.5 * corner_distance_px * s, b = 0.5 * opening_height_px * s;
    for (int y = 0; y < big.rows; ++y) {
      float* row = big.ptr<float>(y);
      for (int x = 0; x < big.cols; ++x) {
        // Sample position in image pixels (pixel centres at integers).
        const double u = (x + 0.5) / s - 0.5, v = (y + 0.5) / s - 0.5;
        const double ox = (u - opening_centre_px.x) * s / a, oy = (v - opening_centre_px.y) * s / b;
        if (ox * ox + oy * oy > 1) continue;  // skin outside the lids
        const double d = std::hypot(u - iris_centre_px.x, v - iris_centre_px.y);
        double value = sclera;
        if (d <= iris_radius_px) value = iris;
        if (d <= 0.4 * iris_radius_px) value = pupil;
        if (glint && std::hypot(u - iris_centre_px.x - 0.3 * iris_radius_px,
                                v - iris_centre_px.y + 0.3 * iris_radius_px) <= 0.12 * iris_radius_px) {
          value = 250;
        }
        row[x] = float(value);
      }
    }
    cv::Mat image;
    cv::resize(big, image, image_size, 0, 0, cv::INTER_AREA);
    if (blur_sigma_px > 0) cv::GaussianBlur(image, image, cv::Size(), blur_sigma_px);
    if (noise_sigma > 0) {
      cv::RNG rng(seed);
      cv::Mat noise(image.size(), CV_32F);
      rng.fill(noise, cv::RNG::NORMAL, 0, noise_sigma);
      image += noise;
    }
    cv::Mat out;
    image.convertTo(out, CV_8U);
    return out;
  }
};

}  // namespace rigsense::face::detail
