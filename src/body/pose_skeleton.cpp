// BlazePose keypoints as a project skeleton (include/rigsense/body/pose_skeleton.hpp).
#include "rigsense/body/pose_skeleton.hpp"

#include <algorithm>
#include <initializer_list>

#include "rigsense/body/pose_estimator.hpp"
#include "rigsense/core/errors.hpp"

namespace rigsense::body {
namespace {
struct Source {
  Joint joint;
  std::vector<const char*> keypoints;  // averaged
};

const std::vector<Source>& sources() {
  static const std::vector<Source> table = {
      {Joint::shoulder_left, {"left_shoulder"}},
      {Joint::shoulder_right, {"right_shoulder"}},
      {Joint::elbow_left, {"left_elbow"}},
      {Joint::elbow_right, {"right_elbow"}},
      {Joint::wrist_left, {"left_wrist"}},
      {Joint::wrist_right, {"right_wrist"}},
      {Joint::hand_left, {"left_index", "left_pinky"}},
      {Joint::hand_right, {"right_index", "right_pinky"}},
      {Joint::hand_tip_left, {"left_index"}},
      {Joint::hand_tip_right, {"right_index"}},
      {Joint::thumb_left, {"left_thumb"}},
      {Joint::thumb_right, {"right_thumb"}},
      {Joint::hip_left, {"left_hip"}},
      {Joint::hip_right, {"right_hip"}},
      {Joint::knee_left, {"left_knee"}},
      {Joint::knee_right, {"right_knee"}},
      {Joint::ankle_left, {"left_ankle"}},
      {Joint::ankle_right, {"right_ankle"}},
      {Joint::foot_left, {"left_foot_index"}},
      {Joint::foot_right, {"right_foot_index"}},
      {Joint::nose, {"nose"}},
      {Joint::eye_left, {"left_eye"}},
      {Joint::eye_right, {"right_eye"}},
      {Joint::ear_left, {"left_ear"}},
      {Joint::ear_right, {"right_ear"}},
      {Joint::head, {"left_ear", "right_ear"}},
      {Joint::spine_shoulder, {"left_shoulder", "right_shoulder"}},
      {Joint::spine_base, {"left_hip", "right_hip"}},
      {Joint::spine_mid, {"left_shoulder", "right_shoulder", "left_hip", "right_hip"}},
  };
  return table;
}
}  // namespace

void PoseSkeletonOptions::check() const {
  require(min_confidence >= 0 && min_confidence <= 1, "min_confidence", "must be in [0, 1], got ",
          min_confidence);
  require(tracked_confidence >= min_confidence && tracked_confidence <= 1, "tracked_confidence",
          "must be in [min_confidence, 1], got ", tracked_confidence);
}

Skeleton skeleton_from_pose(const Joints3dc& joints, JointSet set, double timestamp_s, int body_id,
                            const PoseSkeletonOptions& options) {
  options.check();
  require(joints.rows() == 33, "joints", "must have the 33 BlazePose keypoints (lift_keypoints), got ",
          joints.rows(), " rows");
  Skeleton out(set, timestamp_s, body_id);
  for (const Source& s : sources()) {
    const int index = joint_index(set, s.joint);
    if (index < 0) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double confidence = 1;
    for (const char* name : s.keypoints) {
      const int k = pose_keypoint_index(name);
      sum += joints.row(k).head<3>().transpose();
      confidence = std::min(confidence, joints(k, 3));
    }
    const Eigen::Vector3d p = sum / double(s.keypoints.size());
    if (!p.allFinite() || !(confidence >= options.min_confidence)) continue;
    out.set(index, p,
            confidence >= options.tracked_confidence ? TrackingState::tracked : TrackingState::inferred,
            std::clamp(confidence, 0.0, 1.0));
  }
  return out;
}

}  // namespace rigsense::body
