#pragma once
// Head pose from several calibrated cameras at once: one head rotation in the world frame fitted
// to the landmarks of every camera that sees the face, with one head position per camera,
//   min_{R, t_1..t_N} sum_k sum_i || pi(K_k (R_k R X_i + t_k)) - u_ki ||^2,
// R = world_from_head rotation, R_k = cam_k_from_world rotation (the rig's extrinsics), X_i the
// generic face model (face_model_3d.hpp), u_ki the landmarks in camera k. Levenberg-Marquardt,
// steps left-multiplied in the world frame, R <- exp(omega) R, with the analytic Jacobian
//   d x_k / d omega = -R_k [R X_i]_x,   d x_k / d t_k = I.
//
// Why one rotation but a position per camera: the generic model is an adult's average face, so
// each camera puts the head at a depth that is off by the face's scale against the model, and by
// a different amount for each camera. A shared position forces those errors into the rotation.
// Measured on the simulator (seed 3, 20 s): a shared position made the frames seen by two cameras
// worse than the selected camera alone, 22.1 against 12.2 deg median. One position per camera
// made them better, 9.4 deg. The rotation is what gaze needs.
//
// What it does and does not fix: the SDM landmarks of a turned face are pulled towards a frontal
// shape (they halve the yaw: scripts/eval-head-pose-sim), so each camera's pose leans towards
// looking into that camera. Where the face looks between two cameras, their leans are opposite
// and partly cancel (synthetic: 1.7 against 8.8 deg). Where it looks past both, they lean the
// same way, and the more turned camera leans further: the joint fit averages biased poses, it
// does not remove the bias. On the simulator (docs/face-frontend.md) the head direction is no
// better overall. In frames two cameras see, the elevation is about 3 deg better, and the
// azimuth shifts by 8-10 deg in about half of them.
//
// Which views take part: each view's own head pose (head_pose.hpp) first; a view whose pose
// fails is left out. The reference is the caller's (options.reference_view), else the most
// frontal view, the smallest |yaw|, whose landmarks are the least pulled. A view whose face direction differs
// from the reference's by more than max_view_disagreement_deg is left out as a probable false face or failed
// fit. The reference's rotation starts the fit.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <vector>

#include "rigsense/face/head_pose.hpp"
#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::face {

/// One camera's sight of the face.
struct HeadPoseView {
  Landmarks landmarks;  ///< 68 FG-NET points, or one row per model point (as head_pose takes)
  geometry::Intrinsics<double> intrinsics;
  geometry::RigidTransform<double> world_from_camera;  ///< the rig's extrinsics, metres
};

struct MultiViewHeadPoseOptions {
  HeadPoseOptions single_view;              ///< each view's own pose (the start and the gate)
  double max_view_disagreement_deg = 30.0;  ///< face directions further from the reference's: left out
  /// The view that starts the fit and that the others must agree with; -1: the most frontal one
  /// (smallest |yaw|). A caller that has chosen a camera already (the runner's selector, which
  /// also weighs detection confidence and landmark shape) passes it, so that a drifting track on
  /// another camera cannot become the reference.
  int reference_view = -1;
  int max_iterations = 50;
  double initial_damping = 1e-3;  ///< Marquardt's lambda, relative to diag(J^T J)
  double step_tolerance = 1e-12;  ///< stop when the step norm (rad, m) falls below

  void check() const {
    single_view.check();
    require(std::isfinite(max_view_disagreement_deg) && max_view_disagreement_deg > 0 &&
                max_view_disagreement_deg <= 180,
            "max_view_disagreement_deg", "must be in (0, 180], got ", max_view_disagreement_deg);
    require(max_iterations >= 0 && max_iterations <= 10000, "max_iterations", "must be in [0, 10000], got ",
            max_iterations);
    require(std::isfinite(initial_damping) && initial_damping > 0, "initial_damping",
            "must be positive, got ", initial_damping);
    require(step_tolerance >= 0, "step_tolerance", "must not be negative, got ", step_tolerance);
    require(reference_view >= -1, "reference_view",
            "must be -1 (the most frontal view) or a view index, got ", reference_view);
  }
};

struct MultiViewHeadPoseResult {
  bool success = false;
  Eigen::Matrix3d world_from_head = Eigen::Matrix3d::Identity();  ///< the head's rotation in the world
  std::vector<bool> view_used;                                    ///< per input view
  std::vector<Eigen::Vector3d> head_in_camera_m;  ///< per input view: t_k (NaN where not used)
  int reference_view = -1;  ///< the view that started the fit: the caller's, else the most frontal
  int views_used = 0;
  double rms_residual_px = std::numeric_limits<double>::quiet_NaN();  ///< over the used views' points
  int iterations = 0;
  std::string message;  ///< why success is false, or which views were left out and why
};

/// The joint head pose of `views` (see the header comment). Throws InvalidArgument for bad
/// options or a view's bad landmarks or intrinsics (naming the view); no view, or none whose own
/// pose succeeds, is success = false with a message.
MultiViewHeadPoseResult head_pose_multi_view(const std::vector<HeadPoseView>& views,
                                             const FaceModel3D& model = FaceModel3D::fgnet_generic(),
                                             const MultiViewHeadPoseOptions& options = {});

}  // namespace rigsense::face
