#pragma once
// Lifted pose keypoints (lift_keypoints on PoseEstimator's 33 BlazePose keypoints) as a Skeleton of
// one of the project's joint sets (docs/body-pose.md, "As a skeleton").
//
// Canonical joints from the 33 keypoints: shoulders, elbows, wrists, hips, knees, ankles, nose,
// eyes and ears directly; head = midpoint of the ears (the head's centre, as the Kinect's head
// joint); spine_shoulder = midpoint of the shoulders; spine_base = midpoint of the hips;
// spine_mid = midpoint of those two; hand = midpoint of index and pinky; hand_tip = index;
// thumb = thumb; foot = foot index. neck, spine_chest and the clavicles are left not tracked. A
// derived joint needs all its inputs finite; its confidence is the smallest of theirs. A joint is
// tracked at confidence >= tracked_confidence, inferred at >= min_confidence, else not set.
#include "rigsense/body/lift_keypoints.hpp"
#include "rigsense/body/skeleton.hpp"

namespace rigsense::body {

struct PoseSkeletonOptions {
  double tracked_confidence = 0.5;  ///< BlazePose visibility at which a joint is tracked
  double min_confidence = 0.1;      ///< below: not tracked (a hidden joint BlazePose still places)
  void check() const;
};

/// (33, 4) camera-frame joints + confidence -> a Skeleton of `set` (upper_body: F4's 10 joints).
/// Throws InvalidArgument unless `joints` has 33 rows.
Skeleton skeleton_from_pose(const Joints3dc& joints, JointSet set, double timestamp_s = 0, int body_id = 0,
                            const PoseSkeletonOptions& options = {});

}  // namespace rigsense::body
