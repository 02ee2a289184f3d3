// Timm and Barth's gradient means: the objective's optimum at a dark disc's centre (closed form:
// every gradient of a disc points away from its centre), synthetic eyes, bad input.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "rigsense/face/detail/eye_synthetic.hpp"
#include "rigsense/face/eye_region.hpp"
#include "rigsense/face/timm_barth.hpp"

namespace rigsense::face {
namespace {

TEST(TimmBarth, DarkDiscCentreAtNativeScale) {
  cv::Mat gray(70, 90, CV_8U, cv::Scalar(210));
  cv::circle(gray, {47, 33}, 9, cv::Scalar(50), cv::FILLED, cv::LINE_AA);
  TimmBarthOptions options;
  options.scaled_width_px = 0;
  const EyeCentreResult found = timm_barth_centre(gray, {30, 20, 34, 26}, options);
  ASSERT_TRUE(found.success);
  EXPECT_LT(cv::norm(found.centre_px - cv::Point2d(47, 33)), 0.75);
  EXPECT_GT(found.confidence, 0.5);
}

TEST(TimmBarth, FindsSyntheticIrisCentres) {
  int trial = 0;
  for (double dx : {-8.0, 0.0, 6.0}) {
    detail::SyntheticEye eye;
    eye.iris_centre_px = eye.opening_centre_px + cv::Point2d(dx, -1.5);
    eye.seed = ++trial;
    const cv::Rect region =
        eye_region_from_corners(eye.outer_corner_px(), eye.inner_corner_px(), {0.7, 0.45, 0.0});
    const EyeCentreResult found = timm_barth_centre(eye.render(), region);
    ASSERT_TRUE(found.success);
    EXPECT_LT(cv::norm(found.centre_px - eye.iris_centre_px), 2.0) << dx;
  }
}

TEST(TimmBarth, BadInputNeverNaN) {
  const cv::Mat uniform(60, 60, CV_8U, cv::Scalar(120));
  const EyeCentreResult flat = timm_barth_centre(uniform, {10, 10, 30, 20});
  EXPECT_FALSE(flat.success);
  for (const cv::Rect& region : {cv::Rect(-10, -5, 30, 20), cv::Rect(200, 0, 10, 10), cv::Rect(5, 5, 1, 1)}) {
    const EyeCentreResult found = timm_barth_centre(uniform, region);
    EXPECT_TRUE(std::isfinite(found.centre_px.x) && std::isfinite(found.centre_px.y));
  }
  TimmBarthOptions bad;
  bad.scaled_width_px = 3;
  EXPECT_THROW(bad.check(), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
