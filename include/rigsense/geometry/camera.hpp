#pragma once
// Pinhole camera with OpenCV's distortion model (k1 k2 p1 p2 k3 k4 k5 k6, the rational model;
// zeros where a calibration gives fewer). Pixels: u right, v down, origin at the centre of the
// top-left pixel (OpenCV). Camera frame: x right, y down, z forward, metres.
//   normalised (x, y) = (X / Z, Y / Z)
//   distorted  (xd, yd) = radial * (x, y) + tangential            (OpenCV's projectPoints)
//   pixel      u = fx xd + skew yd + cx,   v = fy yd + cy
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>

#include "rigsense/core/errors.hpp"

namespace rigsense::geometry {

template <typename Scalar>
struct Intrinsics {
  Scalar fx = 0, fy = 0, cx = 0, cy = 0, skew = 0;
  int width = 0, height = 0;  ///< image size in pixels (0 when unknown)

  /// Throws InvalidArgument naming the field that is non-finite or non-positive.
  void check(const char* argument = "intrinsics") const {
    for (auto [value, name] : {std::pair{fx, "fx"}, std::pair{fy, "fy"}, std::pair{cx, "cx"},
                               std::pair{cy, "cy"}, std::pair{skew, "skew"}}) {
      require(std::isfinite(value), argument, name, " must be finite, got ", value);
    }
    require(fx > 0 && fy > 0, argument, "focal lengths must be positive, got fx=", fx, " fy=", fy);
    require(width >= 0 && height >= 0, argument, "image size must not be negative, got ", width, "x", height);
  }

  /// The 3x3 camera matrix K.
  Eigen::Matrix<Scalar, 3, 3> matrix() const {
    Eigen::Matrix<Scalar, 3, 3> K;
    K << fx, skew, cx, 0, fy, cy, 0, 0, 1;
    return K;
  }

  /// From a 3x3 camera matrix; throws unless it is upper-triangular with K(2,2) = 1.
  static Intrinsics from_matrix(const Eigen::Matrix<Scalar, 3, 3>& K, int width = 0, int height = 0) {
    require(K.allFinite(), "K", "must be finite");
    require(K(1, 0) == 0 && K(2, 0) == 0 && K(2, 1) == 0 && std::abs(K(2, 2) - 1) < Scalar(1e-9), "K",
            "must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]]");
    Intrinsics out{K(0, 0), K(1, 1), K(0, 2), K(1, 2), K(0, 1), width, height};
    out.check("K");
    return out;
  }

  template <typename Other>
  Intrinsics<Other> cast() const {
    return {Other(fx), Other(fy), Other(cx), Other(cy), Other(skew), width, height};
  }
};

/// OpenCV's coefficient order: k1, k2, p1, p2, k3, k4, k5, k6.
template <typename Scalar>
struct Distortion {
  std::array<Scalar, 8> coefficients{};

  bool is_zero() const {
    for (Scalar c : coefficients) {
      if (c != 0) return false;
    }
    return true;
  }
  void check(const char* argument = "distortion") const {
    for (Scalar c : coefficients) require(std::isfinite(c), argument, "coefficients must be finite");
  }

  /// Distorts normalised coordinates (OpenCV's projectPoints model).
  Eigen::Matrix<Scalar, 2, 1> distort(const Eigen::Matrix<Scalar, 2, 1>& xy) const {
    const auto& [k1, k2, p1, p2, k3, k4, k5, k6] = coefficients;
    const Scalar x = xy.x(), y = xy.y();
    const Scalar r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const Scalar radial = (1 + k1 * r2 + k2 * r4 + k3 * r6) / (1 + k4 * r2 + k5 * r4 + k6 * r6);
    return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
            y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
  }

  /// Inverts distort() by Gauss-Newton on the 2x2 Jacobian (numerical), which converges for
  /// strong distortion where OpenCV's fixed-point iteration stalls. NaN when it diverges.
  Eigen::Matrix<Scalar, 2, 1> undistort(const Eigen::Matrix<Scalar, 2, 1>& distorted) const {
    using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
    if (is_zero()) return distorted;
    Vector2 xy = distorted;
    const Scalar h = std::sqrt(std::numeric_limits<Scalar>::epsilon());
    for (int iteration = 0; iteration < 20; ++iteration) {
      const Vector2 residual = distort(xy) - distorted;
      if (residual.squaredNorm() < Scalar(1e-24)) break;
      Eigen::Matrix<Scalar, 2, 2> J;
      J.col(0) = (distort(xy + Vector2(h, 0)) - distort(xy - Vector2(h, 0))) / (2 * h);
      J.col(1) = (distort(xy + Vector2(0, h)) - distort(xy - Vector2(0, h))) / (2 * h);
      xy -= J.partialPivLu().solve(residual);
      if (!xy.allFinite()) break;
    }
    if (!xy.allFinite() || (distort(xy) - distorted).norm() > Scalar(1e-6)) {
      return Vector2::Constant(std::numeric_limits<Scalar>::quiet_NaN());
    }
    return xy;
  }

  template <typename Other>
  Distortion<Other> cast() const {
    Distortion<Other> out;
    for (size_t i = 0; i < coefficients.size(); ++i) out.coefficients[i] = Other(coefficients[i]);
    return out;
  }
};

template <typename Scalar>
class PinholeCamera {
 public:
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  PinholeCamera() = default;
  explicit PinholeCamera(const Intrinsics<Scalar>& intrinsics, const Distortion<Scalar>& distortion = {})
      : intrinsics_(intrinsics), distortion_(distortion) {
    intrinsics_.check();
    distortion_.check();
  }

  const Intrinsics<Scalar>& intrinsics() const { return intrinsics_; }
  const Distortion<Scalar>& distortion() const { return distortion_; }

  /// Normalised image coordinates (x/z, y/z) -> pixel, distortion applied.
  Vector2 pixel_from_normalised(const Vector2& xy) const {
    const Vector2 d = distortion_.distort(xy);
    return {intrinsics_.fx * d.x() + intrinsics_.skew * d.y() + intrinsics_.cx,
            intrinsics_.fy * d.y() + intrinsics_.cy};
  }

  /// Pixel -> normalised image coordinates on the z = 1 plane, distortion removed.
  Vector2 normalised_from_pixel(const Vector2& pixel) const {
    const Scalar yd = (pixel.y() - intrinsics_.cy) / intrinsics_.fy;
    const Scalar xd = (pixel.x() - intrinsics_.cx - intrinsics_.skew * yd) / intrinsics_.fx;
    return distortion_.undistort(Vector2(xd, yd));
  }

  /// A point in the camera frame -> pixel. NaN for points on or behind the z = 0 plane.
  Vector2 project(const Vector3& x_in_cam) const {
    if (!(x_in_cam.z() > 0)) return Vector2::Constant(std::numeric_limits<Scalar>::quiet_NaN());
    return pixel_from_normalised(x_in_cam.template head<2>() / x_in_cam.z());
  }

  /// Pixel -> ray direction (x, y, 1) in the camera frame.
  Vector3 unproject(const Vector2& pixel) const { return normalised_from_pixel(pixel).homogeneous(); }

  /// Pixel at depth z (metres along the optical axis, as a depth camera measures) -> point.
  /// This is report 001 eq 5-2: x / (u - u0) = y / (v - v0) = z / f.
  Vector3 unproject(const Vector2& pixel, Scalar depth_z) const { return unproject(pixel) * depth_z; }

  /// A distorted pixel -> where an ideal (distortion-free) camera with the same K sees it.
  Vector2 undistort_pixel(const Vector2& pixel) const {
    const Vector2 xy = normalised_from_pixel(pixel);
    return {intrinsics_.fx * xy.x() + intrinsics_.skew * xy.y() + intrinsics_.cx,
            intrinsics_.fy * xy.y() + intrinsics_.cy};
  }

  template <typename Other>
  PinholeCamera<Other> cast() const {
    return PinholeCamera<Other>(intrinsics_.template cast<Other>(), distortion_.template cast<Other>());
  }

 private:
  Intrinsics<Scalar> intrinsics_;
  Distortion<Scalar> distortion_;
};

using PinholeCamerad = PinholeCamera<double>;

}  // namespace rigsense::geometry
