#include <gtest/gtest.h>

#include <Eigen/Core>  // before opencv2/core/eigen.hpp, which needs it
#include <opencv2/calib3d.hpp>
#include <random>

#include "rigsense/geometry/camera.hpp"

using namespace rigsense::geometry;

namespace {
// The NYU Depth v2 colour camera (../shared/data/rgbd/intrinsics.json): strong radial distortion.
PinholeCamera<double> nyu_colour_camera() {
  Intrinsics<double> K{518.857901, 519.469611, 325.582449, 253.736166, 0.0, 640, 480};
  Distortion<double> d;
  d.coefficients = {0.207966, -0.586138, 0.000722, 0.001048, 0.498570, 0, 0, 0};
  return PinholeCamera<double>(K, d);
}

std::vector<cv::Point3d> random_points_in_view(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> xy(-0.5, 0.5), z(1.0, 4.0);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < n; ++i) {
    const double depth = z(rng);
    points.emplace_back(xy(rng) * depth, xy(rng) * depth * 0.75, depth);
  }
  return points;
}
}  // namespace

TEST(PinholeCamera, ProjectMatchesOpenCvProjectPoints) {
  const auto camera = nyu_colour_camera();
  std::mt19937 rng(1);
  const auto points = random_points_in_view(rng, 200);
  std::vector<cv::Point2d> expected;
  const cv::Matx33d K(camera.intrinsics().fx, 0, camera.intrinsics().cx, 0, camera.intrinsics().fy,
                      camera.intrinsics().cy, 0, 0, 1);
  std::vector<double> dist(camera.distortion().coefficients.begin(), camera.distortion().coefficients.end());
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, expected);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d pixel = camera.project({points[i].x, points[i].y, points[i].z});
    EXPECT_NEAR(pixel.x(), expected[i].x, 1e-9);
    EXPECT_NEAR(pixel.y(), expected[i].y, 1e-9);
  }
}

TEST(PinholeCamera, UnprojectInvertsProjectAndMatchesUndistortPoints) {
  const auto camera = nyu_colour_camera();
  std::mt19937 rng(2);
  const auto points = random_points_in_view(rng, 200);
  std::vector<cv::Point2d> pixels;
  for (const auto& p : points) {
    const Eigen::Vector2d pixel = camera.project({p.x, p.y, p.z});
    pixels.emplace_back(pixel.x(), pixel.y());
  }
  const cv::Matx33d K(camera.intrinsics().fx, 0, camera.intrinsics().cx, 0, camera.intrinsics().fy,
                      camera.intrinsics().cy, 0, 0, 1);
  std::vector<double> dist(camera.distortion().coefficients.begin(), camera.distortion().coefficients.end());
  std::vector<cv::Point2d> opencv_normalised;
  cv::undistortPoints(pixels, opencv_normalised, K, dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d x = camera.unproject(Eigen::Vector2d(pixels[i].x, pixels[i].y), points[i].z);
    EXPECT_NEAR((x - Eigen::Vector3d(points[i].x, points[i].y, points[i].z)).norm(), 0.0, 1e-8);
    const Eigen::Vector2d xy = camera.normalised_from_pixel({pixels[i].x, pixels[i].y});
    EXPECT_NEAR(xy.x(), opencv_normalised[i].x, 1e-6);
    EXPECT_NEAR(xy.y(), opencv_normalised[i].y, 1e-6);
  }
}

TEST(PinholeCamera, Eq52WithoutDistortion) {
  // x / (u - u0) = y / (v - v0) = z / f
  const PinholeCamera<double> camera(Intrinsics<double>{525.0, 525.0, 319.5, 239.5, 0.0, 640, 480});
  const Eigen::Vector3d x = camera.unproject(Eigen::Vector2d(400.0, 100.0), 2.0);
  EXPECT_DOUBLE_EQ(x.x(), (400.0 - 319.5) * 2.0 / 525.0);
  EXPECT_DOUBLE_EQ(x.y(), (100.0 - 239.5) * 2.0 / 525.0);
  EXPECT_DOUBLE_EQ(x.z(), 2.0);
}

TEST(PinholeCamera, SkewIsHonouredBothWays) {
  const PinholeCamera<double> camera(Intrinsics<double>{500.0, 480.0, 320.0, 240.0, 3.0, 640, 480});
  const Eigen::Vector3d x(0.2, -0.1, 1.5);
  const Eigen::Vector2d pixel = camera.project(x);
  EXPECT_NEAR(pixel.x(), 500.0 * 0.2 / 1.5 + 3.0 * -0.1 / 1.5 + 320.0, 1e-12);
  EXPECT_LT((camera.unproject(pixel, 1.5) - x).norm(), 1e-12);
}

TEST(PinholeCamera, BehindTheCameraProjectsToNan) {
  const PinholeCamera<double> camera(Intrinsics<double>{500.0, 500.0, 320.0, 240.0, 0.0, 640, 480});
  EXPECT_TRUE(camera.project({0.0, 0.0, -1.0}).hasNaN());
  EXPECT_TRUE(camera.project({0.1, 0.0, 0.0}).hasNaN());
}

TEST(Intrinsics, BadValuesNameTheField) {
  try {
    PinholeCamera<double>(Intrinsics<double>{NAN, 500.0, 320.0, 240.0, 0.0, 640, 480});
    FAIL() << "NaN fx accepted";
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("fx"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PinholeCamera<double>(Intrinsics<double>{-1.0, 500.0, 320.0, 240.0}),
               rigsense::InvalidArgument);
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(2, 0) = 1;
  EXPECT_THROW(Intrinsics<double>::from_matrix(K), rigsense::InvalidArgument);
  Distortion<double> d;
  d.coefficients[0] = INFINITY;
  EXPECT_THROW(PinholeCamera<double>(Intrinsics<double>{500.0, 500.0, 320.0, 240.0}, d),
               rigsense::InvalidArgument);
}

TEST(PinholeCamera, FloatInstantiationCompilesAndAgrees) {
  const auto camera_d = nyu_colour_camera();
  const auto camera_f = camera_d.cast<float>();
  const Eigen::Vector2f pixel = camera_f.project(Eigen::Vector3f(0.3f, 0.2f, 2.0f));
  const Eigen::Vector2d expected = camera_d.project(Eigen::Vector3d(0.3, 0.2, 2.0));
  EXPECT_NEAR(pixel.x(), expected.x(), 1e-3);
  EXPECT_NEAR(pixel.y(), expected.y(), 1e-3);
}
