// F1-F25 against closed forms built independently of the implementation (angles constructed from
// their definition, planes from their equation), plus the vector layouts of report 001 §4.4.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rigsense/world/primitives.hpp"

using namespace rigsense;
using namespace rigsense::world;

namespace {
constexpr double kPi = 3.14159265358979323846;
double deg(double rad) { return rad * 180.0 / kPi; }
double rad(double deg) { return deg * kPi / 180.0; }

/// A skeleton facing -z (towards the front Kinect), y up, with the upper arms at the given angles.
/// `yaw` turns the whole body about the vertical (the angles must not change).
Skeleton skeleton_with_arms(double left_elevation, double left_azimuth, double right_elevation,
                            double right_azimuth, double yaw = 0,
                            const Eigen::Vector3d& at = Eigen::Vector3d(0.05, 0.0, 0.8)) {
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d up(0, 1, 0), right = turn * Eigen::Vector3d(1, 0, 0),
                                     forward = turn * Eigen::Vector3d(0, 0, -1);
  auto arm = [&](double e, double a, const Eigen::Vector3d& outward) {
    return 0.28 * (-std::cos(e) * up + std::sin(e) * (std::cos(a) * outward + std::sin(a) * forward));
  };
  Skeleton k;
  k.tracked = true;
  k[Joint::shoulder_centre] = at;
  k[Joint::head] = at + 0.25 * up;
  k[Joint::left_shoulder] = at - 0.18 * right;
  k[Joint::right_shoulder] = at + 0.18 * right;
  k[Joint::left_elbow] = k[Joint::left_shoulder] + arm(left_elevation, left_azimuth, -right);
  k[Joint::right_elbow] = k[Joint::right_shoulder] + arm(right_elevation, right_azimuth, right);
  k[Joint::left_wrist] = k[Joint::left_elbow] - 0.2 * up;
  k[Joint::right_wrist] = k[Joint::right_elbow] - 0.2 * up;
  k[Joint::left_hand] = k[Joint::left_wrist] - 0.05 * up;
  k[Joint::right_hand] = k[Joint::right_wrist] - 0.05 * up;
  return k;
}

void add_table(WorldState& world) {
  world.set_table(0, TablePoints{{-0.5, -0.3, 0.3}, {0.5, -0.3, 0.3}, {0.0, -0.3, 0.7}});
}
}  // namespace

TEST(Primitives, ArmAnglesMatchTheirConstruction) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> elevation(rad(20), rad(160)), azimuth(rad(-80), rad(80)),
      yaw(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double le = elevation(rng), la = azimuth(rng), re = elevation(rng), ra = azimuth(rng);
    WorldState world;
    world.set_skeleton(trial, skeleton_with_arms(le, la, re, ra, yaw(rng)));
    const auto r = get_arm_angle(*world.snapshot());
    ASSERT_TRUE(r.success);
    EXPECT_NEAR(r.left_elevation_rad, le, 1e-9);
    EXPECT_NEAR(r.left_azimuth_rad, la, 1e-9);
    EXPECT_NEAR(r.right_elevation_rad, re, 1e-9);
    EXPECT_NEAR(r.right_azimuth_rad, ra, 1e-9);
    const auto layout = r.encode();
    ASSERT_EQ(layout.size(), 4u);
    EXPECT_NEAR(layout[0], deg(le), 1e-7);
    EXPECT_NEAR(layout[3], deg(ra), 1e-7);
  }
  WorldState empty;
  EXPECT_FALSE(get_arm_angle(*empty.snapshot()).success);
  EXPECT_TRUE(get_arm_angle(*empty.snapshot()).encode().empty());
}

TEST(Primitives, BodyPoseHandsHeadLayouts) {
  WorldState world;
  const Skeleton k = skeleton_with_arms(rad(90), 0, rad(30), 0);
  world.set_skeleton(1.5, k);
  const auto s = world.snapshot();
  const auto pose = get_body_pose(*s).encode();
  ASSERT_EQ(pose.size(), 30u);
  EXPECT_DOUBLE_EQ(pose[3 * 5 + 1], k[Joint::left_hand].y());  // joint 6 = left hand
  const auto hands = get_hands(*s).encode();
  ASSERT_EQ(hands.size(), 6u);
  EXPECT_DOUBLE_EQ(hands[3], k[Joint::right_hand].x());
  const auto body = get_body(*s);
  EXPECT_NEAR((body.value - k[Joint::shoulder_centre]).norm(), 0, 1e-12);  // shoulders symmetric about it
  EXPECT_EQ(get_head(*s).value, k[Joint::head]);  // no V11: the skeleton's head joint
  world.set_head(2.0, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(get_head(*world.snapshot()).encode(), (std::vector<double>{1, 2, 3}));
}

TEST(Primitives, MutualGazeWithinTheAngle) {
  WorldState world;
  const Eigen::Vector3d eyes(0.05, 0.1, 0.8), robot(0.0, 0.2, -0.15);
  world.set_robot_head(0, robot);
  const Eigen::Vector3d to_robot = (robot - eyes).normalized();
  const Eigen::Vector3d side = to_robot.cross(Eigen::Vector3d::UnitY()).normalized();
  for (double off_deg : {0.0, 5.0, 9.0, 11.0, 30.0}) {
    const Eigen::Vector3d gaze =
        Eigen::AngleAxisd(rad(off_deg), side.cross(to_robot).normalized()) * to_robot;
    world.set_gaze(1, Gaze{eyes, gaze});
    const auto r = check_mutual_gaze(*world.snapshot());
    ASSERT_TRUE(r.success);
    EXPECT_NEAR(deg(r.angle_to_robot_rad), off_deg, 1e-6);
    EXPECT_EQ(r.encode(), std::vector<double>{off_deg <= 10 ? 1.0 : 0.0});
  }
  WorldState no_robot;
  no_robot.set_gaze(0, Gaze{eyes, Eigen::Vector3d(0, 0, -1)});
  EXPECT_EQ(check_mutual_gaze(*no_robot.snapshot()).encode(), std::vector<double>{0.0});
}

TEST(Primitives, MutualGazeByDreamsRadiusIsTheRaysClosestApproachToTheRobotHead) {
  WorldState world;
  const Eigen::Vector3d eyes(0.0, 0.1, 0.8), robot(0.0, 0.2, -0.2);  // 1.005 m away
  world.set_robot_head(0, robot);
  PrimitiveOptions o;
  o.mutual_gaze_radius_m = 0.2;  // ObjectFile.xml's GazeRadius
  const Eigen::Vector3d to_robot = (robot - eyes).normalized();
  const Eigen::Vector3d axis = to_robot.cross(Eigen::Vector3d::UnitX()).normalized();
  const double distance = (robot - eyes).norm();
  for (const double miss_m : {0.0, 0.1, 0.19, 0.21, 0.5}) {
    // turned so that the ray passes miss_m from the robot head: sin(angle) = miss / distance
    const Eigen::Vector3d gaze = Eigen::AngleAxisd(std::asin(miss_m / distance), axis) * to_robot;
    world.set_gaze(1, Gaze{eyes, gaze});
    EXPECT_EQ(check_mutual_gaze(*world.snapshot(), o).encode(),
              std::vector<double>{miss_m <= 0.2 ? 1.0 : 0.0})
        << miss_m;
  }
  world.set_gaze(1, Gaze{eyes, -to_robot});  // looking away: the closest approach is behind the eyes
  EXPECT_EQ(check_mutual_gaze(*world.snapshot(), o).encode(), std::vector<double>{0.0});
  o.mutual_gaze_radius_m = -1;
  EXPECT_THROW(o.check(), InvalidArgument);
}

TEST(Primitives, HeadGazeDirectionAndPointOnTheTable) {
  WorldState world;
  add_table(world);
  const Eigen::Vector3d head(0.05, 0.1, 0.8);
  world.set_head(0, head);
  // Face turned down by 40 deg towards the Kinect: forward = (0, -sin 40, -cos 40).
  const double down = rad(40);
  const Eigen::Vector3d forward(0, -std::sin(down), -std::cos(down));
  const Eigen::Vector3d down_axis(0, -std::cos(down), std::sin(down));  // head y: towards the chin
  Eigen::Matrix3d R;
  R.col(2) = forward;
  R.col(1) = -down_axis;
  R.col(0) = R.col(1).cross(R.col(2));
  world.set_head_pose(0, HeadPose{geometry::RigidTransformd(R, head)});
  const auto s = world.snapshot();
  EXPECT_NEAR((get_head_gaze(*s).value - forward).norm(), 0, 1e-12);
  // Table plane y = -0.3: the ray travels 0.4 m down, i.e. 0.4 / tan(40) towards -z.
  const auto hit = get_head_gaze_on_plane(*s);
  ASSERT_TRUE(hit.success);
  EXPECT_NEAR(hit.value.y(), -0.3, 1e-12);
  EXPECT_NEAR(hit.value.z(), 0.8 - 0.4 / std::tan(down), 1e-12);
  // A plane behind the head: no point.
  Plane ceiling{Eigen::Vector3d::UnitY(), 2.0};
  EXPECT_FALSE(get_head_gaze_on_plane(*s, ceiling).success);
}

TEST(Primitives, ObjectsLeftRightRegionDistanceAndIdentity) {
  WorldState world;
  add_table(world);
  world.set_objects(1, {{7, {0.15, -0.27, 0.45}}, {3, {-0.15, -0.27, 0.5}}});
  const auto s = world.snapshot();
  const auto both = get_objects(*s);
  ASSERT_TRUE(both.left && both.right);
  EXPECT_EQ(both.left->id, 3);
  EXPECT_EQ(both.encode(), (std::vector<double>{-0.15, -0.27, 0.5, 1, 0.15, -0.27, 0.45, 1}));
  const auto in_region = get_objects_in_region(*s, Region{{0, -1, 0}, {1, 1, 1}});
  EXPECT_EQ(in_region.encode(), (std::vector<double>{1, 0.15, -0.27, 0.45}));
  EXPECT_NEAR(get_object_table_distance(*s, Eigen::Vector3d(0.15, -0.27, 0.45)).distance_m, 0.03, 1e-12);
  EXPECT_EQ(identify_object(*s, Eigen::Vector3d(0.14, -0.25, 0.47)).id, 7);
  EXPECT_FALSE(identify_object(*s, Eigen::Vector3d(0.0, 0.3, 0.47)).success);
  EXPECT_EQ(track_object(*s, 3).encode(), (std::vector<double>{-0.15, -0.27, 0.5}));
  EXPECT_FALSE(track_object(*s, 99).success);
  // One object only: placed by the side of the table centre (x = 0) it is on.
  world.set_objects(2, {{7, {0.15, -0.27, 0.45}}});
  const auto one = get_objects(*world.snapshot());
  EXPECT_FALSE(one.left.has_value());
  EXPECT_EQ(one.encode()[3], 0.0);
  EXPECT_EQ(one.encode()[7], 1.0);
}

TEST(Primitives, GripLocationIsTheLastOnTablePositionBeforeTheLift) {
  WorldState world;
  add_table(world);
  for (int i = 0; i < 30; ++i) {
    const double t = 0.1 * i;
    double lift = 0;
    if (i >= 10 && i < 20) lift = 0.04 * (i - 9);  // picked up at t = 1.0, 4 cm per frame
    world.set_objects(t, {{1, {-0.15, -0.27 + lift, 0.45 + 0.5 * lift}}, {2, {0.15, -0.27, 0.45}}});
  }
  const auto grip = get_grip_location(*world.snapshot());
  ASSERT_TRUE(grip.success);
  // Heights above the rest: the first sample more than 3 cm up is i = 10 (4 cm), so the grip is the
  // sample at i = 9, still at rest.
  EXPECT_NEAR(grip.timestamp_s, 0.9, 1e-12);
  EXPECT_NEAR((grip.value - Eigen::Vector3d(-0.15, -0.27, 0.45)).norm(), 0, 1e-12);
  EXPECT_FALSE(get_grip_location(*world.snapshot(), 2).success);  // never lifted
}

TEST(Primitives, SoundDirectionThresholdAndSide) {
  WorldState world;
  world.set_sound(1, SoundDirection{rad(-11), rad(2), -20, 0.9});
  const auto heard = get_sound_direction(*world.snapshot());
  ASSERT_TRUE(heard.success);
  EXPECT_EQ(heard.side, SoundSide::left);
  EXPECT_NEAR(heard.encode()[0], -11, 1e-9);
  EXPECT_FALSE(get_sound_direction(*world.snapshot(), -10.0).success);  // quieter than the threshold
  EXPECT_EQ(sound_side(rad(4.9), rad(5)), SoundSide::middle);
  EXPECT_EQ(sound_side(rad(5.1), rad(5)), SoundSide::right);
}

TEST(Primitives, WavingIsARaisedHandMovingSideways) {
  WorldState waving, still;
  for (int i = 0; i < 60; ++i) {
    const double t = i / 30.0;
    Skeleton k = skeleton_with_arms(rad(90), 0, rad(20), 0);
    k[Joint::right_hand] =
        k[Joint::right_elbow] + Eigen::Vector3d(0.12 * std::sin(2 * kPi * 1.5 * t), 0.25, 0);
    waving.set_skeleton(t, k);
    still.set_skeleton(t, skeleton_with_arms(rad(90), 0, rad(20), 0));
  }
  const auto yes = identify_trajectory(*waving.snapshot());
  ASSERT_TRUE(yes.success);
  EXPECT_TRUE(yes.waving);
  EXPECT_EQ(yes.encode(), std::vector<double>{1.0});
  EXPECT_FALSE(identify_trajectory(*still.snapshot()).waving);
  const auto track = track_hand(*waving.snapshot(), Hand::right);
  EXPECT_TRUE(track.success);
  EXPECT_EQ(track.trajectory.size(), 60u);
}

TEST(Primitives, FacesEyesIdsAndSpeech) {
  WorldState world;
  EXPECT_TRUE(get_faces(*world.snapshot()).encode().empty());
  world.set_faces(1, {{0.05, 0.1, 0.8}, {1, 1, 1}}, 2);
  world.set_eyes(1, Eyes{{0.02, 0.12, 0.78}, {0.08, 0.12, 0.78}});
  world.set_face_id(1, 4);
  world.set_expression_id(1, 1);
  world.set_voice_id(1, 0);
  world.set_speech(1, Speech{3, "hello robot"});
  const auto s = world.snapshot();
  EXPECT_EQ(get_faces(*s).encode(), (std::vector<double>{2, 0.05, 0.1, 0.8, 1, 1, 1}));
  EXPECT_EQ(track_face(*s).encode(), (std::vector<double>{0.05, 0.1, 0.8}));
  EXPECT_EQ(s->face_source.value, 2);
  EXPECT_EQ(get_eyes(*s).encode().size(), 6u);
  EXPECT_EQ(identify_face(*s).encode(), std::vector<double>{4});
  EXPECT_EQ(identify_face_expression(*s).encode(), std::vector<double>{1});
  EXPECT_EQ(identify_voice(*s).encode(), std::vector<double>{0});
  EXPECT_EQ(recognize_speech(*s).text, "hello robot");
}

TEST(Primitives, OptionsAreChecked) {
  PrimitiveOptions o;
  o.check();
  o.lift_threshold_m = 0;
  EXPECT_THROW(o.check(), InvalidArgument);
}
