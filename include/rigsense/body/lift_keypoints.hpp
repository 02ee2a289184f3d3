#pragma once
// 2-D body keypoints + a registered depth image -> 3-D joint centres in the camera frame
// (docs/body-pose.md, "Lifting").
//
// For each keypoint (u, v) with confidence c:
//  1. the valid depths (finite, > 0) in a (2 r + 1)^2 window around (u, v), clipped to the image;
//     with a `table_plane`, those whose 3-D point is less than `table_margin_m` above it (or below
//     it) are dropped: a keypoint on the table top is not taken for a hand;
//  2. samples farther than the person's torso depth + `background_margin_m` are dropped (the wall
//     or floor behind an arm: the torso depth is the median of the shoulders' and hips' step-3
//     depths, else of all joints');
//  3. the nearest cluster of what is left: sorted depths split where two neighbours differ by more
//     than `cluster_gap_m`; the first (nearest) cluster holding at least `min_cluster_fraction` of
//     the samples (and `min_samples`) gives its median z_s (so a wrist in front of the torso keeps
//     its own depth instead of a mean pulled back towards the torso);
//  4. (BlazePose's 33 and COCO's 17 keypoints) an elbow, wrist, knee or ankle takes the nearest
//     cluster whose point (step 5) lies within `max_arm_bone_m` / `max_leg_bone_m` of its lifted
//     parent (shoulder -> elbow -> wrist, hip -> knee -> ankle), NaN when none does: a wrist whose
//     window sees the other hand in front, or a keypoint on something nearer, is not taken for it;
//  5. the surface point s = z_s K^-1 (u, v, 1) is moved `offset` metres further along its ray to
//     the joint centre: p = s + offset s / |s| (the keypoint is the joint seen from the camera; its
//     centre lies about one limb radius behind the skin).
// A keypoint that is not finite, outside the image, or with too few samples gets NaN x, y, z (its
// confidence is kept). Depth NaN or 0 means no reading.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace rigsense::body {

using KeypointsXyc =
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  ///< K x (u_px, v_px, confidence)
using Joints3dc =
    Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;  ///< K x (x, y, z metres, confidence)

struct LiftOptions {
  int window_radius_px = 4;            ///< r: a 9 x 9 window
  double cluster_gap_m = 0.04;         ///< step 3: a jump larger than this starts a new cluster
  double min_cluster_fraction = 0.15;  ///< step 3: the nearest cluster must hold this share of samples
  int min_samples = 3;                 ///< fewer valid samples (after step 2) -> NaN
  double background_margin_m = 0.5;    ///< step 2; <= 0 switches the rejection off
  /// Step 1: the table top in the camera frame, n . p + d = 0 with n pointing up (towards the
  /// people; any length); none: no table rejection.
  std::optional<Eigen::Vector4d> table_plane;
  double table_margin_m = 0.015;  ///< step 1: samples less than this above the table are dropped
  double max_arm_bone_m = 0.45;   ///< step 4 (an adult's upper arm ~0.33, forearm ~0.27); <= 0: off
  double max_leg_bone_m = 0.65;   ///< step 4 (thigh ~0.45, shin ~0.43); <= 0: off
  /// Step 5, one per keypoint (metres); empty: pose_depth_offsets_m(K) (BlazePose's 33 or COCO's
  /// 17 keypoints; zeros for another count).
  std::vector<double> depth_offset_m;
  void check() const;
};

/// Surface-to-centre offsets (metres) for K keypoints: BlazePose's 33 (pose_keypoint_names()) or
/// COCO's 17 get the values of docs/body-pose.md (face points 0, shoulders 0.05, elbows 0.035,
/// wrists 0.025, hand points 0.01, hips 0.07, knees 0.05, ankles 0.035, heels and toes 0.02: about
/// the limb's radius, Winter's anthropometry); any other K gets zeros.
std::vector<double> pose_depth_offsets_m(int keypoint_count);

/// Lifts K keypoints with `depth_m` (CV_32FC1 metres, registered to the keypoints' image) and the
/// pinhole intrinsics `K` of that image. Throws InvalidArgument for a depth image that is empty or
/// not CV_32FC1, a K that is not a finite pinhole matrix (fx, fy > 0), or offsets of another size.
Joints3dc lift_keypoints(const KeypointsXyc& keypoints, const cv::Mat& depth_m, const Eigen::Matrix3d& K,
                         const LiftOptions& options = {});

}  // namespace rigsense::body
