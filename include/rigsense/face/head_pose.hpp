#pragma once
// Head pose from 2-D landmarks and the 3-D face model of face_model_3d.hpp (report 001 §3.1):
// cam_from_head = argmin sum_i || pi(K (R X_i + t)) - u_i ||^2, started by POSIT (DeMenthon and
// Davis 1995, report 001 ref [4]) or EPnP (Lepetit et al. 2009) and refined by
// Levenberg-Marquardt (geometry/posit.hpp, epnp.hpp, pnp_refine.hpp).
//
// Angle convention (radians): with R = cam_from_head rotation and the camera frame x right,
// y down, z forward,
//   R = Rz(roll) Ry(yaw) Rx(pitch),
//   yaw = asin(-R_20), pitch = atan2(R_21, R_22), roll = atan2(R_10, R_00),
// so all three are 0 for a face looking straight into the camera; yaw > 0 turns the nose
// towards the image's left (rotation about the camera's y axis), pitch > 0 tilts the head down
// (rotation about x: the nose moves down in the image, the chin away from the camera), roll > 0
// turns the face clockwise in the image (rotation about z, y down). |yaw| is the frontalness
// that camera selection compares.
// Quality: the rms reprojection residual in pixels and divided by the inter-pupil distance.
#include <cmath>
#include <string>

#include "rigsense/face/face_model_3d.hpp"
#include "rigsense/geometry/epnp.hpp"
#include "rigsense/geometry/pnp_refine.hpp"
#include "rigsense/geometry/posit.hpp"

namespace rigsense::face {

enum class HeadPoseMethod {
  posit_refined,  ///< POSIT then LM refinement (default)
  epnp_refined,   ///< EPnP then LM refinement
  posit,          ///< POSIT alone (scaled-orthographic fixed point, not the ML pose)
};

struct HeadPoseOptions {
  HeadPoseMethod method = HeadPoseMethod::posit_refined;
  geometry::PoseRefinementOptions refinement{};
  void check() const { refinement.check(); }
};

struct HeadPoseResult {
  bool success = false;
  geometry::Pose<double> pose;  ///< cam_from_head (x_in_cam = R x_in_head + t), metres
  double yaw_rad = 0, pitch_rad = 0, roll_rad = 0;
  double rms_residual_px = std::numeric_limits<double>::quiet_NaN();
  double rms_residual_per_iod = std::numeric_limits<double>::quiet_NaN();  ///< / pupil distance in pixels
  std::string message;
};

struct EulerAngles {
  double yaw_rad, pitch_rad, roll_rad;
};

/// Yaw, pitch, roll of R = Rz(roll) Ry(yaw) Rx(pitch) (see the header comment).
inline EulerAngles euler_from_rotation(const Eigen::Matrix3d& R) {
  return {std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(2, 1), R(2, 2)),
          std::atan2(R(1, 0), R(0, 0))};
}

/// The inverse of euler_from_rotation.
inline Eigen::Matrix3d rotation_from_euler(double yaw_rad, double pitch_rad, double roll_rad) {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  return (AngleAxisd(roll_rad, Vector3d::UnitZ()) * AngleAxisd(yaw_rad, Vector3d::UnitY()) *
          AngleAxisd(pitch_rad, Vector3d::UnitX()))
      .toRotationMatrix();
}

/// The model points' pixels, in the model's order, from `landmarks`: either all 68 FG-NET points
/// (the model's indices are picked) or exactly one row per model point. Throws InvalidArgument
/// for other shapes or non-finite input.
inline geometry::PnPPixels<double> model_pixels(const Landmarks& landmarks, const FaceModel3D& model) {
  const int n = model.size();
  geometry::PnPPixels<double> pixels(n, 2);
  if (landmarks.rows() == fgnet::num_points && n != fgnet::num_points) {
    for (int i = 0; i < n; ++i) pixels.row(i) = landmarks.row(model.landmark_indices[size_t(i)]);
  } else {
    require(landmarks.rows() == n, "landmarks", "must have 68 FG-NET rows or one row per model point (", n,
            "), got ", landmarks.rows());
    pixels = landmarks;
  }
  require(pixels.allFinite(), "landmarks", "must be finite");
  return pixels;
}

/// Head pose from `landmarks` (model_pixels: 68 FG-NET points or one row per model point). Throws
/// InvalidArgument for other shapes or non-finite input; an estimator failure is success = false
/// with a message.
inline HeadPoseResult head_pose(const Landmarks& landmarks, const geometry::Intrinsics<double>& intrinsics,
                                const FaceModel3D& model = FaceModel3D::fgnet_generic(),
                                const HeadPoseOptions& options = {}) {
  options.check();
  intrinsics.check();
  require(model.size() >= 4, "model", "needs at least 4 points, got ", model.size());
  const int n = model.size();
  const geometry::PnPPixels<double> pixels = model_pixels(landmarks, model);
  const geometry::PnPPoints<double> points = model.points_in_head_m;

  HeadPoseResult out;
  geometry::PoseResult<double> initial = options.method == HeadPoseMethod::epnp_refined
                                             ? geometry::epnp<double>(points, pixels, intrinsics)
                                             : geometry::posit<double>(points, pixels, intrinsics);
  geometry::PoseResult<double> final_pose = initial;
  if (initial.success && options.method != HeadPoseMethod::posit) {
    final_pose = geometry::refine_pose<double>(initial.pose, points, pixels, intrinsics, options.refinement);
  }
  if (!final_pose.success) {
    out.message = "pose estimation failed: " + final_pose.message;
    return out;
  }
  out.success = true;
  out.pose = final_pose.pose;
  const EulerAngles angles = euler_from_rotation(out.pose.R());
  out.yaw_rad = angles.yaw_rad;
  out.pitch_rad = angles.pitch_rad;
  out.roll_rad = angles.roll_rad;
  out.rms_residual_px = std::sqrt(final_pose.reprojection_errors_px.squaredNorm() / n);
  // Pupil distance in the image when both pupils are model points, else the model's spread.
  double iod_px = 0;
  int pa = -1, pb = -1;
  for (int i = 0; i < n; ++i) {
    if (model.landmark_indices[size_t(i)] == fgnet::pupil_a) pa = i;
    if (model.landmark_indices[size_t(i)] == fgnet::pupil_b) pb = i;
  }
  if (pa >= 0 && pb >= 0) iod_px = (pixels.row(pa) - pixels.row(pb)).norm();
  out.rms_residual_per_iod =
      iod_px > 0 ? out.rms_residual_px / iod_px : std::numeric_limits<double>::quiet_NaN();
  return out;
}

}  // namespace rigsense::face
