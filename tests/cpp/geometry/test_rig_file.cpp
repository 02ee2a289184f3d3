#include <gtest/gtest.h>

#include <filesystem>

#include "rigsense/geometry/rig.hpp"

using namespace rigsense::geometry;

namespace {
const char* kRig = R"({
  "version": 1, "world_frame": "kinect0",
  "sensors": [
    {"id": "kinect0", "kind": "kinect_v1", "depth_scale": 1000,
     "intrinsics": {"width": 640, "height": 480, "fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5},
     "depth_intrinsics": {"width": 640, "height": 480, "fx": 580, "fy": 580, "cx": 314, "cy": 238,
                          "distortion": [-0.1, 0.39]},
     "colour_from_depth": {"R": [[1,0,0],[0,1,0],[0,0,1]], "t": [0.025, 0, 0]},
     "world_from_sensor": {"R": [[1,0,0],[0,1,0],[0,0,1]], "t": [0, 0, 0]}},
    {"id": "camera0", "kind": "camera",
     "intrinsics": {"width": 1280, "height": 960, "fx": 1000, "fy": 1000, "cx": 640, "cy": 480},
     "world_from_sensor": {"R": [[-0.98808, 0.08217, 0.13015], [-0.01150, -0.88261, 0.46996],
                                 [0.15349, 0.46287, 0.87304]], "t": [-0.0234745, -0.1390706, 0.0362407]}}
  ]})";
}  // namespace

TEST(RigFile, ParsesSensorsAndTransforms) {
  const Rig rig = parse_rig(kRig);
  ASSERT_EQ(rig.sensors.size(), 2u);
  const auto& kinect = rig.sensor("kinect0");
  ASSERT_TRUE(kinect.depth.has_value());
  EXPECT_DOUBLE_EQ(kinect.depth->distortion().coefficients[1], 0.39);
  EXPECT_DOUBLE_EQ(kinect.colour_from_depth->translation().x(), 0.025);
  // Report 001 Table 5.1 is printed to 5 decimals: re-orthonormalised on load, within 1e-4.
  const auto& camera = rig.sensor("camera0").world_from_sensor;
  EXPECT_NEAR(camera.rotation()(0, 0), -0.98808, 1e-3);
  EXPECT_LT((camera.rotation().transpose() * camera.rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(RigFile, SaveLoadRoundTrip) {
  const Rig rig = parse_rig(kRig);
  const auto path = std::filesystem::temp_directory_path() / "rigsense_test_rig.json";
  save_rig(rig, path.string());
  const Rig back = load_rig(path.string());
  std::filesystem::remove(path);
  ASSERT_EQ(back.sensors.size(), rig.sensors.size());
  EXPECT_LT(
      back.sensor("camera0").world_from_sensor.rotation_angle_to(rig.sensor("camera0").world_from_sensor),
      1e-12);
  EXPECT_EQ(back.sensor("kinect0").depth->intrinsics().fx, 580);
}

TEST(RigFile, ErrorsNameTheFileAndTheField) {
  auto expect_error = [](const std::string& text, const std::string& needle) {
    try {
      parse_rig(text, "rig.json");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const rigsense::FileError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("rig.json"), std::string::npos) << e.what();
    }
  };
  expect_error("{not json", "not valid JSON");
  expect_error(R"({"version": 1e309})", "not valid JSON");  // out_of_range, not a parse_error
  expect_error(R"({"version": 2, "sensors": []})", "unknown version 2");
  expect_error(R"({"version": 1})", "sensors");
  expect_error(
      R"({"version": 1, "sensors": [{"id": "a", "intrinsics": {"width": 1, "height": 1, "fx": -5, "fy": 1, "cx": 0, "cy": 0},
      "world_from_sensor": {"R": [[1,0,0],[0,1,0],[0,0,1]], "t": [0,0,0]}}]})",
      "sensors[0].intrinsics");
  expect_error(
      R"({"version": 1, "sensors": [{"id": "a", "intrinsics": {"width": 1, "height": 1, "fx": 5, "fy": 1, "cx": 0, "cy": 0},
      "world_from_sensor": {"R": [[2,0,0],[0,1,0],[0,0,1]], "t": [0,0,0]}}]})",
      "world_from_sensor");
  EXPECT_THROW(load_rig("/nonexistent/rig.json"), rigsense::FileError);
  EXPECT_THROW(parse_rig(kRig).sensor("camera7"), rigsense::InvalidArgument);
}

TEST(RigFile, CamIdIsTheFilesCodeElseTheCamerasPlaceAmongTheCameras) {
  using namespace rigsense::geometry;
  const std::string camera =
      R"("intrinsics": {"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240},
      "world_from_sensor": {"R": [[1,0,0],[0,1,0],[0,0,1]], "t": [0,0,0]})";
  const Rig rig = parse_rig(R"({"version": 1, "sensors": [
      {"id": "kinect0", "kind": "kinect_v1", )" +
                            camera + R"(},
      {"id": "camera0", "kind": "camera", )" +
                            camera + R"(},
      {"id": "camera1", "kind": "camera", )" +
                            camera + R"(},
      {"id": "camera2", "kind": "camera", "cam_id": 0, )" +
                            camera + R"(}]})");
  EXPECT_EQ(cam_id_of(rig, 0), -1);  // a Kinect without a code
  EXPECT_EQ(cam_id_of(rig, 1), 0);   // the first camera in the file
  EXPECT_EQ(cam_id_of(rig, 2), 1);
  EXPECT_EQ(cam_id_of(rig, 3), 0);  // the file's code wins
  const Rig back = parse_rig(rig_to_json(rig));
  ASSERT_TRUE(back.sensors[3].cam_id.has_value());
  EXPECT_EQ(*back.sensors[3].cam_id, 0);
  EXPECT_FALSE(back.sensors[1].cam_id.has_value());
  EXPECT_THROW(parse_rig(R"({"version": 1, "sensors": [{"id": "c", "cam_id": -1, )" + camera + "}]}"),
               rigsense::FileError);
}
