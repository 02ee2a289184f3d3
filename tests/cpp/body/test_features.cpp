// Arm angles against their closed form, invariance of the relative positions, centre and hands.
#include <gtest/gtest.h>

#include <random>

#include "rigsense/body/features.hpp"
#include "rigsense/body/joint_history.hpp"

using namespace rigsense::body;

namespace {
/// Upper body facing `facing_rad` about y (0: facing -z, the Kinect), shoulder centre at `origin`,
/// upper arms along the given (elevation, azimuth) of the layout documented in features.hpp.
Skeleton upper_body(double facing_rad, const Eigen::Vector3d& origin, double scale, ArmAngle left,
                    ArmAngle right) {
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(facing_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d lateral = turn * Eigen::Vector3d::UnitX(), up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d forward = turn * -Eigen::Vector3d::UnitZ();
  auto arm = [&](ArmAngle a, double outward_sign) {
    return scale * 0.3 *
           (std::sin(a.elevation_rad) * up +
            std::cos(a.elevation_rad) *
                (std::cos(a.azimuth_rad) * forward + std::sin(a.azimuth_rad) * outward_sign * lateral));
  };
  Skeleton s(JointSet::upper_body, 0);
  const Eigen::Vector3d l_shoulder = origin - 0.2 * scale * lateral,
                        r_shoulder = origin + 0.2 * scale * lateral;
  s.set(0, origin);
  s.set(1, origin + 0.25 * scale * up);
  s.set(2, l_shoulder);
  s.set(3, l_shoulder + arm(left, -1));
  s.set(4, l_shoulder + 1.8 * arm(left, -1));
  s.set(5, l_shoulder + 2.0 * arm(left, -1));
  s.set(6, r_shoulder);
  s.set(7, r_shoulder + arm(right, +1));
  s.set(8, r_shoulder + 1.8 * arm(right, +1));
  s.set(9, r_shoulder + 2.0 * arm(right, +1));
  return s;
}
}  // namespace

TEST(ArmAngles, RecoverTheAnglesTheArmsWereBuiltWith) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> elevation(-1.4, 1.4), azimuth(-3.0, 3.0), facing(-M_PI, M_PI);
  for (int trial = 0; trial < 200; ++trial) {
    const ArmAngle left{elevation(random), azimuth(random)}, right{elevation(random), azimuth(random)};
    const Skeleton s = upper_body(facing(random), {0.3, 1.2, 2.5}, 1.0, left, right);
    const auto angles = arm_angles_deg(s);
    constexpr double kDeg = 180 / M_PI;
    EXPECT_NEAR(angles[0], left.elevation_rad * kDeg, 1e-9);
    EXPECT_NEAR(angles[1], left.azimuth_rad * kDeg, 1e-9);
    EXPECT_NEAR(angles[2], right.elevation_rad * kDeg, 1e-9);
    EXPECT_NEAR(angles[3], right.azimuth_rad * kDeg, 1e-9);
  }
  // Named cases: arms hanging (-90), T-pose (0 elevation, +90 azimuth), pointing forward (0, 0).
  const auto t_pose = arm_angles_deg(upper_body(0.4, {0, 1, 2}, 1, {0, M_PI / 2}, {0, M_PI / 2}));
  EXPECT_NEAR(t_pose[1], 90, 1e-9);
  EXPECT_NEAR(t_pose[3], 90, 1e-9);
  Skeleton no_elbow = upper_body(0, {0, 1, 2}, 1, {0, 0}, {0, 0});
  no_elbow.states[3] = TrackingState::not_tracked;
  const auto missing = arm_angles_deg(no_elbow);
  EXPECT_TRUE(std::isnan(missing[0]) && std::isnan(missing[1]));
  EXPECT_NEAR(missing[2], 0, 1e-9);
}

TEST(RelativePositions, AreInvariantToOrientationPositionAndSize) {
  const ArmAngle l{0.3, 0.8}, r{-0.9, 0.2};
  const auto a = relative_positions(upper_body(0.0, {0, 1, 2}, 1.0, l, r));
  const auto b = relative_positions(upper_body(2.1, {-3, 0.4, 5}, 1.3, l, r));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->rows(), 45);
  EXPECT_LT((*a - *b).cwiseAbs().maxCoeff(), 1e-9);
  // (shoulder centre - head) in the body frame over the shoulder width 0.4: (0, -0.25/0.4, 0).
  EXPECT_NEAR((*a)(0, 1), -0.625, 1e-9);
  // A different pose differs.
  const auto c = relative_positions(upper_body(0.0, {0, 1, 2}, 1.0, {1.2, 0.8}, r));
  EXPECT_GT((*a - *c).cwiseAbs().maxCoeff(), 0.1);
  Skeleton one_shoulder(JointSet::upper_body);
  one_shoulder.set(2, {0, 1, 2});
  EXPECT_FALSE(relative_positions(one_shoulder).has_value());
}

TEST(BodyCentreAndHands, UseTheTorsoAndSayWhatIsMissing) {
  Skeleton s(JointSet::kinect_v1);
  s.set(0, {0, 0, 0});
  s.set(1, {0, 0.3, 0});
  s.set(2, {0, 0.6, 0});
  s.set(11, {0.4, 1.0, 0});
  EXPECT_NEAR(body_centre(s)->y(), 0.3, 1e-12);
  const auto h = hands(s);
  EXPECT_FALSE(h[0].has_value());
  EXPECT_NEAR(h[1]->x(), 0.4, 1e-12);
  EXPECT_FALSE(body_centre(Skeleton(JointSet::kinect_v2)).has_value());
  const Positions pose = body_pose(s);
  EXPECT_EQ(pose.rows(), 10);
  EXPECT_NEAR(pose(0, 1), 0.6, 1e-12);  // shoulder centre first
  EXPECT_TRUE(std::isnan(pose(1, 0)));  // no head
}

TEST(JointHistory, KeepsTheWindowAndMeasuresThePath) {
  JointHistory right_hand(Joint::hand_right, 1.0);
  for (int i = 0; i <= 30; ++i) {
    Skeleton s(JointSet::kinect_v1, i / 10.0);
    s.set(joint_index(JointSet::kinect_v1, Joint::hand_right),
          Eigen::Vector3d(0.5 * i / 10.0, 1, 2));  // 0.5 m/s
    EXPECT_TRUE(right_hand.push(s));
  }
  EXPECT_EQ(right_hand.samples().size(), 11u);  // 2.0 .. 3.0 s
  EXPECT_NEAR(right_hand.path_length_m(), 0.5, 1e-9);
  EXPECT_NEAR(right_hand.mean_speed_mps(), 0.5, 1e-9);
  Skeleton old(JointSet::kinect_v1, 1.0);
  old.set(joint_index(JointSet::kinect_v1, Joint::hand_right), Eigen::Vector3d(9, 9, 9));
  EXPECT_FALSE(right_hand.push(old));
  EXPECT_EQ(right_hand.out_of_order_frames(), 1);
  EXPECT_FALSE(right_hand.push(Skeleton(JointSet::kinect_v1, 4.0)));  // hand not tracked
  EXPECT_THROW(JointHistory(Joint::head, 0.0), rigsense::InvalidArgument);
}
