// Table detection on drawn images (known blobs), Otsu against OpenCV's, the plane fit against a
// planted plane with outliers, slots and pick-up events.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "rigsense/tracking/table_geometry.hpp"
#include "rigsense/tracking/table_objects.hpp"

namespace rigsense::tracking {
namespace {

/// Dark floor, a white table trapezoid, two toys (a red disc, a blue square) and an arm reaching
/// in from the bottom.
cv::Mat drawn_scene(bool with_arm, double gain = 1.0) {
  cv::Mat image(240, 320, CV_8UC3, cv::Scalar(60, 65, 70));
  const std::vector<cv::Point> table{{40, 50}, {280, 50}, {310, 220}, {10, 220}};
  cv::fillConvexPoly(image, table, cv::Scalar(235, 235, 235));
  cv::circle(image, {100, 120}, 14, cv::Scalar(40, 40, 200), -1);
  cv::rectangle(image, cv::Rect(200, 100, 26, 22), cv::Scalar(190, 70, 30), -1);
  if (with_arm) cv::line(image, {160, 239}, {150, 160}, cv::Scalar(95, 120, 170), 16);
  image.convertTo(image, -1, gain);
  cv::Mat noise(image.size(), CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(3));
  cv::add(image, noise, image);
  return image;
}

TEST(TableObjects, FindsTheDrawnToysAndTheArm) {
  for (const double gain : {1.0, 0.75}) {
    const cv::Mat image = drawn_scene(true, gain);
    const TableRegion table = detect_table(image);
    ASSERT_TRUE(table.success);
    const TableObjects found = detect_objects(image, table);
    ASSERT_TRUE(found.success);
    ASSERT_EQ(found.objects.size(), 2u) << "gain " << gain;
    std::vector<Eigen::Vector2d> centres{found.objects[0].centre_px, found.objects[1].centre_px};
    std::sort(centres.begin(), centres.end(), [](auto& a, auto& b) { return a.x() < b.x(); });
    EXPECT_LT((centres[0] - Eigen::Vector2d(100, 120)).norm(), 1.0);
    EXPECT_LT((centres[1] - Eigen::Vector2d(212.5, 110.5)).norm(), 1.0);
    EXPECT_NEAR(found.objects[0].area_px + found.objects[1].area_px, M_PI * 14 * 14 + 26 * 22, 80);
    ASSERT_EQ(found.edge_blobs.size(), 1u) << "the arm touches the table outline";
  }
}

TEST(TableObjects, BareTableAndNoTableAndEmptyFrame) {
  cv::Mat bare(240, 320, CV_8UC3, cv::Scalar(60, 65, 70));
  cv::fillConvexPoly(bare, std::vector<cv::Point>{{40, 50}, {280, 50}, {310, 220}, {10, 220}},
                     cv::Scalar(235, 235, 235));
  const TableRegion table = detect_table(bare);
  ASSERT_TRUE(table.success);
  EXPECT_TRUE(detect_objects(bare, table).objects.empty());

  const cv::Mat dark(240, 320, CV_8UC3, cv::Scalar(50, 50, 50));
  EXPECT_FALSE(detect_table(dark).success);
  EXPECT_FALSE(detect_objects(dark, detect_table(dark)).success);
  EXPECT_FALSE(detect_table(cv::Mat()).success);
  TableObjectDetector detector;
  EXPECT_FALSE(detector.detect(cv::Mat()).success);
  EXPECT_THROW(detect_table(cv::Mat(10, 10, CV_8UC1)), InvalidArgument);
}

TEST(TableObjects, OtsuEqualsOpenCVsOnAWholeImage) {
  cv::Mat grey(100, 100, CV_8U);
  cv::randu(grey, 0, 255);
  cv::GaussianBlur(grey, grey, {0, 0}, 3);
  std::array<double, 256> hist{};
  for (int v = 0; v < grey.rows; ++v)
    for (int u = 0; u < grey.cols; ++u) hist[grey.at<uchar>(v, u)] += 1;
  cv::Mat out;
  EXPECT_EQ(detail::otsu_from_histogram(hist),
            cv::threshold(grey, out, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU));
}

TEST(TablePlane, RecoversAPlantedPlaneDespiteOutliers) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.002);
  std::uniform_real_distribution<double> in_plane(-0.5, 0.5), wild(0.5, 1.5);
  const Eigen::Vector3d n = Eigen::Vector3d(0, -0.5, -0.8).normalized();
  const double d = 0.9;
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  Points3 points(600, 3);
  for (int i = 0; i < 600; ++i) {
    Eigen::Vector3d x = -d * n + in_plane(rng) * e1 + in_plane(rng) * e2 + noise(rng) * n;
    if (i % 4 == 0) x = Eigen::Vector3d(in_plane(rng), in_plane(rng), wild(rng));  // 25 % outliers
    points.row(i) = x.transpose();
  }
  points.row(1).setConstant(std::nan(""));
  const TablePlane plane = fit_table_plane(points);
  ASSERT_TRUE(plane.success);
  EXPECT_GT(plane.normal.dot(n), 0.9999);
  EXPECT_NEAR(plane.offset, d, 0.002);
  EXPECT_NEAR(plane.height_of(-d * n + 0.07 * n), 0.07, 0.003);
  EXPECT_FALSE(fit_table_plane(Points3(2, 3)).success);
}

TEST(TableGeometry, SlotsAndPickups) {
  TableObject left, right, far_right;
  left.id = 1, left.centre_px = {50, 100}, left.position_in_cam = {-0.2, 0.1, 0.9};
  right.id = 2, right.centre_px = {200, 100}, right.position_in_cam = {0.1, 0.1, 0.9};
  far_right.id = 3, far_right.centre_px = {300, 100}, far_right.position_in_cam = {0.3, 0.1, 0.9};
  const auto slots = object_slots({far_right, left, right}, 160);
  EXPECT_EQ(slots[3], 1.0);
  EXPECT_EQ(slots[0], -0.2);
  EXPECT_EQ(slots[7], 1.0);
  EXPECT_EQ(slots[4], 0.1) << "the right slot holds the object nearest the centre line";
  EXPECT_EQ(object_slots({}, 160)[3], 0.0);

  PickupDetector pickups;
  TableObject toy = left, other = right;
  toy.height_m = other.height_m = 0.05;
  for (int k = 0; k < 6; ++k) EXPECT_TRUE(pickups.update({toy, other}).empty());
  toy.occluded = true;  // a hand comes over both
  other.occluded = true;
  EXPECT_TRUE(pickups.update({toy, other}).empty());
  other.occluded = false;  // the hand leaves `other`; `toy` goes with the hand
  EXPECT_TRUE(pickups.update({other}).size() == 1);
  other.height_m = 0.15;  // lifted in view
  const auto events = pickups.update({other});
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].id, 2);
  EXPECT_EQ(events[0].reason, PickupReason::lifted);
  EXPECT_TRUE(pickups.update({other}).empty()) << "once per track";
}

}  // namespace
}  // namespace rigsense::tracking
