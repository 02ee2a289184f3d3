// Joint sets, conversion between them, tracking states and bad input.
#include <gtest/gtest.h>

#include "rigsense/body/skeleton.hpp"

using namespace rigsense::body;

TEST(JointSets, CountsAndOrderFollowTheSdks) {
  EXPECT_EQ(joint_count(JointSet::kinect_v1), 20);
  EXPECT_EQ(joint_count(JointSet::kinect_v2), 25);
  EXPECT_EQ(joint_count(JointSet::upper_body), 10);
  // NUI_SKELETON_POSITION order (the UTKinect README) and JointType order.
  EXPECT_EQ(joint_name(JointSet::kinect_v1, 0), "HipCenter");
  EXPECT_EQ(joint_name(JointSet::kinect_v1, 3), "Head");
  EXPECT_EQ(joint_name(JointSet::kinect_v1, 11), "HandRight");
  EXPECT_EQ(joint_name(JointSet::kinect_v1, 19), "FootRight");
  EXPECT_EQ(joint_name(JointSet::kinect_v2, 2), "Neck");
  EXPECT_EQ(joint_name(JointSet::kinect_v2, 20), "SpineShoulder");
  EXPECT_EQ(joint_name(JointSet::kinect_v2, 24), "ThumbRight");
  // getBodyPose order: shoulder centre, head, left arm, right arm.
  EXPECT_EQ(joint_name(JointSet::upper_body, 0), "ShoulderCenter");
  EXPECT_EQ(joint_name(JointSet::upper_body, 1), "Head");
  EXPECT_EQ(joint_name(JointSet::upper_body, 5), "HandLeft");
  EXPECT_EQ(joint_name(JointSet::upper_body, 9), "HandRight");
  for (JointSet set : {JointSet::kinect_v1, JointSet::kinect_v2, JointSet::upper_body}) {
    EXPECT_EQ(joint_set_from_name(joint_set_name(set)), set);
    for (int j = 0; j < joint_count(set); ++j) EXPECT_EQ(joint_index(set, joint_at(set, j)), j);
  }
}

TEST(JointSets, UnknownNamesAreRejectedWithTheNamesThereAre) {
  try {
    joint_set_from_name("kinect_v3");
    FAIL() << "no exception";
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("kinect_v3"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("upper_body"), std::string::npos);
  }
  EXPECT_THROW(joint_at(JointSet::kinect_v1, 20), rigsense::InvalidArgument);
}

Skeleton numbered(JointSet set) {
  Skeleton s(set, 1.5, 7);
  for (int j = 0; j < s.size(); ++j)
    s.set(j, Eigen::Vector3d(int(joint_at(set, j)), 0, 1), TrackingState::tracked, 0.9);
  return s;
}

TEST(Convert, CopiesSharedJointsByIdentity) {
  const Skeleton v1 = numbered(JointSet::kinect_v1);
  const Skeleton v2 = convert(v1, JointSet::kinect_v2);
  EXPECT_EQ(v2.timestamp_s, 1.5);
  EXPECT_EQ(v2.body_id, 7);
  for (int j = 0; j < v2.size(); ++j) {
    const Joint joint = joint_at(JointSet::kinect_v2, j);
    ASSERT_TRUE(v2.usable(j)) << j;
    if (joint_index(JointSet::kinect_v1, joint) >= 0) {
      EXPECT_EQ(v2.position(j).x(), int(joint));
      EXPECT_EQ(v2.states[j], TrackingState::tracked);
    } else {
      EXPECT_EQ(v2.states[j], TrackingState::inferred)
          << "stand-ins are inferred: " << joint_name(JointSet::kinect_v2, j);
    }
  }
  // v1 -> upper body -> v1: the 10 joints survive, the legs are not tracked.
  const Skeleton back = convert(convert(v1, JointSet::upper_body), JointSet::kinect_v1);
  EXPECT_TRUE(back.usable(Joint::hand_right));
  EXPECT_EQ(back.position(Joint::hand_right).x(), int(Joint::hand_right));
  EXPECT_FALSE(back.usable(Joint::knee_left));
  EXPECT_FALSE(back.usable(Joint::spine_base));
}

TEST(Skeleton, NanJointsAreNeverUsableAndSanitizeCountsThem) {
  Skeleton s = numbered(JointSet::kinect_v1);
  s.positions_m(3, 1) = std::nan("");
  EXPECT_FALSE(s.usable(3));
  EXPECT_EQ(s.usable_count(), 19);
  EXPECT_EQ(s.sanitize(), 1);
  EXPECT_EQ(s.states[3], TrackingState::not_tracked);
  EXPECT_EQ(s.sanitize(), 0);
}

TEST(Skeleton, CheckNamesWhatIsWrong) {
  Skeleton s = numbered(JointSet::kinect_v1);
  s.confidence(2) = 1.5;
  EXPECT_THROW(s.check(), rigsense::InvalidArgument);
  Skeleton t = numbered(JointSet::kinect_v1);
  t.positions_m.conservativeResize(19, 3);
  EXPECT_THROW(t.check(), rigsense::InvalidArgument);
  EXPECT_THROW(skeleton_from_positions(JointSet::kinect_v2, Positions::Zero(20, 3)),
               rigsense::InvalidArgument);
}
