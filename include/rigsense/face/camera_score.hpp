#pragma once
// Face confidence score of one camera's view (report 001 §5.1.1, report 000 §2.1): "the
// variation of facial landmarks of the detected face with respect to the facial landmarks of a
// predefined frontal face", combined with the detection score and how frontally the camera sees
// the face (the camera with the most frontal face has the smallest angle):
//   r       = rms_i || s Q u_i + b - f_i || / |f_pupilA - f_pupilB|    (after the least-squares
//             similarity (s, Q, b) from the landmarks u_i onto the frontal template f_i; Umeyama 1991)
//   shape   = exp(-(r / shape_sigma)^2)
//   frontal = max(cos(angle), 0), angle = |yaw| of the head relative to the optical axis
//             (FrontalMeasure::yaw, the reports' definition and the default), or the angle
//             between the face's forward axis and the ray from the face to the camera centre
//             (FrontalMeasure::line_of_sight: what "most frontal" means geometrically)
//   score   = detection^w_detection * frontal^w_yaw * shape^w_shape    in [0, 1] (0.5, 1, 0.05).
// Why yaw stays the default: the line of sight includes the pitch, and the pitch from 2-D
// landmarks and a generic face model is the least reliable angle (on the simulator's faces it is
// biased 6-14 deg per view). Measured on two simulated sessions, selector on every frame: yaw
// 0.950 and 0.937 of frames right, line of sight 0.920 and 0.908 (docs/world.md).
// The frontal template is the model's (x, y): the face model seen straight on, orthographically.
// A weighted geometric mean: any factor at 0 (no face, face turned away) makes the score 0.
#include <Eigen/Dense>

#include <cmath>

#include "rigsense/face/head_pose.hpp"

namespace rigsense::face {

/// How frontal a view is (see the header comment).
enum class FrontalMeasure { line_of_sight, yaw };

/// Angle (radians) between the face's forward axis and the ray from the face to the camera
/// centre, for a head pose cam_from_head (R, t): forward = -R e_z (the model looks down -z_cam
/// when frontal), ray = -t.
inline double line_of_sight_angle_rad(const Eigen::Matrix3d& R_cam_from_head,
                                      const Eigen::Vector3d& t_cam_m) {
  const Eigen::Vector3d forward = -R_cam_from_head.col(2);
  const Eigen::Vector3d to_camera = -t_cam_m;
  return std::atan2(forward.cross(to_camera).norm(), forward.dot(to_camera));
}

struct CameraScoreOptions {
  FrontalMeasure frontal_measure = FrontalMeasure::yaw;
  double w_detection = 0.5;
  double w_yaw = 1.0;
  double w_shape = 0.05;      // small: the shape residual also grows with pitch, as the angle does
  double shape_sigma = 0.15;  ///< residual per pupil distance at which shape = 1/e
  HeadPoseOptions head_pose{};
  void check() const {
    require(w_detection >= 0 && w_yaw >= 0 && w_shape >= 0 && std::isfinite(w_detection + w_yaw + w_shape),
            "w_detection", "the weights must be finite and non-negative, got ", w_detection, ", ", w_yaw,
            ", ", w_shape);
    require(std::isfinite(shape_sigma) && shape_sigma > 0, "shape_sigma", "must be positive, got ",
            shape_sigma);
    head_pose.check();
  }
};

struct CameraScore {
  bool face = false;  ///< false: no face (score 0)
  double score = 0;
  double shape_residual_per_iod = std::numeric_limits<double>::quiet_NaN();
  double detection_confidence = 0;
  double frontal_angle_rad = std::numeric_limits<double>::quiet_NaN();  ///< by the options' measure
  HeadPoseResult head_pose;
};

/// rms residual, per template pupil distance, of the similarity fit of `points` (n x 2) onto
/// `frontal` (n x 2): Umeyama's closed form for rotation, scale and translation.
inline double similarity_residual(const Eigen::MatrixX2d& points, const Eigen::MatrixX2d& frontal,
                                  double iod) {
  const Eigen::RowVector2d mp = points.colwise().mean(), mf = frontal.colwise().mean();
  const Eigen::MatrixX2d p = points.rowwise() - mp, f = frontal.rowwise() - mf;
  const double var_p = p.squaredNorm() / double(p.rows());
  if (!(var_p > 0)) return std::numeric_limits<double>::infinity();
  const Eigen::Matrix2d cov = f.transpose() * p / double(p.rows());
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix2d S = Eigen::Matrix2d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(1, 1) = -1;
  const Eigen::Matrix2d Q = svd.matrixU() * S * svd.matrixV().transpose();
  const double scale = (svd.singularValues().asDiagonal() * S).trace() / var_p;
  const Eigen::MatrixX2d aligned = (scale * (p * Q.transpose()));
  return std::sqrt((aligned - f).squaredNorm() / double(p.rows())) / iod;
}

/// The score of one view: `landmarks` as head_pose() takes them (68 FG-NET rows or one per
/// model point), `detection_confidence` in [0, 1] (1 when the landmarks come from elsewhere).
inline CameraScore score_camera(const Landmarks& landmarks, const geometry::Intrinsics<double>& intrinsics,
                                double detection_confidence = 1.0,
                                const FaceModel3D& model = FaceModel3D::fgnet_generic(),
                                const CameraScoreOptions& options = {}) {
  options.check();
  require(std::isfinite(detection_confidence) && detection_confidence >= 0 && detection_confidence <= 1,
          "detection_confidence", "must be in [0, 1], got ", detection_confidence);
  CameraScore out;
  out.detection_confidence = detection_confidence;
  out.head_pose = head_pose(landmarks, intrinsics, model, options.head_pose);
  if (!out.head_pose.success) return out;
  const int n = model.size();
  Eigen::MatrixX2d points(n, 2), frontal(n, 2);
  const bool full = landmarks.rows() == fgnet::num_points && n != fgnet::num_points;
  for (int i = 0; i < n; ++i) {
    points.row(i) = landmarks.row(full ? model.landmark_indices[size_t(i)] : i);
    frontal.row(i) = model.points_in_head_m.row(i).head<2>();
  }
  double iod = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (model.landmark_indices[size_t(i)] == fgnet::pupil_a &&
          model.landmark_indices[size_t(j)] == fgnet::pupil_b) {
        iod = (frontal.row(i) - frontal.row(j)).norm();
      }
    }
  }
  if (!(iod > 0)) iod = std::sqrt((frontal.rowwise() - frontal.colwise().mean()).squaredNorm() / n);
  out.shape_residual_per_iod = similarity_residual(points, frontal, iod);
  const double shape = std::exp(-std::pow(out.shape_residual_per_iod / options.shape_sigma, 2));
  out.frontal_angle_rad = options.frontal_measure == FrontalMeasure::yaw
                              ? std::abs(out.head_pose.yaw_rad)
                              : line_of_sight_angle_rad(out.head_pose.pose.R(), out.head_pose.pose.t());
  const double frontal_term = std::max(std::cos(out.frontal_angle_rad), 0.0);
  out.face = true;
  out.score = std::pow(detection_confidence, options.w_detection) * std::pow(frontal_term, options.w_yaw) *
              std::pow(shape, options.w_shape);
  return out;
}

}  // namespace rigsense::face
