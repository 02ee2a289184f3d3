#pragma once
// Depth back-projection, report 001 eq 5-2 (thesis ch. IV):
//   x / (u - u0) = y / (v - v0) = z / f   ->   X = z * ray(u, v),  ray = normalised_from_pixel(u, v)
// Output: an organised cloud, HxW CV_32FC3 (x, y, z) in metres in the depth camera frame;
// pixels without a valid reading are (NaN, NaN, NaN).
//
// Speed: without distortion the ray is separable, ray(u, v) = (a[u], b[v], 1), so the inner loop
// is an integer range check, a scale and two multiplies per pixel, four pixels at a time with
// SSE2 (detail/backproject_simd.hpp) written straight into the output; with distortion a per-pixel ray table
// is built once per camera and reused.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "rigsense/geometry/camera.hpp"
#include "rigsense/geometry/depth_image.hpp"
#include "rigsense/geometry/detail/backproject_simd.hpp"

namespace rigsense::geometry {

class DepthBackprojector {
 public:
  /// `camera` is the depth camera; its intrinsics width/height must give the image size.
  DepthBackprojector(const PinholeCamera<double>& camera, const DepthEncoding& encoding = {})
      : camera_(camera), encoding_(encoding), raw_range_(encoding) {
    const auto& K = camera_.intrinsics();
    require(K.width > 0 && K.height > 0, "camera", "intrinsics need the image size (width, height)");
    separable_ = camera_.distortion().is_zero() && K.skew == 0;
    if (separable_) {
      ray_x_.resize(K.width);
      ray_y_.resize(K.height);
      for (int u = 0; u < K.width; ++u) ray_x_[u] = float((u - K.cx) / K.fx);
      ray_x0_one_.resize(size_t(K.width) * 3);
      for (int u = 0; u < K.width; ++u) {
        ray_x0_one_[3 * u] = ray_x_[u];
        ray_x0_one_[3 * u + 2] = 1.0f;
      }
      for (int v = 0; v < K.height; ++v) ray_y_[v] = float((v - K.cy) / K.fy);
    } else {
      ray_xy_.resize(size_t(K.width) * K.height * 2);
      for (int v = 0; v < K.height; ++v) {
        for (int u = 0; u < K.width; ++u) {
          const Eigen::Vector2d xy = camera_.normalised_from_pixel({double(u), double(v)});
          ray_xy_[(size_t(v) * K.width + u) * 2] = float(xy.x());
          ray_xy_[(size_t(v) * K.width + u) * 2 + 1] = float(xy.y());
        }
      }
    }
  }

  const PinholeCamera<double>& camera() const { return camera_; }
  const DepthEncoding& encoding() const { return encoding_; }

  /// The whole image -> HxW CV_32FC3. `cloud` is reused when it already has that shape.
  void backproject(const cv::Mat& depth, cv::Mat& cloud) const {
    check_image(depth);
    backproject_region(depth, cv::Rect(0, 0, depth.cols, depth.rows), cloud);
  }
  cv::Mat backproject(const cv::Mat& depth) const {
    cv::Mat cloud;
    backproject(depth, cloud);
    return cloud;
  }

  /// Only `region` (pixel coordinates of the full image) -> region-sized CV_32FC3.
  void backproject_region(const cv::Mat& depth, const cv::Rect& region, cv::Mat& cloud) const {
    check_image(depth);
    require(
        region.width > 0 && region.height > 0 && (region & cv::Rect(0, 0, depth.cols, depth.rows)) == region,
        "region", "must be a non-empty rectangle inside the ", depth.cols, "x", depth.rows, " image, got (",
        region.x, ", ", region.y, ", ", region.width, ", ", region.height, ")");
    cloud.create(region.height, region.width, CV_32FC3);
    if (depth.type() == CV_16UC1) {
      run_rows<uint16_t>(depth, region, cloud,
                         [this](const uint16_t* row, int u) { return raw_range_.metres(row[u]); });
    } else {
      run_rows<float>(depth, region, cloud,
                      [this](const float* row, int u) { return valid_depth_or_nan(row[u], encoding_); });
    }
  }

  /// Selected pixels (N x 2, (u, v), rounded to the nearest pixel) -> N x 3 points (NaN rows
  /// where the reading is invalid). Pixels outside the image throw InvalidArgument.
  Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> backproject_pixels(
      const cv::Mat& depth,
      const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>& pixels) const {
    check_image(depth);
    Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> points(pixels.rows(), 3);
    for (Eigen::Index i = 0; i < pixels.rows(); ++i) {
      require(pixels.row(i).allFinite(), "pixels", "row ", i, " is not finite");
      const int u = int(std::lround(pixels(i, 0))), v = int(std::lround(pixels(i, 1)));
      require(u >= 0 && v >= 0 && u < depth.cols && v < depth.rows, "pixels", "row ", i, " (", pixels(i, 0),
              ", ", pixels(i, 1), ") is outside the ", depth.cols, "x", depth.rows, " image");
      const float z = depth.type() == CV_16UC1 ? raw_range_.metres(depth.at<uint16_t>(v, u))
                                               : valid_depth_or_nan(depth.at<float>(v, u), encoding_);
      const Eigen::Vector2f xy = ray(u, v);
      points.row(i) << xy.x() * z, xy.y() * z, z;
    }
    return points;
  }

  /// The normalised ray (x/z, y/z) of pixel (u, v).
  Eigen::Vector2f ray(int u, int v) const {
    if (separable_) return {ray_x_[u], ray_y_[v]};
    const size_t i = (size_t(v) * camera_.intrinsics().width + u) * 2;
    return {ray_xy_[i], ray_xy_[i + 1]};
  }

 private:
  void check_image(const cv::Mat& depth) const {
    require_depth_image(depth);
    const auto& K = camera_.intrinsics();
    require(depth.cols == K.width && depth.rows == K.height, "depth", "is ", depth.cols, "x", depth.rows,
            " but the camera intrinsics are for ", K.width, "x", K.height);
  }

  template <typename Pixel, typename MetresOf>
  void run_rows(const cv::Mat& depth, const cv::Rect& region, cv::Mat& cloud, MetresOf metres_of) const {
    for (int r = 0; r < region.height; ++r) {
      const int v = region.y + r;
      const Pixel* row = depth.ptr<Pixel>(v);
      float* out = cloud.ptr<float>(r);
      if (separable_) {
        const float ray_y = ray_y_[v];
        const float* ray_x = ray_x_.data() + region.x;
        const int done =
            simd_row(row + region.x, ray_x0_one_.data() + 3 * region.x, ray_y, region.width, out);
        for (int c = done; c < region.width; ++c) {
          const float z = metres_of(row, region.x + c);
          out[3 * c] = ray_x[c] * z;
          out[3 * c + 1] = ray_y * z;
          out[3 * c + 2] = z;
        }
      } else {
        const float* rays = ray_xy_.data() + size_t(v) * camera_.intrinsics().width * 2;
        for (int c = 0, u = region.x; c < region.width; ++c, ++u) {
          const float z = metres_of(row, u);
          out[3 * c] = rays[2 * u] * z;
          out[3 * c + 1] = rays[2 * u + 1] * z;
          out[3 * c + 2] = z;
        }
      }
    }
  }

  // The vectorised part of a separable row; returns how many pixels it did.
  int simd_row(const uint16_t* depth, const float* ray_x0_one, float ray_y, int count, float* out) const {
#if defined(RIGSENSE_HAVE_SSE2_BACKPROJECT)
    const auto& r = raw_range_;
    return detail::backproject_row_u16(depth, ray_x0_one, ray_y, r.metres_per_raw, r.raw_exclusive_min,
                                       r.raw_inclusive_max, count, out);
#else
    return 0;
#endif
  }
  int simd_row(const float* depth, const float* ray_x0_one, float ray_y, int count, float* out) const {
#if defined(RIGSENSE_HAVE_SSE2_BACKPROJECT)
    const float lo = float(encoding_.min_depth_m), hi = float(std::min(encoding_.max_depth_m, 3.0e38));
    return detail::backproject_row_f32(depth, ray_x0_one, ray_y, lo, hi, count, out);
#else
    return 0;
#endif
  }

  PinholeCamera<double> camera_;
  DepthEncoding encoding_;
  RawDepthRange raw_range_;
  bool separable_ = true;
  std::vector<float> ray_x_, ray_y_, ray_xy_;
  std::vector<float> ray_x0_one_;  // (ray_x, 0, 1) per column, for the SIMD rows
};

/// One-shot back-projection of a whole depth image (builds the tables each call; keep a
/// DepthBackprojector for a stream).
inline cv::Mat backproject(const cv::Mat& depth, const Intrinsics<double>& intrinsics,
                           const DepthEncoding& encoding = {}) {
  require_depth_image(depth);
  Intrinsics<double> sized = intrinsics;
  if (sized.width == 0 && sized.height == 0) {
    sized.width = depth.cols;
    sized.height = depth.rows;
  }
  return DepthBackprojector(PinholeCamera<double>(sized), encoding).backproject(depth);
}

}  // namespace rigsense::geometry
