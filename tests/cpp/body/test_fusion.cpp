// Fusion: a UTKinect episode split into two synthetic sensors with known world_from_sensor,
// noise, dropped joints and different rates; joint-wise rules on hand-made cases.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "data_path.hpp"
#include "rigsense/body/fusion.hpp"
#include "rigsense/body/skeleton_io.hpp"

using namespace rigsense::body;
using rigsense::geometry::RigidTransformd;

namespace {
/// What a sensor at world_from_sensor reports of `truth`: noise, 15 % of the joints dropped,
/// 10 % inferred (with three times the noise).
Skeleton observe(const Skeleton& truth_in_world, const RigidTransformd& world_from_sensor, double sigma_m,
                 std::mt19937& random) {
  std::normal_distribution<double> noise(0, sigma_m);
  std::uniform_real_distribution<double> uniform(0, 1);
  Skeleton s(truth_in_world.joint_set, truth_in_world.timestamp_s, 1);
  const RigidTransformd sensor_from_world = world_from_sensor.inverse();
  for (int j = 0; j < s.size(); ++j) {
    const double u = uniform(random);
    if (u < 0.15) continue;
    const bool inferred = u < 0.25;
    const double scale = inferred ? 3.0 : 1.0;
    const Eigen::Vector3d p = sensor_from_world * truth_in_world.position(j) +
                              scale * Eigen::Vector3d(noise(random), noise(random), noise(random));
    s.set(j, p, inferred ? TrackingState::inferred : TrackingState::tracked, inferred ? 0.5 : 1.0);
  }
  return s;
}

struct Rms {
  double squares = 0;
  long n = 0;
  void add(const Eigen::Vector3d& error) { squares += error.squaredNorm(), ++n; }
  double value() const { return std::sqrt(squares / double(std::max(1L, n))); }
};
}  // namespace

TEST(Fusion, TwoSyntheticSensorsBeatEitherAloneOnAUtkinectEpisode) {
  RIGSENSE_REQUIRE_DATA(path, "skeleton/UTKinect-Action3D/joints/joints_s02_e01.txt");
  const SkeletonSequence truth = load_utkinect(path.string());
  const RigidTransformd world_from_a = RigidTransformd::from_axis_angle({0, 0.35, 0}, {1.0, 0.1, -0.5});
  const RigidTransformd world_from_b = RigidTransformd::from_axis_angle({0.05, -0.6, 0}, {-1.5, 0.2, 0.3});
  std::mt19937 random(2024);
  // Sensor a sees every frame; sensor b every second frame (half the rate), from elsewhere.
  SkeletonStream stream_a, stream_b;
  std::vector<double> times;
  Rms alone_a, alone_b;
  for (std::size_t i = 0; i < truth.frames.size(); ++i) {
    const Skeleton& t = truth.frames[i];
    const Skeleton a = observe(t, world_from_a, 0.03, random);
    stream_a.push({t.timestamp_s, {a}});
    times.push_back(t.timestamp_s);
    for (int j = 0; j < a.size(); ++j) {
      if (a.usable(j)) alone_a.add(world_from_a * a.position(j) - t.position(j));
    }
    if (i % 2 == 0) {
      const Skeleton b = observe(t, world_from_b, 0.03, random);
      stream_b.push({t.timestamp_s, {b}});
      for (int j = 0; j < b.size(); ++j) {
        if (b.usable(j)) alone_b.add(world_from_b * b.position(j) - t.position(j));
      }
    }
  }
  FusionOptions options;
  options.max_interpolation_gap_s = 0.6;  // b's frames are 8-16 UTKinect frames (0.27-0.53 s) apart
  options.max_time_offset_s = 0.01;
  const SkeletonFuser fuser({world_from_a, world_from_b}, options);
  const auto fused = fuser.fuse_streams({stream_a, stream_b}, times);
  Rms both;
  long joints_fused = 0, joints_a = 0, used_both = 0;
  for (std::size_t i = 0; i < fused.size(); ++i) {
    ASSERT_EQ(fused[i].size(), 1u) << "one person at " << times[i];
    const FusedSkeleton& f = fused[i][0];
    for (int j = 0; j < f.skeleton.size(); ++j) {
      if (!f.skeleton.usable(j)) continue;
      ++joints_fused;
      used_both += f.used_sensors[std::size_t(j)] == 3u;
      both.add(f.skeleton.position(j) - truth.frames[i].position(j));
    }
  }
  joints_a = alone_a.n;
  std::printf("rms: fused %.1f mm (%ld joints), a alone %.1f mm (%ld), b alone %.1f mm (%ld)\n",
              1000 * both.value(), joints_fused, 1000 * alone_a.value(), alone_a.n, 1000 * alone_b.value(),
              alone_b.n);
  EXPECT_LT(both.value(), alone_a.value()) << "fused " << both.value() << " m, a alone " << alone_a.value();
  EXPECT_LT(both.value(), alone_b.value()) << "fused " << both.value() << " m, b alone " << alone_b.value();
  EXPECT_GT(joints_fused, joints_a) << "fusion fills joints a dropped";
  EXPECT_GT(used_both, joints_fused / 2);
  RecordProperty("rms_fused_mm", int(1000 * both.value()));
}

Skeleton at(std::initializer_list<std::pair<int, Eigen::Vector3d>> joints,
            TrackingState state = TrackingState::tracked) {
  Skeleton s(JointSet::upper_body, 0, 0);
  for (const auto& [j, p] : joints) s.set(j, p, state, 1.0);
  return s;
}

TEST(Fusion, WeightsSubstitutesRejectsAndSaysWhere) {
  const Eigen::Vector3d x(1, 1, 2);
  // Joint 0: three sensors, sensor 2 disagrees by 0.5 m -> rejected; joint 1 only sensor 1 has.
  // Joint 2: tracked (sensor 0) and inferred (sensor 1) 0.1 m apart: weighted 1 : 0.25.
  std::vector<BodyView> views{
      {0, at({{0, x}, {2, x}})},
      {1, at({{0, x + Eigen::Vector3d(0.02, 0, 0)}, {1, x}})},
      {2, at({{0, x + Eigen::Vector3d(0.5, 0, 0)}})},
  };
  views[1].skeleton_in_world.set(2, x + Eigen::Vector3d(0, 0.1, 0), TrackingState::inferred, 1.0);
  const FusedSkeleton f = fuse_views(views, 3);
  EXPECT_NEAR(f.skeleton.position(0).x(), 1.01, 1e-12);
  EXPECT_EQ(f.used_sensors[0], 0b011u);
  EXPECT_EQ(f.rejected_sensors[0], 0b100u);
  EXPECT_EQ(f.used_sensors[1], 0b010u);
  EXPECT_EQ(f.rejected_joints, 1);
  EXPECT_NEAR(f.skeleton.position(2).y(), 1 + 0.1 * 0.25 / 1.25, 1e-12);
  EXPECT_EQ(f.skeleton.states[2], TrackingState::tracked);
  EXPECT_EQ(f.substituted_joints, 1);
  EXPECT_FALSE(f.skeleton.usable(3));
  // Two that disagree: the inferred one goes.
  std::vector<BodyView> two{{0, at({{4, x}}, TrackingState::inferred)},
                            {1, at({{4, x + Eigen::Vector3d(0, 0, 0.4)}})}};
  const FusedSkeleton g = fuse_views(two, 2);
  EXPECT_EQ(g.used_sensors[4], 0b10u);
  EXPECT_NEAR(g.skeleton.position(4).z(), 2.4, 1e-12);
}

TEST(Fusion, TwoPeopleSeenByTwoSensorsStayTwoPeople) {
  auto person = [](double x) {
    Skeleton s(JointSet::kinect_v2, 0, int(10 * x));
    for (int j = 0; j < s.size(); ++j) s.set(j, Eigen::Vector3d(x, 0.05 * j, 3));
    return s;
  };
  const RigidTransformd world_from_b = RigidTransformd::from_axis_angle({0, M_PI / 2, 0}, {0.5, 0, 1});
  std::vector<Skeleton> seen_by_b;
  for (double x : {2.0, -1.0}) {  // reported in b's own frame, in the other order
    Skeleton s = person(x);
    s.positions_m = world_from_b.inverse().apply(s.positions_m);
    seen_by_b.push_back(s);
  }
  const SkeletonFuser fuser({RigidTransformd(), world_from_b});
  const auto fused = fuser.fuse({{person(-1.0), person(2.0)}, seen_by_b});
  ASSERT_EQ(fused.size(), 2u);
  for (const FusedSkeleton& f : fused) {
    EXPECT_EQ(f.used_sensors[0], 0b11u);
    EXPECT_EQ(f.rejected_joints, 0);
  }
  EXPECT_NEAR(fused[0].skeleton.position(0).x(), -1.0, 1e-9);
  EXPECT_NEAR(fused[1].skeleton.position(0).x(), 2.0, 1e-9);
}

TEST(Fusion, StreamsRejectClocksGoingBackwardsAndInterpolate) {
  SkeletonStream stream;
  auto frame = [](double t, double x) {
    Skeleton s(JointSet::upper_body, t, 5);
    s.set(0, Eigen::Vector3d(x, 0, 0));
    return SensorFrame{t, {s}};
  };
  EXPECT_TRUE(stream.push(frame(1.0, 0.0)));
  EXPECT_TRUE(stream.push(frame(1.1, 1.0)));
  EXPECT_FALSE(stream.push(frame(1.05, 9.0)));
  EXPECT_FALSE(stream.push(frame(std::nan(""), 9.0)));
  EXPECT_EQ(stream.out_of_order_dropped(), 2);
  const FusionOptions options;
  const auto mid = stream.at(1.075, options);
  ASSERT_TRUE(mid && mid->size() == 1);
  EXPECT_NEAR((*mid)[0].position(0).x(), 0.75, 1e-12);
  EXPECT_FALSE(stream.at(2.0, options).has_value());
  EXPECT_TRUE(stream.at(1.15, options).has_value());  // nearest within max_time_offset_s
  FusionOptions bad;
  bad.disagreement_m = 0;
  EXPECT_THROW(bad.check(), rigsense::InvalidArgument);
  EXPECT_THROW(SkeletonFuser({}), rigsense::InvalidArgument);
}

TEST(Fusion, SensorPosesComeFromTheRigFile) {
  rigsense::geometry::Rig rig;
  rigsense::geometry::SensorCalibration k0, k1;
  k0.id = "kinect0", k0.kind = "kinect_v2";
  k1.id = "kinect1", k1.kind = "kinect_v2";
  k1.world_from_sensor = RigidTransformd::from_axis_angle({0, M_PI, 0}, {-2.26, 0, 4.0});  // facing kinect0
  rig.sensors = {k0, k1};
  const SkeletonFuser fuser = SkeletonFuser::from_rig(rig, {"kinect1", "kinect0"});
  ASSERT_EQ(fuser.sensor_count(), 2);
  Skeleton in_world(JointSet::kinect_v2, 0, 1);
  for (int j = 0; j < in_world.size(); ++j) in_world.set(j, Eigen::Vector3d(-1.0, 0.05 * j - 0.5, 2.0));
  Skeleton seen_by_k1 = in_world;
  seen_by_k1.positions_m = k1.world_from_sensor.inverse().apply(in_world.positions_m);
  const auto fused = fuser.fuse({{seen_by_k1}, {in_world}});
  ASSERT_EQ(fused.size(), 1u);
  EXPECT_LT((fused[0].skeleton.positions_m - in_world.positions_m).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(fused[0].used_sensors[3], 0b11u);
  EXPECT_THROW(SkeletonFuser::from_rig(rig, {"kinect7"}), rigsense::InvalidArgument);
}
