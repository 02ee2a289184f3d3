#pragma once
// Local Binary Patterns (report 001 §3.4; Ojala, Pietikäinen, Mäenpää, TPAMI 2002).
//
//   LBP_{P,R}(x_c) = sum_{p=0}^{P-1} s(g_p - g_c) 2^p,   s(d) = 1 if d >= 0 else 0
//
// g_c is the centre pixel, g_p the p-th neighbour on a circle of radius R at angle 2 pi p / P,
// counter-clockwise from the right neighbour: (row, col) offset (-R sin(2 pi p / P), R cos(...)).
//
// Methods:
//  - basic: the report's 3x3 operator. The 8 neighbours of the 3x3 square (no interpolation),
//    bit p at 45p degrees counter-clockwise from the right neighbour (bit 0 right, 1 top-right,
//    2 top, ... 7 bottom-right), 256 codes. The report says "bigger values are encoded with 1 and
//    the others with 0" and is silent on ties; we follow its reference [11] (Ojala), s(0) = 1,
//    i.e. g_p >= g_c sets the bit. `bit_on_tie = false` gives the strict reading (g_p > g_c).
//  - circular: LBP_{P,R} with bilinear interpolation of off-grid neighbours, 2^P codes; equal to
//    scikit-image's local_binary_pattern(image, P, R, 'default').
//  - uniform (u2): each pattern with at most 2 circular 0/1 transitions keeps its own bin,
//    all others share one: P (P - 1) + 3 bins (59 for P = 8); the bin numbering is
//    scikit-image's 'nri_uniform'.
//  - rotation_invariant_uniform (riu2): uniform patterns map to their number of ones (0..P),
//    the rest to P + 1: P + 2 bins; equal to scikit-image's 'uniform'.
//
// Pixels outside the image count as 0 (scikit-image's mode 'C', cval 0), so the code image has
// the input's size. The interpolation is computed in double exactly as scikit-image does it,
// ((1 - dr) ((1 - dc) tl + dc tr) + dr ((1 - dc) bl + dc br)), so codes match it bit for bit,
// ties included.
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <string>

#include "rigsense/core/errors.hpp"

namespace rigsense::face {

enum class LbpMethod { basic, circular, uniform, rotation_invariant_uniform };

/// "basic", "default"/"circular", "u2"/"uniform"/"nri_uniform", "riu2"; throws naming `argument`.
LbpMethod lbp_method_from_name(const std::string& name, const char* argument = "method");
const char* lbp_method_name(LbpMethod method);

struct LbpOptions {
  LbpMethod method = LbpMethod::uniform;
  int neighbours = 8;      ///< P (the basic operator always uses 8)
  double radius_px = 1.0;  ///< R (the basic operator always uses 1)
  bool bit_on_tie = true;  ///< s(0) = 1 (Ojala, scikit-image, OpenCV LBPH); false: g_p > g_c only

  void check(const char* argument = "lbp options") const {
    require(neighbours >= 3 && neighbours <= 24, argument, "neighbours must be in [3, 24], got ", neighbours);
    require(std::isfinite(radius_px) && radius_px > 0 && radius_px <= 32, argument,
            "radius_px must be in (0, 32], got ", radius_px);
  }
  /// P of the operator actually applied (8 for basic).
  int effective_neighbours() const { return method == LbpMethod::basic ? 8 : neighbours; }
  /// Half-size of the neighbourhood in whole pixels: 1 for basic, else ceil of R rounded to 5
  /// decimals like the sample offsets (|round5(R sin)| <= round5(R)), so no sample reaches further.
  int reach_px() const {
    return method == LbpMethod::basic ? 1 : int(std::ceil(std::nearbyint(radius_px * 1e5) / 1e5));
  }
};

/// Number of distinct codes (histogram bins) of `options`: 256, 2^P, P(P-1)+3 or P+2.
inline int lbp_bin_count(const LbpOptions& options) {
  const int P = options.effective_neighbours();
  switch (options.method) {
    case LbpMethod::basic:
      return 256;
    case LbpMethod::circular:
      return 1 << P;
    case LbpMethod::uniform:
      return P * (P - 1) + 3;
    case LbpMethod::rotation_invariant_uniform:
      return P + 2;
  }
  return 0;
}

/// Maps a raw P-bit pattern to its u2 bin (scikit-image 'nri_uniform' numbering).
int uniform_bin(uint32_t pattern, int P);
/// Maps a raw P-bit pattern to its riu2 bin (number of ones if uniform, else P + 1).
int rotation_invariant_uniform_bin(uint32_t pattern, int P);

/// The LBP code of every pixel of a single-channel image -> CV_32S of the same size.
/// Throws InvalidArgument for an empty image or one smaller than the (2 reach + 1)^2 window.
template <typename Pixel>
cv::Mat_<int32_t> lbp_codes(const cv::Mat_<Pixel>& gray, const LbpOptions& options = {});

/// Dispatches on the depth (CV_8U, CV_16U, CV_32F, CV_64F, one channel) -> CV_32S.
cv::Mat lbp_codes(const cv::Mat& gray, const LbpOptions& options = {});

/// Throws InvalidArgument naming `argument` unless `gray` is a non-empty single-channel image of
/// a supported depth at least (2 reach + 1) pixels on each side.
void check_lbp_image(const cv::Mat& gray, const LbpOptions& options, const char* argument = "image");

}  // namespace rigsense::face

#include "rigsense/face/detail/lbp_impl.hpp"
