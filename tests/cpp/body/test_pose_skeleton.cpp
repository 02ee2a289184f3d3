// Lifted BlazePose keypoints as project skeletons: direct and derived joints, states, NaN.
#include <gtest/gtest.h>

#include <cmath>

#include "rigsense/body/pose_estimator.hpp"
#include "rigsense/body/pose_skeleton.hpp"
#include "rigsense/core/errors.hpp"

using namespace rigsense::body;

namespace {
Joints3dc pose() {
  Joints3dc j(33, 4);
  for (int k = 0; k < 33; ++k) j.row(k) << 0.01 * k, -0.02 * k, 2.0 + 0.001 * k, 0.9;
  return j;
}
Eigen::Vector3d at(const Joints3dc& j, const char* name) {
  return j.row(pose_keypoint_index(name)).head<3>().transpose();
}
}  // namespace

TEST(PoseSkeleton, UpperBodyJointsAreTheKeypointsOrTheirMidpoints) {
  Joints3dc j = pose();
  j(pose_keypoint_index("right_wrist"), 3) = 0.3;  // inferred
  j(pose_keypoint_index("left_pinky"), 3) = 0.05;  // hand below min_confidence: not tracked
  const Skeleton s = skeleton_from_pose(j, JointSet::upper_body, 1.5, 7);
  s.check();
  EXPECT_EQ(s.body_id, 7);
  EXPECT_DOUBLE_EQ(s.timestamp_s, 1.5);
  EXPECT_TRUE(s.position(Joint::shoulder_left).isApprox(at(j, "left_shoulder")));
  EXPECT_TRUE(
      s.position(Joint::spine_shoulder).isApprox(0.5 * (at(j, "left_shoulder") + at(j, "right_shoulder"))));
  EXPECT_TRUE(s.position(Joint::head).isApprox(0.5 * (at(j, "left_ear") + at(j, "right_ear"))));
  EXPECT_TRUE(s.position(Joint::hand_right).isApprox(0.5 * (at(j, "right_index") + at(j, "right_pinky"))));
  EXPECT_EQ(s.states[std::size_t(joint_index(JointSet::upper_body, Joint::wrist_right))],
            TrackingState::inferred);
  EXPECT_DOUBLE_EQ(s.confidence(joint_index(JointSet::upper_body, Joint::wrist_right)), 0.3);
  EXPECT_FALSE(s.usable(Joint::hand_left));
  EXPECT_EQ(s.usable_count(), 9);
}

TEST(PoseSkeleton, LegsAndNaNInTheKinectV2Set) {
  Joints3dc j = pose();
  j.row(pose_keypoint_index("left_knee")).head<3>().setConstant(std::nan(""));  // no depth
  const Skeleton s = skeleton_from_pose(j, JointSet::kinect_v2);
  EXPECT_FALSE(s.usable(Joint::knee_left));
  EXPECT_TRUE(s.usable(Joint::knee_right));
  EXPECT_TRUE(s.position(Joint::spine_base).isApprox(0.5 * (at(j, "left_hip") + at(j, "right_hip"))));
  EXPECT_TRUE(s.position(Joint::foot_left).isApprox(at(j, "left_foot_index")));
  EXPECT_FALSE(s.usable(Joint::neck));  // not estimated
  EXPECT_THROW(skeleton_from_pose(Joints3dc::Zero(17, 4), JointSet::kinect_v2), rigsense::InvalidArgument);
  PoseSkeletonOptions o;
  o.tracked_confidence = 0.05;  // below min_confidence
  EXPECT_THROW(skeleton_from_pose(j, JointSet::kinect_v2, 0, 0, o), rigsense::InvalidArgument);
}
