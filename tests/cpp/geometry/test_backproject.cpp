#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/rgbd.hpp>
#include <random>
#include <unordered_set>

#include "data_path.hpp"
#include "rigsense/geometry/backproject.hpp"
#include "rigsense/geometry/trajectory_io.hpp"

using namespace rigsense::geometry;

namespace {
const Intrinsics<double> kPrimesense{525.0, 525.0, 319.5, 239.5, 0.0, 640, 480};

cv::Mat random_depth_mm(std::mt19937& rng, int rows, int cols, double invalid_share) {
  cv::Mat depth(rows, cols, CV_16UC1);
  std::uniform_int_distribution<int> mm(300, 9000);
  std::bernoulli_distribution invalid(invalid_share);
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u) depth.at<uint16_t>(v, u) = invalid(rng) ? 0 : uint16_t(mm(rng));
  return depth;
}

bool is_nan_point(const cv::Vec3f& p) { return std::isnan(p[0]) && std::isnan(p[1]) && std::isnan(p[2]); }

// Occupied 5 cm voxels of a cloud moved to the world.
std::unordered_set<int64_t> world_voxels(const cv::Mat& cloud, const RigidTransform<double>& world_from_cam,
                                         double voxel_m = 0.05) {
  std::unordered_set<int64_t> voxels;
  const Eigen::Matrix3f R = world_from_cam.rotation().cast<float>();
  const Eigen::Vector3f t = world_from_cam.translation().cast<float>();
  for (int v = 0; v < cloud.rows; v += 2) {
    for (int u = 0; u < cloud.cols; u += 2) {
      const cv::Vec3f p = cloud.at<cv::Vec3f>(v, u);
      if (std::isnan(p[2])) continue;
      const Eigen::Vector3f w = R * Eigen::Vector3f(p[0], p[1], p[2]) + t;
      const int64_t x = int64_t(std::floor(w.x() / voxel_m)) + (1 << 20),
                    y = int64_t(std::floor(w.y() / voxel_m)) + (1 << 20),
                    z = int64_t(std::floor(w.z() / voxel_m)) + (1 << 20);
      voxels.insert((x << 42) | (y << 21) | z);
    }
  }
  return voxels;
}

// Share of the smaller set's voxels that the other set also occupies.
double overlap(const std::unordered_set<int64_t>& a, const std::unordered_set<int64_t>& b) {
  const auto& small = a.size() < b.size() ? a : b;
  const auto& large = a.size() < b.size() ? b : a;
  size_t common = 0;
  for (int64_t v : small) common += large.count(v);
  return small.empty() ? 0.0 : double(common) / double(small.size());
}
}  // namespace

TEST(Backproject, EqualsTheClosedFormEq52) {
  std::mt19937 rng(42);
  const cv::Mat depth = random_depth_mm(rng, 480, 640, 0.2);
  const cv::Mat cloud = backproject(depth, kPrimesense, DepthEncoding{1000.0});
  ASSERT_EQ(cloud.type(), CV_32FC3);
  for (int v = 0; v < depth.rows; v += 7) {
    for (int u = 0; u < depth.cols; u += 5) {
      const cv::Vec3f p = cloud.at<cv::Vec3f>(v, u);
      const uint16_t raw = depth.at<uint16_t>(v, u);
      if (raw == 0) {
        EXPECT_TRUE(is_nan_point(p));
        continue;
      }
      const double z = raw / 1000.0;
      EXPECT_NEAR(p[0], (u - 319.5) * z / 525.0, 1e-6);
      EXPECT_NEAR(p[1], (v - 239.5) * z / 525.0, 1e-6);
      EXPECT_NEAR(p[2], z, 1e-6);
    }
  }
}

TEST(Backproject, MatchesOpenCvDepthTo3d) {
  std::mt19937 rng(43);
  const cv::Mat depth = random_depth_mm(rng, 480, 640, 0.1);
  const cv::Mat cloud = backproject(depth, kPrimesense, DepthEncoding{1000.0});
  cv::Mat expected;
  const cv::Matx33f K(525.f, 0.f, 319.5f, 0.f, 525.f, 239.5f, 0.f, 0.f, 1.f);
  cv::rgbd::depthTo3d(depth, K, expected);  // uint16 is read as millimetres
  ASSERT_EQ(expected.size(), cloud.size());
  int compared = 0;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const cv::Vec3f a = cloud.at<cv::Vec3f>(v, u), b = expected.at<cv::Vec3f>(v, u);
      if (depth.at<uint16_t>(v, u) == 0) {
        EXPECT_TRUE(is_nan_point(a));
        EXPECT_TRUE(std::isnan(b[2]));
        continue;
      }
      ASSERT_LT(cv::norm(a - b), 1e-5) << "at (" << u << ", " << v << ")";
      ++compared;
    }
  }
  EXPECT_GT(compared, 250000);
}

TEST(Backproject, FloatMetresRangesRegionsAndPixels) {
  cv::Mat depth(4, 6, CV_32FC1, cv::Scalar(2.0f));
  depth.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  depth.at<float>(0, 1) = 0.0f;
  depth.at<float>(0, 2) = 12.0f;  // beyond max_depth_m
  depth.at<float>(0, 3) = 0.2f;   // below min_depth_m
  const Intrinsics<double> K{100.0, 100.0, 2.5, 1.5, 0.0, 6, 4};
  const DepthBackprojector backprojector(PinholeCamera<double>(K), DepthEncoding{1000.0, 0.3, 10.0});
  const cv::Mat cloud = backprojector.backproject(depth);
  for (int u = 0; u < 4; ++u) EXPECT_TRUE(is_nan_point(cloud.at<cv::Vec3f>(0, u))) << u;
  EXPECT_FLOAT_EQ(cloud.at<cv::Vec3f>(3, 5)[0], float((5 - 2.5) * 2.0 / 100.0));

  cv::Mat region;
  backprojector.backproject_region(depth, cv::Rect(2, 1, 3, 2), region);
  ASSERT_EQ(region.size(), cv::Size(3, 2));
  EXPECT_EQ(cv::norm(region.at<cv::Vec3f>(1, 2) - cloud.at<cv::Vec3f>(2, 4)), 0.0);

  Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> pixels(2, 2);
  pixels << 5, 3, 1, 0;
  const auto points = backprojector.backproject_pixels(depth, pixels);
  EXPECT_FLOAT_EQ(points(0, 0), cloud.at<cv::Vec3f>(3, 5)[0]);
  EXPECT_TRUE(std::isnan(points(1, 2)));
  pixels << 6, 0, 0, 0;
  EXPECT_THROW(backprojector.backproject_pixels(depth, pixels), rigsense::InvalidArgument);
  EXPECT_THROW(backprojector.backproject_region(depth, cv::Rect(4, 0, 3, 1), region),
               rigsense::InvalidArgument);
}

TEST(Backproject, UndistortedRaysWithDistortion) {
  Distortion<double> d;
  d.coefficients = {-0.099897, 0.390653, 0.001929, -0.001942, -0.510317, 0, 0, 0};  // NYU depth camera
  const PinholeCamera<double> camera(Intrinsics<double>{582.62, 582.69, 313.04, 238.44, 0.0, 640, 480}, d);
  const DepthBackprojector backprojector(camera);
  cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(1500));
  const cv::Mat cloud = backprojector.backproject(depth);
  for (const auto& [u, v] : {std::pair{0, 0}, std::pair{639, 479}, std::pair{320, 240}}) {
    const cv::Vec3f p = cloud.at<cv::Vec3f>(v, u);
    const Eigen::Vector2d reprojected = camera.project(Eigen::Vector3d(p[0], p[1], p[2]));
    EXPECT_NEAR(reprojected.x(), u, 1e-3);
    EXPECT_NEAR(reprojected.y(), v, 1e-3);
  }
}

TEST(Backproject, BadInputNamesTheArgument) {
  auto message_of = [](auto&& call) -> std::string {
    try {
      call();
    } catch (const rigsense::InvalidArgument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message_of([] { backproject(cv::Mat(), kPrimesense); }).find("depth: is empty"),
            std::string::npos);
  EXPECT_NE(message_of([] { backproject(cv::Mat(480, 640, CV_8UC1), kPrimesense); }).find("depth"),
            std::string::npos);
  EXPECT_NE(message_of([] { backproject(cv::Mat(480, 640, CV_16UC3), kPrimesense); }).find("one channel"),
            std::string::npos);
  EXPECT_NE(message_of([] {
              backproject(cv::Mat(480, 640, CV_16UC1), kPrimesense, DepthEncoding{0.0});
            }).find("depth_scale"),
            std::string::npos);
  EXPECT_NE(message_of([] {
              backproject(cv::Mat(480, 640, CV_16UC1), Intrinsics<double>{NAN, 1, 1, 1});
            }).find("fx"),
            std::string::npos);
  EXPECT_NE(message_of([] { backproject(cv::Mat(10, 10, CV_16UC1), kPrimesense); }).find("640x480"),
            std::string::npos);
}

// Real frames: back-projected and moved to the world by the given camera-to-world poses, views
// of the same room overlap; with the poses inverted they do not (../shared/data/rgbd/README.txt:
// 13-45 % for adjacent slambook2 frames, 77 % for Open3D frames 0 and 4, ~1 % and 13 % inverted).
// Our measure (5 cm voxels, share of the smaller set, every 2nd pixel) reads 12-42 % and 91 %
// given, 0.3-2.4 % and 28 % inverted; the thresholds leave margin under the given values.
TEST(BackprojectRealData, Slambook2AdjacentFramesOverlapUnderTheGivenPoses) {
  RIGSENSE_REQUIRE_DATA(folder, "rgbd/slambook2/ch5_rgbd");
  const auto world_from_cam = read_tum_trajectory((folder / "pose.txt").string());
  ASSERT_EQ(world_from_cam.size(), 5u);
  const Intrinsics<double> K{518.0, 519.0, 325.5, 253.5, 0.0, 640, 480};
  const DepthBackprojector backprojector{PinholeCamera<double>(K), DepthEncoding{1000.0}};
  std::vector<cv::Mat> clouds;
  for (int i = 1; i <= 5; ++i) {
    const cv::Mat depth =
        cv::imread((folder / "depth" / (std::to_string(i) + ".pgm")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(depth.type(), CV_16UC1);
    clouds.push_back(backprojector.backproject(depth));
  }
  for (int i = 0; i + 1 < 5; ++i) {
    const double given = overlap(world_voxels(clouds[i], world_from_cam[i]),
                                 world_voxels(clouds[i + 1], world_from_cam[i + 1]));
    const double inverted = overlap(world_voxels(clouds[i], world_from_cam[i].inverse()),
                                    world_voxels(clouds[i + 1], world_from_cam[i + 1].inverse()));
    std::printf("slambook2 frames %d-%d overlap: given %.3f, inverted %.3f\n", i + 1, i + 2, given, inverted);
    EXPECT_GE(given, 0.10) << "frames " << i + 1 << "-" << i + 2;
    EXPECT_LE(inverted, 0.5 * given) << "frames " << i + 1 << "-" << i + 2 << ": inverted poses overlap "
                                     << inverted;
  }
}

TEST(BackprojectRealData, Open3dFrames0And4OverlapUnderTheGivenPoses) {
  RIGSENSE_REQUIRE_DATA(folder, "rgbd/open3d_testdata/RGBD");
  const auto world_from_cam = read_redwood_trajectory((folder / "trajectory.log").string());
  ASSERT_GE(world_from_cam.size(), 5u);
  const DepthBackprojector backprojector{PinholeCamera<double>(kPrimesense), DepthEncoding{1000.0}};
  const cv::Mat cloud0 =
      backprojector.backproject(cv::imread((folder / "depth/00000.png").string(), cv::IMREAD_UNCHANGED));
  const cv::Mat cloud4 =
      backprojector.backproject(cv::imread((folder / "depth/00004.png").string(), cv::IMREAD_UNCHANGED));
  // README sanity value: 00000.png at (320, 240) = 2195 -> z = 2.195 m, x = y = +0.00209 m.
  EXPECT_NEAR(cloud0.at<cv::Vec3f>(240, 320)[2], 2.195f, 1e-6);
  EXPECT_NEAR(cloud0.at<cv::Vec3f>(240, 320)[0], 0.00209f, 1e-5);
  const double given =
      overlap(world_voxels(cloud0, world_from_cam[0]), world_voxels(cloud4, world_from_cam[4]));
  const double inverted = overlap(world_voxels(cloud0, world_from_cam[0].inverse()),
                                  world_voxels(cloud4, world_from_cam[4].inverse()));
  EXPECT_GE(given, 0.6);
  EXPECT_LE(inverted, 0.5 * given) << "given " << given << " inverted " << inverted;
  std::printf("open3d 0-4 overlap: given %.3f, inverted %.3f\n", given, inverted);
}

TEST(TrajectoryIo, MalformedFilesNameTheLine) {
  const auto path = std::filesystem::temp_directory_path() / "rigsense_bad_pose.txt";
  {
    std::ofstream out(path);
    out << "0 0 0 0 0 0 1\n1 2 3\n";
  }
  try {
    read_tum_trajectory(path.string());
    FAIL() << "accepted a short line";
  } catch (const rigsense::FileError& e) {
    EXPECT_NE(std::string(e.what()).find(":2:"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}
