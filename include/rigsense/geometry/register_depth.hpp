#pragma once
// Depth-to-colour registration (report 001 §5.2: "modify every pixel in the depth image ... to
// make them aligned with the pixels in RGB image"):
//   X_depth = z * ray_depth(u, v)                         back-projection (eq 5-2)
//   X_colour = colour_from_depth * X_depth                rigid move between the two sensors
//   (u', v') = round(project_colour(X_colour))           the colour camera, with its distortion
//   registered(u', v') = min over everything landing there of X_colour.z   (z-buffer: the nearest
//   surface wins, so a far wall never shows through a near object)
// Output: CV_32FC1 metres on the colour image grid, NaN where nothing landed (holes stay holes).
#include <limits>
#include <opencv2/core.hpp>

#include "rigsense/geometry/backproject.hpp"
#include "rigsense/geometry/camera.hpp"
#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::geometry {

struct RegistrationOptions {
  DepthEncoding encoding;  ///< how the input depth encodes metres
  /// Each depth pixel also fills its right, lower and lower-right neighbours in the colour image
  /// (when they are farther or empty), closing the one-pixel cracks a forward map leaves when
  /// the colour image is as fine as the depth image or finer. Off gives the bare map.
  bool fill_cracks = false;
};

class DepthToColourRegistration {
 public:
  DepthToColourRegistration(const PinholeCamera<double>& depth_camera,
                            const PinholeCamera<double>& colour_camera,
                            const RigidTransform<double>& colour_from_depth, cv::Size colour_size,
                            const RegistrationOptions& options = {})
      : backprojector_(depth_camera, options.encoding),
        colour_camera_(colour_camera),
        colour_from_depth_(colour_from_depth),
        colour_size_(colour_size),
        options_(options) {
    require(colour_size.width > 0 && colour_size.height > 0, "colour_size", "must be positive, got ",
            colour_size.width, "x", colour_size.height);
    colour_distorted_ = !colour_camera.distortion().is_zero();
  }

  /// Depth (the depth camera's image) -> CV_32FC1 metres on the colour grid, NaN holes.
  void register_depth(const cv::Mat& depth, cv::Mat& registered) const {
    backprojector_.backproject(depth, cloud_);
    registered.create(colour_size_, CV_32FC1);
    registered.setTo(std::numeric_limits<float>::infinity());
    const Eigen::Matrix3f R = colour_from_depth_.rotation().cast<float>();
    const Eigen::Vector3f t = colour_from_depth_.translation().cast<float>();
    const auto& K = colour_camera_.intrinsics();
    const float fx = float(K.fx), fy = float(K.fy), cx = float(K.cx), cy = float(K.cy), skew = float(K.skew);
    const int width = colour_size_.width, height = colour_size_.height;
    const int reach = options_.fill_cracks ? 2 : 1;
    for (int v = 0; v < cloud_.rows; ++v) {
      const float* p = cloud_.ptr<float>(v);
      for (int u = 0; u < cloud_.cols; ++u, p += 3) {
        if (!(p[2] == p[2])) continue;  // NaN: no reading
        const Eigen::Vector3f q = R * Eigen::Map<const Eigen::Vector3f>(p) + t;
        if (!(q.z() > 0)) continue;
        float x = q.x() / q.z(), y = q.y() / q.z();
        if (colour_distorted_) {
          const Eigen::Vector2d d = colour_camera_.distortion().distort({double(x), double(y)});
          x = float(d.x());
          y = float(d.y());
        }
        const int uc = int(std::lround(fx * x + skew * y + cx));
        const int vc = int(std::lround(fy * y + cy));
        for (int dv = 0; dv < reach; ++dv) {
          if (unsigned(vc + dv) >= unsigned(height)) continue;
          float* out = registered.ptr<float>(vc + dv);
          for (int du = 0; du < reach; ++du) {
            if (unsigned(uc + du) >= unsigned(width)) continue;
            float& cell = out[uc + du];
            if (q.z() < cell) cell = q.z();
          }
        }
      }
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    registered.forEach<float>([nan](float& z, const int*) {
      if (std::isinf(z)) z = nan;
    });
  }

  cv::Mat register_depth(const cv::Mat& depth) const {
    cv::Mat registered;
    register_depth(depth, registered);
    return registered;
  }

  const DepthBackprojector& backprojector() const { return backprojector_; }

 private:
  DepthBackprojector backprojector_;
  PinholeCamera<double> colour_camera_;
  RigidTransform<double> colour_from_depth_;
  cv::Size colour_size_;
  RegistrationOptions options_;
  bool colour_distorted_ = false;
  mutable cv::Mat cloud_;  // scratch, reused between frames (one registration per thread)
};

/// One-shot registration (builds the depth camera's tables each call).
inline cv::Mat register_depth(const cv::Mat& depth, const PinholeCamera<double>& depth_camera,
                              const PinholeCamera<double>& colour_camera,
                              const RigidTransform<double>& colour_from_depth, cv::Size colour_size,
                              const RegistrationOptions& options = {}) {
  return DepthToColourRegistration(depth_camera, colour_camera, colour_from_depth, colour_size, options)
      .register_depth(depth);
}

}  // namespace rigsense::geometry
