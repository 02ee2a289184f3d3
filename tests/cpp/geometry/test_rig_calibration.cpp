// Rig calibration rebuilds report 001 Table 5.1's three camera poses (P = R P' + t, i.e.
// kinect_from_cam, translations read as millimetres) from marked pairs synthesised from them:
// a smooth non-planar scene is rendered into a Kinect depth image, Kinect pixels are picked,
// back-projected and projected into each camera with the table's pose.
#include <gtest/gtest.h>

#include <random>

#include "rigsense/geometry/detail/procrustes.hpp"
#include "rigsense/geometry/rig_calibration.hpp"

namespace {
using namespace rigsense::geometry;

RigidTransformd table_5_1(int camera) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t_mm;
  if (camera == 0) {
    R << -0.98808, 0.08217, 0.13015, -0.01150, -0.88261, 0.46996, 0.15349, 0.46287, 0.87304;
    t_mm << -23.4745, -139.0706, 36.2407;
  } else if (camera == 1) {
    R << -0.94568, 0.24830, 0.20983, 0.01914, -0.60182, 0.79841, 0.32452, 0.75906, 0.56438;
    t_mm << -265.7251, -640.1735, 251.9052;
  } else {
    R << -0.83212, -0.43233, -0.34736, -0.11177, -0.48276, 0.86859, -0.54321, 0.76160, 0.35339;
    t_mm << 457.1840, -634.0433, 509.5746;
  }
  // The table prints five digits: project onto the nearest rotation.
  return RigidTransformd(rigsense::geometry::detail::nearest_rotation<double>(R), t_mm / 1000.0);
}

Rig make_rig() {
  Rig rig;
  SensorCalibration kinect;
  kinect.id = "kinect0";
  kinect.kind = "kinect_v1";
  kinect.colour = PinholeCamerad(Intrinsics<double>{525, 525, 319.5, 239.5, 0, 640, 480});
  rig.sensors.push_back(kinect);
  for (int c = 0; c < 3; ++c) {
    SensorCalibration camera;
    camera.id = "camera" + std::to_string(c);
    camera.kind = "camera";
    camera.colour = PinholeCamerad(Intrinsics<double>{1000, 1000, 639.5, 479.5, 0, 1280, 960});
    rig.sensors.push_back(camera);  // world_from_sensor: identity until calibrated
  }
  return rig;
}

// Depth of a smooth bumpy surface about 1.6 m away, float32 metres on the colour grid.
cv::Mat scene_depth() {
  cv::Mat depth(480, 640, CV_32FC1);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u)
      depth.at<float>(v, u) = float(1.6 + 0.25 * std::sin(u / 90.0) * std::cos(v / 70.0));
  return depth;
}

std::vector<MarkedPair> synthesise_pairs(const Rig& rig, const cv::Mat& depth, int per_camera,
                                         double noise_px, int wrong_marks, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick_u(0, 639), pick_v(0, 479);
  std::normal_distribution<double> noise(0.0, noise_px);
  const auto& kinect = rig.sensor("kinect0").colour;
  std::vector<MarkedPair> pairs;
  for (int c = 0; c < 3; ++c) {
    const auto& camera = rig.sensor("camera" + std::to_string(c)).colour;
    const RigidTransformd cam_from_kinect = table_5_1(c).inverse();
    int made = 0;
    while (made < per_camera) {
      const Eigen::Vector2d kinect_px(pick_u(rng), pick_v(rng));
      const Eigen::Vector3d X =
          kinect.unproject(kinect_px, depth.at<float>(int(kinect_px.y()), int(kinect_px.x())));
      const Eigen::Vector2d camera_px = camera.project(cam_from_kinect * X);
      if (!camera_px.allFinite() || camera_px.x() < 0 || camera_px.y() < 0 || camera_px.x() > 1279 ||
          camera_px.y() > 959) {
        continue;
      }
      Eigen::Vector2d marked = camera_px + Eigen::Vector2d(noise(rng), noise(rng));
      if (made < wrong_marks)
        marked = Eigen::Vector2d(std::fmod(marked.x() + 400, 1280), std::fmod(marked.y() + 300, 960));
      pairs.push_back({"camera" + std::to_string(c), marked, kinect_px});
      ++made;
    }
  }
  return pairs;
}

TEST(RigCalibration, RebuildsTable51FromExactPairs) {
  const Rig rig = make_rig();
  const cv::Mat depth = scene_depth();
  RigCalibrationOptions options;
  options.depth_window_px = 0;  // exact pixels: the depth at the marked pixel itself
  const auto result = calibrate_rig(rig, depth, synthesise_pairs(rig, depth, 20, 0.0, 0, 1), options);
  ASSERT_TRUE(result.success);
  ASSERT_EQ(result.cameras.size(), 3u);
  for (int c = 0; c < 3; ++c) {
    const auto& camera = result.cameras[c];
    ASSERT_TRUE(camera.success) << camera.message;
    EXPECT_LT(camera.kinect_from_cam.rotation_angle_to(table_5_1(c)) * 180 / M_PI, 1e-6) << camera.camera_id;
    EXPECT_LT(camera.kinect_from_cam.translation_distance_to(table_5_1(c)), 1e-7) << camera.camera_id;
    EXPECT_LT(result.rig.sensor(camera.camera_id).world_from_sensor.translation_distance_to(table_5_1(c)),
              1e-7);
    EXPECT_EQ(camera.pairs.size(), 20u);
    for (const auto& pair : camera.pairs) EXPECT_LT(pair.reprojection_error_px, 1e-6);
  }
}

TEST(RigCalibration, NoisyMarksAndWrongMarksStillGiveTheTablePoses) {
  const Rig rig = make_rig();
  const cv::Mat depth = scene_depth();
  const auto pairs = synthesise_pairs(rig, depth, 20, 1.0, 3, 2);  // 1 px marking noise, 3 wrong marks each
  const auto result = calibrate_rig(rig, depth, pairs);
  ASSERT_TRUE(result.success);
  for (int c = 0; c < 3; ++c) {
    const auto& camera = result.cameras[c];
    ASSERT_TRUE(camera.success) << camera.message;
    EXPECT_LT(camera.kinect_from_cam.rotation_angle_to(table_5_1(c)) * 180 / M_PI, 1.0) << camera.camera_id;
    EXPECT_LT(camera.kinect_from_cam.translation_distance_to(table_5_1(c)), 0.03) << camera.camera_id;
    for (int k = 0; k < 3; ++k) EXPECT_FALSE(camera.pairs[k].inlier) << "wrong mark " << k << " kept";
    EXPECT_GE(camera.estimate.num_inliers, 15);
  }
  const std::string csv = pair_report_csv(result);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 61);
}

TEST(RigCalibration, PairsFileParsingAndErrors) {
  const auto pairs = parse_marked_pairs(
      "camera_id,camera_u,camera_v,kinect_u,kinect_v\n# a comment\n"
      "camera0, 10.5, 20, 30, 40\ncamera1,1,2,3,4 # trailing\n");
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].camera_id, "camera0");
  EXPECT_DOUBLE_EQ(pairs[0].camera_px.x(), 10.5);
  EXPECT_DOUBLE_EQ(pairs[1].kinect_px.y(), 4);
  EXPECT_THROW(parse_marked_pairs("camera0,1,2,3\n"), rigsense::FileError);
  EXPECT_THROW(parse_marked_pairs("camera0,1,x,3,4\n"), rigsense::FileError);
  const Rig rig = make_rig();
  EXPECT_THROW(calibrate_rig(rig, scene_depth(), {{"camera9", {1, 2}, {3, 4}}}), rigsense::InvalidArgument);
  EXPECT_THROW(calibrate_rig(rig, cv::Mat(10, 10, CV_32FC1, 1.0f), {{"camera0", {1, 2}, {3, 4}}}),
               rigsense::InvalidArgument);
}

TEST(RigCalibration, PairsWithoutDepthAreDroppedAndTooFewFail) {
  const Rig rig = make_rig();
  const cv::Mat holes(480, 640, CV_32FC1, std::numeric_limits<float>::quiet_NaN());
  const cv::Mat depth = scene_depth();
  const auto result = calibrate_rig(rig, holes, synthesise_pairs(rig, depth, 10, 0.0, 0, 3));
  EXPECT_FALSE(result.success);
  for (const auto& camera : result.cameras) {
    EXPECT_FALSE(camera.success);
    EXPECT_NE(camera.message.find("valid Kinect depth"), std::string::npos) << camera.message;
    // The rig keeps the old (identity) pose of a camera that failed.
    EXPECT_LT(result.rig.sensor(camera.camera_id).world_from_sensor.translation().norm(), 1e-12);
  }
}

}  // namespace
