// The live view's preview stream (preview.hpp): thumbnails, their header, the scene message and
// the config section. The stream on a real socket is tested in python/tests/test_view_preview.py.
#include "rigsense/rig/preview.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rigsense/core/errors.hpp"
#include "rigsense/rig/runner_config.hpp"

namespace rigsense::rig {
namespace {
using nlohmann::json;

cv::Mat gradient(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u)
      image.at<cv::Vec3b>(v, u) = cv::Vec3b(uchar(u * 255 / width), uchar(v * 255 / height), 128);
  return image;
}

TEST(Preview, AWideFrameIsScaledDownToMaxWidthAndDecodesToTheSameImage) {
  const cv::Mat frame = gradient(640, 480);
  const PreviewImage image = preview_image(frame, 320, 90);
  EXPECT_EQ(image.width, 320);
  EXPECT_EQ(image.height, 240);
  EXPECT_DOUBLE_EQ(image.scale, 0.5);
  const cv::Mat decoded = cv::imdecode(image.jpeg, cv::IMREAD_COLOR);
  ASSERT_EQ(decoded.size(), cv::Size(320, 240));
  cv::Mat expected;
  cv::resize(frame, expected, decoded.size(), 0, 0, cv::INTER_AREA);
  EXPECT_LT(cv::norm(decoded, expected, cv::NORM_L1) / double(decoded.total() * 3), 3.0);  // JPEG at 90
}

TEST(Preview, ANarrowFrameKeepsItsSizeAndGreyIsAccepted) {
  const PreviewImage image = preview_image(gradient(200, 100), 640, 75);
  EXPECT_EQ(image.width, 200);
  EXPECT_EQ(image.height, 100);
  EXPECT_DOUBLE_EQ(image.scale, 1.0);
  cv::Mat grey(50, 80, CV_8UC1, cv::Scalar(77));
  EXPECT_EQ(preview_image(grey, 40, 75).width, 40);
}

TEST(Preview, AnImageThatIsNotEightBitIsRefused) {
  EXPECT_THROW(preview_image(cv::Mat(10, 10, CV_16UC1, cv::Scalar(5)), 640, 75), InvalidArgument);
  EXPECT_THROW(preview_image(cv::Mat(), 640, 75), InvalidArgument);
}

TEST(Preview, TheHeaderSaysTheSizesAndTheScale) {
  const PreviewImage image = preview_image(gradient(640, 480), 320, 75);
  const json h = json::parse(preview_header_json("camera1", 12.5, cv::Size(640, 480), image, 1.25, false));
  EXPECT_EQ(h["sensor"], "camera1");
  EXPECT_EQ(h["timestamp_s"], 12.5);
  EXPECT_EQ(h["width"], 320);
  EXPECT_EQ(h["height"], 240);
  EXPECT_EQ(h["frame_width"], 640);
  EXPECT_EQ(h["scale"], 0.5);
  EXPECT_EQ(h["encode_ms"], 1.25);
  EXPECT_EQ(h["corrupt"], false);
}

geometry::Rig two_sensor_rig() {
  geometry::Rig rig;
  for (const char* id : {"kinect0", "camera0"}) {
    geometry::SensorCalibration s;
    s.id = id;
    s.kind = std::string(id) == "kinect0" ? "kinect_v1" : "camera";
    geometry::Intrinsics<double> K;
    K.width = 640, K.height = 480, K.fx = K.fy = 525, K.cx = 319.5, K.cy = 239.5;
    s.colour = geometry::PinholeCamera<double>(K, {});
    rig.sensors.push_back(s);
  }
  return rig;
}

template <typename T>
world::Timed<T> timed(const T& value, double timestamp_s) {
  return {value, timestamp_s, true};
}

TEST(Preview, TheSceneCarriesIdsAndLeavesOutWhatIsStaleOrUnusable) {
  world::WorldSnapshot s;
  world::Person child;
  child.id = 7;
  child.is_child = true;
  for (int k = 0; k < world::kJointCount; ++k)
    child.skeleton_in_world.joints[std::size_t(k)] = {0.1 * k, 0.2, 1.5};
  child.skeleton_in_world.joints[5] = Eigen::Vector3d::Constant(std::nan(""));  // a lost hand
  s.people = timed(std::vector<world::Person>{child}, 10.0);
  s.objects = timed(std::vector<world::TrackedObject>{{3, {0.2, 0.0, 0.5}}, {9, {-0.2, 0.0, 0.5}}}, 10.0);
  s.head_in_world = timed(Eigen::Vector3d(0.0, 0.4, 0.9), 9.0);  // 1 s old: stale at 0.5 s
  world::TablePoints table;
  table.p1 = {1, 0, 0};
  table.p2 = {0, 0, 1};
  s.table = timed(table, 1.0);  // old, but the table stays where it is
  world::SoundDirection sound;
  sound.horizontal_rad = M_PI / 6;
  s.sound = timed(sound, 10.0);
  world::FaceLandmarks landmarks;
  landmarks.camera = 1;
  landmarks.points_px = {{100, 120}, {110, 121}};
  s.face_landmarks = timed(landmarks, 10.0);
  const json j = json::parse(scene_json(s, two_sensor_rig(), 10.0, 0.5));

  ASSERT_EQ(j["rig"]["sensors"].size(), 2u);
  EXPECT_EQ(j["rig"]["sensors"][1]["id"], "camera0");
  ASSERT_EQ(j["people"].size(), 1u);
  EXPECT_EQ(j["people"][0]["id"], 7);
  EXPECT_EQ(j["people"][0]["is_child"], true);
  ASSERT_EQ(j["people"][0]["joints"].size(), 10u);
  EXPECT_TRUE(j["people"][0]["joints"][5].is_null());
  EXPECT_DOUBLE_EQ(j["people"][0]["joints"][3][0].get<double>(), 0.3);
  ASSERT_EQ(j["objects"].size(), 2u);
  EXPECT_EQ(j["objects"][1]["id"], 9);
  EXPECT_TRUE(j["head"].is_null());
  EXPECT_TRUE(j["eye_gaze"].is_null());
  EXPECT_EQ(j["table"][1], json::array({1.0, 0.0, 0.0}));
  EXPECT_NEAR(j["sound"]["horizontal_deg"].get<double>(), 30.0, 1e-9);
  EXPECT_EQ(j["landmarks"]["sensor"], "camera0");
  EXPECT_EQ(j["landmarks"]["points_px"][1], json::array({110.0, 121.0}));
  EXPECT_TRUE(j["robot_head"].is_null());
}

TEST(Preview, WithoutPeopleTheTrackedSkeletonIsTheChild) {
  world::WorldSnapshot s;
  world::Skeleton skeleton;
  for (auto& joint : skeleton.joints) joint = {0.0, 0.2, 1.5};  // Eigen leaves them uninitialised
  skeleton.tracked = true;
  skeleton.id = 2;
  s.skeleton = timed(skeleton, 3.0);
  const json j = json::parse(scene_json(s, two_sensor_rig(), 3.0, 0.5));
  ASSERT_EQ(j["people"].size(), 1u);
  EXPECT_EQ(j["people"][0]["id"], 2);
  EXPECT_EQ(j["people"][0]["is_child"], true);
}

RunnerConfig config_with(const std::string& preview) {
  return parse_runner_config(R"({"sources": [{"id": "c", "kind": "synthetic"}], "preview": )" + preview + "}",
                             "x.json", "/tmp");
}

std::string refusal(const std::string& preview) {
  try {
    config_with(preview);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Preview, TheConfigSectionTurnsItOnAndIsChecked) {
  const RunnerConfig off =
      parse_runner_config(R"({"sources": [{"id": "c", "kind": "synthetic"}]})", "x.json", "/tmp");
  EXPECT_FALSE(off.preview.enabled);
  const RunnerConfig on = config_with(R"({"fps": 2.5, "max_width": 320, "jpeg_quality": 60})");
  EXPECT_TRUE(on.preview.enabled);
  EXPECT_EQ(on.preview.fps, 2.5);
  EXPECT_EQ(on.preview.max_width, 320);
  EXPECT_EQ(on.preview.jpeg_quality, 60);
  EXPECT_FALSE(config_with(R"({"enabled": false})").preview.enabled);
  EXPECT_NE(refusal(R"({"fsp": 4})").find("preview: unknown field 'fsp'"), std::string::npos);
  EXPECT_NE(refusal(R"({"fps": 31})").find("preview.fps: must be in (0, 30]"), std::string::npos);
  EXPECT_NE(refusal(R"({"max_width": 5000})").find("preview.max_width"), std::string::npos);
  EXPECT_NE(refusal(R"({"jpeg_quality": 5})").find("preview.jpeg_quality"), std::string::npos);
  EXPECT_NE(refusal(R"({"max_width": 320.5})").find("preview.max_width: must be a whole number"),
            std::string::npos);
  EXPECT_NE(refusal(R"(4)").find("preview: must be an object"), std::string::npos);
}

}  // namespace
}  // namespace rigsense::rig
