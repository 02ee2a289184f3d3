// LBP codes against a direct per-pixel implementation written from the definition (no tables,
// no fast paths), on random images of every pixel type; plus the mappings and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rigsense/face/lbp.hpp"

namespace rigsense::face {
namespace {

// The report's 3x3 operator, straight from the text: centre as threshold, 8 neighbours, bit p
// at 45p degrees counter-clockwise from the right neighbour, zero outside the image.
template <typename Pixel>
int direct_basic(const cv::Mat_<Pixel>& image, int r, int c, bool bit_on_tie) {
  const int dr[8] = {0, -1, -1, -1, 0, 1, 1, 1};
  const int dc[8] = {1, 1, 0, -1, -1, -1, 0, 1};
  int code = 0;
  for (int p = 0; p < 8; ++p) {
    const int rr = r + dr[p], cc = c + dc[p];
    const double g = (rr >= 0 && rr < image.rows && cc >= 0 && cc < image.cols) ? double(image(rr, cc)) : 0.0;
    const double centre = double(image(r, c));
    if (bit_on_tie ? g >= centre : g > centre) code |= 1 << p;
  }
  return code;
}

template <typename Pixel>
cv::Mat_<Pixel> random_image(int rows, int cols, double max_value, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(0, max_value);
  cv::Mat_<Pixel> image(rows, cols);
  for (auto& p : image) p = Pixel(uniform(rng));
  return image;
}

template <typename Pixel>
class LbpBasicTyped : public ::testing::Test {};
using PixelTypes = ::testing::Types<uint8_t, uint16_t, float, double>;
TYPED_TEST_SUITE(LbpBasicTyped, PixelTypes);

TYPED_TEST(LbpBasicTyped, EqualsDirectPerPixelImplementation) {
  // A small value range makes ties frequent, so the tie rule is exercised too.
  for (double max_value : {4.0, 250.0}) {
    const auto image = random_image<TypeParam>(37, 41, max_value, 7);
    for (bool bit_on_tie : {true, false}) {
      LbpOptions options;
      options.method = LbpMethod::basic;
      options.bit_on_tie = bit_on_tie;
      const cv::Mat_<int32_t> codes = lbp_codes(image, options);
      for (int r = 0; r < image.rows; ++r) {
        for (int c = 0; c < image.cols; ++c) {
          ASSERT_EQ(codes(r, c), direct_basic(image, r, c, bit_on_tie)) << "at " << r << "," << c;
        }
      }
    }
  }
}

TEST(LbpCircular, AxisAlignedNeighboursOfP4EqualTheBasicCrossBits) {
  // P = 4, R = 1 samples right, top, left, bottom: the basic code's bits 0, 2, 4, 6.
  const auto image = random_image<uint8_t>(20, 23, 6, 3);
  LbpOptions basic;
  basic.method = LbpMethod::basic;
  LbpOptions circular;
  circular.method = LbpMethod::circular;
  circular.neighbours = 4;
  const cv::Mat_<int32_t> a = lbp_codes(image, basic), b = lbp_codes(image, circular);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const int cross = (a(r, c) & 1) | ((a(r, c) >> 1) & 2) | ((a(r, c) >> 2) & 4) | ((a(r, c) >> 3) & 8);
      ASSERT_EQ(b(r, c), cross);
    }
  }
}

TEST(LbpCircular, ConstantImageInteriorIsAllOnesWithTieBit) {
  cv::Mat_<float> image(9, 9, 5.0f);
  LbpOptions options;
  options.method = LbpMethod::circular;
  options.radius_px = 2;
  const cv::Mat_<int32_t> codes = lbp_codes(image, options);
  // Interpolating equal values in double may land one ulp low, so only the axis bits are exact.
  const int axis_bits = 1 | 4 | 16 | 64;
  EXPECT_EQ(codes(4, 4) & axis_bits, axis_bits);
}

TEST(LbpMapping, UniformBinsAreABijectionOnUniformPatterns) {
  for (int P : {4, 8, 12}) {
    std::vector<int> seen(P * (P - 1) + 3, 0);
    for (uint32_t pattern = 0; pattern < (1u << P); ++pattern) {
      const int bin = uniform_bin(pattern, P);
      ASSERT_GE(bin, 0);
      ASSERT_LT(bin, P * (P - 1) + 3);
      ++seen[bin];
    }
    for (int bin = 0; bin < P * (P - 1) + 2; ++bin) EXPECT_EQ(seen[bin], 1) << "P " << P << " bin " << bin;
    // Non-uniform patterns: all 2^P minus the P(P-1)+2 uniform ones share the last bin.
    EXPECT_EQ(seen.back(), (1 << P) - (P * (P - 1) + 2));
  }
}

TEST(LbpMapping, RiuCountsOnesOfUniformPatterns) {
  EXPECT_EQ(rotation_invariant_uniform_bin(0b00000000, 8), 0);
  EXPECT_EQ(rotation_invariant_uniform_bin(0b00111000, 8), 3);
  EXPECT_EQ(rotation_invariant_uniform_bin(0b10000011, 8), 3);  // a run across the wrap
  EXPECT_EQ(rotation_invariant_uniform_bin(0b11111111, 8), 8);
  EXPECT_EQ(rotation_invariant_uniform_bin(0b01010000, 8), 9);  // 4 transitions
  EXPECT_EQ(lbp_bin_count({LbpMethod::uniform}), 59);
  EXPECT_EQ(lbp_bin_count({LbpMethod::rotation_invariant_uniform}), 10);
}

TEST(LbpBadInput, EmptyOnePixelAndMultiChannelImagesThrow) {
  EXPECT_THROW(lbp_codes(cv::Mat(), {}), InvalidArgument);
  EXPECT_THROW(lbp_codes(cv::Mat(1, 1, CV_8U, cv::Scalar(3)), {}), InvalidArgument);
  EXPECT_THROW(lbp_codes(cv::Mat(8, 8, CV_8UC3), {}), InvalidArgument);
  EXPECT_THROW(lbp_codes(cv::Mat(8, 8, CV_32S), {}), InvalidArgument);
  LbpOptions wide;
  wide.radius_px = 3;
  EXPECT_THROW(lbp_codes(cv::Mat(5, 5, CV_8U, cv::Scalar(1)), wide), InvalidArgument);
  LbpOptions bad;
  bad.neighbours = 40;
  EXPECT_THROW(lbp_codes(cv::Mat(5, 5, CV_8U, cv::Scalar(1)), bad), InvalidArgument);
  EXPECT_THROW(lbp_method_from_name("fancy"), InvalidArgument);
  try {
    lbp_codes(cv::Mat(1, 1, CV_8U, cv::Scalar(3)), {});
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("image"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rigsense::face
