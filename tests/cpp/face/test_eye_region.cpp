// Eye regions from corners and from a face box: closed-form geometry and argument checks.
#include <gtest/gtest.h>

#include "rigsense/face/eye_region.hpp"

namespace rigsense::face {
namespace {

TEST(EyeRegion, FromLevelCornersIsCentredAboveTheMidpoint) {
  const cv::Rect r = eye_region_from_corners({100, 200}, {150, 200});
  // L = 50: width 35, height 22.5, centre 4 px above (125, 200).
  EXPECT_NEAR(r.x + 0.5 * r.width, 125, 1.0);
  EXPECT_NEAR(r.y + 0.5 * r.height, 196, 1.0);
  EXPECT_NEAR(r.width, 35, 1);
  EXPECT_NEAR(r.height, 22.5, 1);
  // The corner order does not matter.
  EXPECT_EQ(r, eye_region_from_corners({150, 200}, {100, 200}));
}

TEST(EyeRegion, TiltedCornersShiftAlongTheirNormal) {
  // The corner line at 30 deg: the up shift runs along its upward normal.
  const double L = 60, angle = CV_PI / 6;
  const cv::Point2d a(200, 100), b = a + L * cv::Point2d(std::cos(angle), std::sin(angle));
  const cv::Rect r = eye_region_from_corners(a, b, {0.7, 0.45, 0.1});
  const cv::Point2d expected = 0.5 * (a + b) + 0.1 * L * cv::Point2d(std::sin(angle), -std::cos(angle));
  EXPECT_NEAR(r.x + 0.5 * r.width, expected.x, 1.0);
  EXPECT_NEAR(r.y + 0.5 * r.height, expected.y, 1.0);
}

TEST(EyeRegion, FromFaceBoxGivesTwoRegionsLeftThenRight) {
  const auto [left, right] = eye_regions_from_face_box({50, 40, 200, 200});
  EXPECT_LT(left.x, right.x);
  EXPECT_EQ(left.y, right.y);
  EXPECT_EQ(left.size(), right.size());
  EXPECT_TRUE(cv::Rect(50, 40, 200, 200).contains(left.tl()));
}

TEST(EyeRegion, FromAContourUsesItsFarthestPointsAsCorners) {
  // FG-NET's order: outer corner, upper lid, inner corner, lower lid.
  const std::vector<cv::Point2d> contour{{100, 200}, {124, 190}, {150, 200}, {126, 207}};
  EXPECT_EQ(eye_region_from_contour(contour), eye_region_from_corners({100, 200}, {150, 200}));
  EXPECT_NEAR(eye_height_from_contour(contour), 17, 1e-9);
  EXPECT_THROW(eye_region_from_contour({{1, 1}}), InvalidArgument);
}

TEST(EyeRegion, RejectsBadArguments) {
  EXPECT_THROW(eye_region_from_corners({10, 10}, {10.5, 10}), InvalidArgument);
  EXPECT_THROW(eye_region_from_corners({NAN, 10}, {30, 10}), InvalidArgument);
  EXPECT_THROW(eye_regions_from_face_box({0, 0, 0, 10}), InvalidArgument);
  EyeRegionFromCornersOptions bad;
  bad.width_per_corner_distance = -1;
  EXPECT_THROW(bad.check(), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
