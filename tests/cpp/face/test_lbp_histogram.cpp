// Spatial LBP histograms against a direct count over lbp_codes(), and the distances against
// hand-computed values.
#include <gtest/gtest.h>

#include <random>

#include "rigsense/face/histogram_distance.hpp"
#include "rigsense/face/lbp_histogram.hpp"

namespace rigsense::face {
namespace {

cv::Mat random_u8(int rows, int cols, unsigned seed) {
  cv::Mat image(rows, cols, CV_8U);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

TEST(LbpHistogram, EqualsDirectCountsPerCellIncludingUnevenGrids) {
  const cv::Mat image = random_u8(50, 37, 11);  // 7 x 5 cells do not divide 50 x 37
  for (LbpMethod method : {LbpMethod::basic, LbpMethod::uniform, LbpMethod::rotation_invariant_uniform}) {
    LbpHistogramOptions options;
    options.lbp.method = method;
    options.grid_rows = 7;
    options.grid_cols = 5;
    options.normalisation = CellNormalisation::none;
    const cv::Mat histogram = lbp_histogram(image, options);
    const cv::Mat_<int32_t> codes = lbp_codes(image, options.lbp);
    const int bins = lbp_bin_count(options.lbp);
    ASSERT_EQ(histogram.cols, 7 * 5 * bins);
    std::vector<float> expected(size_t(histogram.cols), 0.0f);
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) {
        // Cell (a, b) spans rows [floor(a H / 7), floor((a + 1) H / 7)), likewise columns.
        int a = 0, b = 0;
        while (r >= (a + 1) * image.rows / 7) ++a;
        while (c >= (b + 1) * image.cols / 5) ++b;
        expected[size_t((a * 5 + b) * bins + codes(r, c))] += 1;
      }
    }
    for (int i = 0; i < histogram.cols; ++i) ASSERT_EQ(histogram.at<float>(0, i), expected[size_t(i)]) << i;
    EXPECT_EQ(cv::sum(histogram)[0], double(image.total()));
  }
}

TEST(LbpHistogram, L1CellsSumToOneAndWeightsScaleCells) {
  const cv::Mat image = random_u8(64, 64, 12);
  LbpHistogramOptions options;
  options.grid_rows = options.grid_cols = 2;
  options.cell_weights = {1, 2, 0, 4};
  const cv::Mat h = lbp_histogram(image, options);
  const int bins = 59;
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(cv::sum(h.colRange(j * bins, (j + 1) * bins))[0], options.cell_weights[j], 1e-5);
  }
  options.cell_weights.clear();
  options.normalisation = CellNormalisation::sqrt;
  const cv::Mat s = lbp_histogram(image, options);
  EXPECT_NEAR(cv::norm(s.colRange(0, bins)), 1.0, 1e-5);  // sqrt of an l1-normalised cell has unit l2 norm
}

TEST(LbpHistogram, BadInputThrows) {
  LbpHistogramOptions options;
  options.grid_rows = 9;
  EXPECT_THROW(lbp_histogram(random_u8(8, 30, 1), options), InvalidArgument);  // grid larger than the image
  options.grid_rows = 8;
  options.cell_weights = {1, 2};
  EXPECT_THROW(lbp_histogram(random_u8(30, 30, 1), options), InvalidArgument);
  EXPECT_THROW(lbp_histogram(cv::Mat(), LbpHistogramOptions{}), InvalidArgument);
  EXPECT_THROW(lbp_histogram(random_u8(1, 1, 1), LbpHistogramOptions{}), InvalidArgument);
  EXPECT_THROW(cell_normalisation_from_name("l7"), InvalidArgument);
}

TEST(HistogramDistance, ChiSquareAndIntersectionByHand) {
  const float a[4] = {1, 0, 2, 3}, b[4] = {0, 0, 2, 1};
  // (1-0)^2/1 + 0 + 0 + (3-1)^2/4 = 2
  EXPECT_DOUBLE_EQ(chi_square_distance(a, b, 4), 2.0);
  EXPECT_DOUBLE_EQ(chi_square_distance(a, a, 4), 0.0);
  EXPECT_DOUBLE_EQ(histogram_intersection(a, b, 4), 3.0);
  EXPECT_DOUBLE_EQ(histogram_intersection_distance(a, b, 4), 0.0);  // b fits inside a
  const float c[4] = {0, 6, 0, 0};
  EXPECT_DOUBLE_EQ(histogram_intersection_distance(a, c, 4), 1.0);
}

}  // namespace
}  // namespace rigsense::face
