#pragma once
// What every pose estimator of this module returns (EPnP, refinement, EPnP with resampling,
// robust PnP, POSIT), and the shared checks and reprojection helpers.
//
// Frames: the pose is cam_from_world, x_in_cam = R x_in_world + t (OpenCV's solvePnP direction).
// Report 001 eq 5-3 "P = R P' + t" is its inverse, world_from_cam().
// Pixels follow camera.hpp: u right, v down, origin at the centre of the top-left pixel, no
// distortion (undistort pixels first with PinholeCamera::undistort_pixel).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <string>

#include "rigsense/core/errors.hpp"
#include "rigsense/geometry/camera.hpp"
#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::geometry {

/// N 3-D points, one per row (numpy (N, 3) layout).
template <typename Scalar>
using PnPPoints = Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// N pixels (u, v), one per row (numpy (N, 2) layout).
template <typename Scalar>
using PnPPixels = Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::RowMajor>;
/// One flag per correspondence (numpy (N,) bool).
using PnPMask = Eigen::Matrix<bool, Eigen::Dynamic, 1>;

namespace detail {
/// Keeps a parameter out of template argument deduction (std::type_identity is C++20).
template <typename T>
struct non_deduced {
  using type = T;
};
template <typename T>
using non_deduced_t = typename non_deduced<T>::type;
}  // namespace detail

template <typename Scalar>
using PointsRef = Eigen::Ref<const PnPPoints<detail::non_deduced_t<Scalar>>>;
template <typename Scalar>
using PixelsRef = Eigen::Ref<const PnPPixels<detail::non_deduced_t<Scalar>>>;

/// A camera pose: cam_from_world (x_in_cam = R x_in_world + t).
template <typename Scalar>
struct Pose {
  RigidTransform<Scalar> cam_from_world;

  const Eigen::Matrix<Scalar, 3, 3>& R() const { return cam_from_world.rotation(); }
  const Eigen::Matrix<Scalar, 3, 1>& t() const { return cam_from_world.translation(); }
  /// Report 001 eq 5-3's direction: x_in_world = world_from_cam * x_in_cam.
  RigidTransform<Scalar> world_from_cam() const { return cam_from_world.inverse(); }
  /// Where the camera centre is in the world frame, -R^T t.
  Eigen::Matrix<Scalar, 3, 1> centre_in_world() const { return -(R().transpose() * t()); }
};

/// The result of every estimator: `success` false (with `message`) is an expected miss, never
/// a pose to use. `reprojection_errors_px` holds every pair's error against `pose`, +inf for a
/// point on or behind the camera plane.
template <typename Scalar>
struct PoseResult {
  bool success = false;
  Pose<Scalar> pose;
  PnPMask inlier_mask;                                              ///< pairs that support the pose
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> reprojection_errors_px;  ///< per pair, pixels
  int num_inliers = 0;
  int iterations = 0;  ///< loops, hypotheses, LM steps or POSIT rounds (estimator-specific)
  Scalar rms_inlier_error_px = std::numeric_limits<Scalar>::quiet_NaN();
  std::string message;  ///< why success is false (empty on success)
};

/// Throws InvalidArgument unless the pairs agree in count, number at least `min_pairs`, and are
/// finite; and unless the intrinsics are valid.
template <typename Scalar>
void check_pnp_input(const PointsRef<Scalar>& points_world, const PixelsRef<Scalar>& pixels,
                     const Intrinsics<Scalar>& intrinsics, Eigen::Index min_pairs,
                     const char* points_name = "points_world") {
  require(points_world.rows() == pixels.rows(), "pixels", "must have one row per point (",
          points_world.rows(), " points), got ", pixels.rows());
  require(points_world.rows() >= min_pairs, points_name, "needs at least ", min_pairs, " pairs, got ",
          points_world.rows());
  for (Eigen::Index i = 0; i < points_world.rows(); ++i) {
    require(points_world.row(i).allFinite(), points_name, "row ", i, " is not finite");
    require(pixels.row(i).allFinite(), "pixels", "row ", i, " is not finite");
  }
  intrinsics.check("K");
}

/// Pixel -> normalised image coordinates (x/z, y/z), inverting K (skew included).
template <typename Scalar>
Eigen::Matrix<Scalar, 2, 1> normalised_from_pixel(const Intrinsics<Scalar>& K, Scalar u, Scalar v) {
  const Scalar y = (v - K.cy) / K.fy;
  return {(u - K.cx - K.skew * y) / K.fx, y};
}

/// Squared pixel error of one pair under (R, t), the one reprojection cost the PnP solvers
/// share; +inf when the point is not in front.
template <typename Scalar>
Scalar squared_reprojection_error_px(const Eigen::Matrix<Scalar, 3, 3>& R,
                                     const Eigen::Matrix<Scalar, 3, 1>& t, const Intrinsics<Scalar>& K,
                                     const Eigen::Matrix<Scalar, 3, 1>& point_world, Scalar u, Scalar v) {
  const Eigen::Matrix<Scalar, 3, 1> p = R * point_world + t;
  if (!(p.z() > 0)) return std::numeric_limits<Scalar>::infinity();
  const Scalar inv_z = 1 / p.z(), x = p.x() * inv_z, y = p.y() * inv_z;  // one division, not two
  const Scalar du = K.fx * x + K.skew * y + K.cx - u, dv = K.fy * y + K.cy - v;
  return du * du + dv * dv;
}

/// Pixel error of one pair under `cam_from_world`; +inf when the point is not in front.
template <typename Scalar>
Scalar reprojection_error_px(const RigidTransform<Scalar>& cam_from_world, const Intrinsics<Scalar>& K,
                             const Eigen::Matrix<Scalar, 3, 1>& point_world, Scalar u, Scalar v) {
  return std::sqrt(squared_reprojection_error_px(cam_from_world.rotation(), cam_from_world.translation(), K,
                                                 point_world, u, v));
}

/// Every pair's pixel error under `cam_from_world` (+inf behind the camera).
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> reprojection_errors_px(const RigidTransform<Scalar>& cam_from_world,
                                                                const PointsRef<Scalar>& points_world,
                                                                const PixelsRef<Scalar>& pixels,
                                                                const Intrinsics<Scalar>& K) {
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> errors(points_world.rows());
  for (Eigen::Index i = 0; i < points_world.rows(); ++i) {
    errors(i) = reprojection_error_px<Scalar>(cam_from_world, K, points_world.row(i).transpose(),
                                              pixels(i, 0), pixels(i, 1));
  }
  return errors;
}

/// Fills the statistics of `result` (errors, mask at `threshold_px`, count, inlier RMS) from
/// its pose. A threshold of +inf marks every pair in front of the camera as an inlier; a
/// non-empty `restrict_to` keeps only the pairs it flags.
template <typename Scalar>
void score_pose(PoseResult<Scalar>& result, const PointsRef<Scalar>& points_world,
                const PixelsRef<Scalar>& pixels, const Intrinsics<Scalar>& K, Scalar threshold_px,
                const PnPMask& restrict_to = PnPMask()) {
  result.reprojection_errors_px =
      reprojection_errors_px<Scalar>(result.pose.cam_from_world, points_world, pixels, K);
  result.inlier_mask.resize(points_world.rows());
  result.num_inliers = 0;
  Scalar sum_squares = 0;
  for (Eigen::Index i = 0; i < points_world.rows(); ++i) {
    const Scalar e = result.reprojection_errors_px(i);
    const bool inlier = std::isfinite(e) && e <= threshold_px && (restrict_to.size() == 0 || restrict_to(i));
    result.inlier_mask(i) = inlier;
    if (inlier) {
      ++result.num_inliers;
      sum_squares += e * e;
    }
  }
  result.rms_inlier_error_px = result.num_inliers > 0 ? std::sqrt(sum_squares / Scalar(result.num_inliers))
                                                      : std::numeric_limits<Scalar>::quiet_NaN();
}

}  // namespace rigsense::geometry
