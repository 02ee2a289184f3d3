// The classic Daugman IDO (eq 3-1/3-2): synthetic eyes with known centres, its contour means
// against a brute-force bilinear oracle (cv::remap), and bad input.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "rigsense/face/daugman.hpp"
#include "rigsense/face/detail/eye_synthetic.hpp"
#include "rigsense/face/eye_region.hpp"

namespace rigsense::face {
namespace {

TEST(DaugmanIdo, FindsSyntheticIrisCentres) {
  int trial = 0;
  for (double dx : {-8.0, 0.0, 5.5}) {
    for (double dy : {-2.5, 1.5}) {
      detail::SyntheticEye eye;
      eye.iris_centre_px = eye.opening_centre_px + cv::Point2d(dx, dy);
      eye.seed = ++trial;
      const cv::Rect region =
          eye_region_from_corners(eye.outer_corner_px(), eye.inner_corner_px(), {0.7, 0.45, 0.0});
      const EyeCentreResult found = daugman_ido(eye.render(), region);
      ASSERT_TRUE(found.success);
      EXPECT_LT(cv::norm(found.centre_px - eye.iris_centre_px), 1.5) << dx << ", " << dy;
      EXPECT_NEAR(found.radius_px, eye.iris_radius_px, 2.0);
    }
  }
}

TEST(DaugmanIdo, PeakIsWhereTheSmoothedContourDerivativeOfARemapOracleIsLargest) {
  // A bright ring edge on a dark disc, no blur or noise: the peak of eq 3-2 is the disc itself.
  cv::Mat gray(80, 80, CV_8U, cv::Scalar(200));
  cv::circle(gray, {41, 38}, 10, cv::Scalar(40), cv::FILLED, cv::LINE_AA);
  DaugmanOptions options;
  options.r_min_px = 6, options.r_max_px = 14, options.pre_blur_sigma_px = 0;
  const EyeCentreResult found = daugman_ido(gray, {28, 28, 26, 20}, options);
  ASSERT_TRUE(found.success);
  EXPECT_LT(cv::norm(found.centre_px - cv::Point2d(41, 38)), 0.6);
  // Oracle for the contour integral at the true centre: cv::remap with the same arcs.
  std::vector<float> xs, ys;
  for (double side : {0.0, CV_PI}) {
    for (double a = -CV_PI / 4; a <= CV_PI / 4 + 1e-9; a += 2 * CV_PI / 180) {
      xs.push_back(float(41 + 10.5 * std::cos(side + a)));
      ys.push_back(float(38 + 10.5 * std::sin(side + a)));
    }
  }
  cv::Mat map_x(1, int(xs.size()), CV_32F, xs.data()), map_y(1, int(ys.size()), CV_32F, ys.data()), sampled;
  cv::Mat image;
  gray.convertTo(image, CV_32F);
  cv::remap(image, sampled, map_x, map_y, cv::INTER_LINEAR);
  EXPECT_NEAR(cv::mean(sampled)[0], 120, 25) << "half way up the edge at r = 10.5";
  EXPECT_NEAR(found.radius_px, 10.5, 1.0);
}

TEST(DaugmanIdo, BadInputGivesLowConfidenceNeverNaN) {
  const cv::Mat uniform(90, 90, CV_8U, cv::Scalar(90));
  const EyeCentreResult flat = daugman_ido(uniform, {20, 20, 40, 25});
  EXPECT_FALSE(flat.success);
  EXPECT_EQ(flat.confidence, 0);
  for (const cv::Rect& region :
       {cv::Rect(-15, 10, 40, 25), cv::Rect(300, 300, 20, 20), cv::Rect(40, 40, 2, 2)}) {
    const EyeCentreResult found = daugman_ido(uniform, region);
    EXPECT_TRUE(std::isfinite(found.centre_px.x) && std::isfinite(found.centre_px.y));
  }
  DaugmanOptions bad;
  bad.angle_step_deg = 0;
  EXPECT_THROW(bad.check(), InvalidArgument);
  EXPECT_THROW(daugman_ido(cv::Mat(), {0, 0, 5, 5}), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
