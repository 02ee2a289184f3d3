#include <gtest/gtest.h>

#include <Eigen/Core>  // before opencv2/core/eigen.hpp
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>

#include "data_path.hpp"
#include "rigsense/geometry/depth_io.hpp"
#include "rigsense/geometry/register_depth.hpp"

using namespace rigsense::geometry;

namespace {
// A synthetic scene seen by the depth camera: a wall at 3 m with a box at 1.5 m in front.
cv::Mat wall_and_box_mm() {
  cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(3000));
  depth(cv::Rect(250, 180, 140, 120)).setTo(1500);
  return depth;
}

const PinholeCamera<double> kDepthCamera(Intrinsics<double>{580.0, 580.0, 314.0, 238.0, 0.0, 640, 480});
const PinholeCamera<double> kColourCamera(Intrinsics<double>{525.0, 525.0, 319.5, 239.5, 0.0, 640, 480});
// The colour camera 2.5 cm to the right of the depth camera, a little rotated.
const RigidTransform<double> kColourFromDepth = RigidTransform<double>::from_axis_angle(
    Eigen::Vector3d(0.002, -0.004, 0.001), Eigen::Vector3d(-0.025, 0.0, 0.0));
}  // namespace

TEST(RegisterDepth, MatchesOpenCvRegisterDepth) {
  const cv::Mat depth = wall_and_box_mm();
  RegistrationOptions options;
  options.encoding.depth_scale = 1000.0;
  const cv::Mat ours =
      register_depth(depth, kDepthCamera, kColourCamera, kColourFromDepth, cv::Size(640, 480), options);

  cv::Mat Rt;
  cv::eigen2cv(Eigen::Matrix4d(kColourFromDepth.matrix()), Rt);
  cv::Mat K_depth, K_colour, expected;
  cv::eigen2cv(Eigen::Matrix3d(kDepthCamera.intrinsics().matrix()), K_depth);
  cv::eigen2cv(Eigen::Matrix3d(kColourCamera.intrinsics().matrix()), K_colour);
  cv::rgbd::registerDepth(K_depth, K_colour, cv::Mat(), Rt, depth, cv::Size(640, 480), expected, false);
  ASSERT_EQ(expected.type(), CV_16UC1);

  int both = 0, agree = 0, valid_mismatch = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const float a = ours.at<float>(v, u);
      const uint16_t b = expected.at<uint16_t>(v, u);
      if (std::isnan(a) != (b == 0)) {
        ++valid_mismatch;
        continue;
      }
      if (b == 0) continue;
      ++both;
      agree += std::abs(a * 1000.0f - b) <= 1.0f;
    }
  }
  EXPECT_GT(both, 250000);
  // Rounding to the nearest pixel may differ by one pixel where a projection lands on a
  // half-pixel boundary next to the box edge: a handful of pixels, not a pattern.
  EXPECT_GE(double(agree) / both, 0.995) << agree << " of " << both;
  EXPECT_LE(valid_mismatch, 0.005 * 640 * 480);
}

TEST(RegisterDepth, ZBufferKeepsTheNearestSurfaceAndHolesStayInvalid) {
  cv::Mat depth = wall_and_box_mm();
  depth(cv::Rect(0, 0, 40, 40)).setTo(0);  // no reading in a corner
  RegistrationOptions options;
  options.encoding.depth_scale = 1000.0;
  options.fill_cracks = true;
  // A large baseline makes the box occlude part of the wall in the colour view.
  const auto colour_from_depth =
      RigidTransform<double>::from_axis_angle(Eigen::Vector3d::Zero(), Eigen::Vector3d(-0.3, 0, 0));
  const cv::Mat registered =
      register_depth(depth, kDepthCamera, kColourCamera, colour_from_depth, cv::Size(640, 480), options);
  // Where the box lands (shifted left by f * b / z = 525 * 0.3 / 1.5 = 105 px), only the box.
  int box_pixels = 0;
  for (int v = 200; v < 280; ++v) {
    for (int u = 200; u < 260; ++u) {
      const float z = registered.at<float>(v, u);
      ASSERT_FALSE(std::isnan(z)) << u << "," << v;
      box_pixels += std::abs(z - 1.5f) < 1e-3f;
    }
  }
  EXPECT_EQ(box_pixels, 80 * 60);
  EXPECT_TRUE(std::isnan(registered.at<float>(2, 2)));  // the corner hole stays a hole
}

TEST(RegisterDepth, BadInputNamesTheArgument) {
  EXPECT_THROW(register_depth(cv::Mat(), kDepthCamera, kColourCamera, kColourFromDepth, cv::Size(640, 480)),
               rigsense::InvalidArgument);
  EXPECT_THROW(
      register_depth(wall_and_box_mm(), kDepthCamera, kColourCamera, kColourFromDepth, cv::Size(0, 480)),
      rigsense::InvalidArgument);
  EXPECT_THROW(register_depth(cv::Mat(480, 640, CV_64FC1), kDepthCamera, kColourCamera, kColourFromDepth,
                              cv::Size(640, 480)),
               rigsense::InvalidArgument);
}

// The real unregistered NYU Depth v2 pair: after registration, depth discontinuities lie on
// colour edges (mean distance to the nearest Canny edge) far better than in the raw pair.
namespace {
double mean_edge_distance(const cv::Mat& depth_m, const cv::Mat& distance_to_colour_edge) {
  double sum = 0;
  int count = 0;
  const int border = 20;
  for (int v = border; v + 1 < depth_m.rows - border; ++v) {
    for (int u = border; u + 1 < depth_m.cols - border; ++u) {
      const float z = depth_m.at<float>(v, u), right = depth_m.at<float>(v, u + 1),
                  down = depth_m.at<float>(v + 1, u);
      const bool jump =
          (std::isfinite(z) && std::isfinite(right) && std::abs(z - right) > 0.1f * std::min(z, right)) ||
          (std::isfinite(z) && std::isfinite(down) && std::abs(z - down) > 0.1f * std::min(z, down));
      if (!jump) continue;
      sum += distance_to_colour_edge.at<float>(v, u);
      ++count;
    }
  }
  return count ? sum / count : 1e9;
}

PinholeCamera<double> camera_from_json(const nlohmann::json& j) {
  Distortion<double> d;
  d.coefficients = {j["k1"], j["k2"], j["p1"], j["p2"], j["k3"], 0, 0, 0};
  return PinholeCamera<double>(Intrinsics<double>{j["fx"], j["fy"], j["cx"], j["cy"], 0.0, 640, 480}, d);
}
}  // namespace

TEST(RegisterDepthRealData, NyuPairDepthEdgesLandOnColourEdges) {
  RIGSENSE_REQUIRE_DATA(folder, "rgbd/open3d_testdata/RGBD/other_formats");
  RIGSENSE_REQUIRE_DATA(intrinsics_file, "rgbd/intrinsics.json");
  const nlohmann::json all = nlohmann::json::parse(std::ifstream(intrinsics_file));
  const nlohmann::json& nyu = all["open3d_testdata/RGBD/other_formats/NYU_*"];
  // The byte-order trap (README): little-endian despite the PGM header.
  const cv::Mat raw = read_pgm16((folder / "NYU_depth.pgm").string(), /*little_endian=*/true);
  const cv::Mat depth_m = kinect_v1_disparity_to_metres(raw);
  const cv::Mat colour = cv::imread((folder / "NYU_color.ppm").string());
  ASSERT_FALSE(colour.empty());

  cv::Mat grey, edges, distance;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  cv::GaussianBlur(grey, grey, cv::Size(5, 5), 1.5);
  cv::Canny(grey, edges, 40, 100);
  cv::distanceTransform(edges == 0, distance, cv::DIST_L2, 3);

  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = nyu["depth_to_rgb"]["R"][r][c];
    t(r) = nyu["depth_to_rgb"]["t_m"][r];
  }
  const auto as_named = RigidTransform<double>::from_approximate_rotation(R, t);
  // Measured here: the toolbox's (R, t) maps colour to depth, so colour_from_depth is its
  // inverse (mean edge distance 1.7 px; 5.0 px as named; 4.1 px unregistered).
  const auto colour_from_depth = as_named.inverse();
  RegistrationOptions options;
  const auto registered =
      register_depth(depth_m, camera_from_json(nyu["depth"]), camera_from_json(nyu["rgb"]), colour_from_depth,
                     cv::Size(640, 480), options);
  const auto wrong_direction =
      register_depth(depth_m, camera_from_json(nyu["depth"]), camera_from_json(nyu["rgb"]), as_named,
                     cv::Size(640, 480), options);
  const double raw_distance = mean_edge_distance(depth_m, distance);
  const double registered_distance = mean_edge_distance(registered, distance);
  const double wrong_distance = mean_edge_distance(wrong_direction, distance);
  std::printf(
      "NYU depth-edge to colour-edge distance: raw %.2f px, registered %.2f px, inverse direction %.2f px\n",
      raw_distance, registered_distance, wrong_distance);
  EXPECT_LT(registered_distance, 0.6 * raw_distance);
  EXPECT_LT(registered_distance, 0.6 * wrong_distance);
}
