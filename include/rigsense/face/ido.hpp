#pragma once
// The improved integro-differential operator (report 001 §3.1.1, eq 3-3):
//   I_r      = K_r * I          (ring of radius r, weights 1/N, plus a centre weight w_c)
//   I'_{r+1} = K'_{r+1} * I     (ring of radius r + 1, no centre weight)
//   D_r      = I'_{r+1} / I_r,  argmax over (r, x, y), r in [r_min, r_max]
// A dark iris on a bright sclera makes the outer ring brighter than the inner ring plus the dark
// centre, so the ratio peaks at the iris centre and radius. The ratio (not Daugman's difference)
// makes the peak independent of the illumination's gain; no smoothing over r is used.
// Convolution runs directly (each ring is a few sparse taps: shift-and-add over the region) or
// by FFT with the kernel spectra cached per DFT size; `automatic` picks the cheaper one.
// One optional stage follows eq 3-3 (on by default, `position_prior_weight`): a Gaussian prior
// on the centre's position in the region weighs the ratio, so between near-equal peaks of D the
// one nearer the pupils' measured place wins (a MAP choice of the peak; the centre inside the
// chosen peak is still eq 3-3's own maximum, so the prior does not bias gaze).
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/detail/eye_centre_patch.hpp"
#include "rigsense/face/detail/ido_ring_kernels.hpp"
#include "rigsense/face/eye_centre_result.hpp"

namespace rigsense::face {

enum class ConvolutionMode { automatic, direct, fft };

/// Every weight and range of eq 3-3; defaults are the report's choices where it makes one
/// (equal ring weights normalised to 1, a centre weight, upper and lower arcs left out, no
/// smoothing over r) and measured on FG-NET where it does not (docs/face-eyes.md).
struct ImprovedIdoOptions {
  /// Radius range in pixels; when r_max_px is 0 both come from the region width by the ratios
  /// below ("set according to the size of eye image").
  double r_min_px = 0, r_max_px = 0;
  double r_min_per_region_width = 0.28, r_max_per_region_width = 0.38;
  double centre_weight = 0.0;       ///< weight of K_r's centre pixel (the ring sums to 1); see docs
  double arc_half_angle_deg = 60;   ///< kept arcs: within this angle of the horizontal, both sides
  double ring_thickness_px = 1.5;   ///< ring pixels: |distance - r| <= thickness / 2
  double denominator_offset = 1.0;  ///< grey levels added to I_r so a black pupil cannot divide by 0
  double pre_blur_sigma_px = 1.5;   ///< Gaussian on the image first (0: none), against noise and glints
  /// Grey opening with a disc of this radius first (0: none): removes the flash glints that sit on
  /// the pupil in most photographs and would otherwise make the centre the brightest spot.
  double glint_removal_radius_px = 2;
  double centre_blur_sigma_px = 0;  ///< extra Gaussian for the centre term only (0: the pixel itself)
  /// Subtracts this percentile of the region's grey levels first (0: none), so the ratio of eq 3-3
  /// measures contrast above the eye's darkest level rather than above black.
  double black_level_percentile = 0;
  /// An extra stage after eq 3-3 (0: none, the plain argmax of D_r): the peak is chosen by maximising
  /// log D_r(x, y) + position_prior_weight * log p(x, y), p a Gaussian on the position in the
  /// region (centred, sigma = position_prior_sigma_per_region_size of its width and height). The
  /// region from corners is placed on the pupils' measured median and sigma is their measured
  /// spread (FG-NET subjects 001-033: 0.065 L along, 0.040 L across the corner line, i.e. 0.09 of
  /// the 0.7 L x 0.45 L region); the weight is the one free number (tuned on 001-033, docs). It
  /// decides between near-equal peaks of D (a lid fold or eye corner at the region's edge against
  /// the iris nearer the middle). It chooses the peak only: from the argmax of the product the
  /// search climbs to the local maximum of D_r itself, and the sub-pixel step refines D_r, so a lone
  /// peak is placed exactly as by eq 3-3 and no gaze is pulled towards straight ahead (docs).
  double position_prior_weight = 0.01;
  double position_prior_sigma_per_region_size = 0.09;
  bool subpixel = true;  ///< parabola refinement of the peak in x, y and r
  /// Below this peak contrast: success = false (the region's centre). 0.005, not more: with the
  /// position prior the peaks of contrast 0.005-0.02 (blurred, grey scans) are mostly right and
  /// beat the region's centre (tuning subjects, e <= 0.05: 95.5 % at 0.005, 94.3 % at 0.02).
  double min_contrast = 0.005;
  double contrast_for_full_confidence = 0.15;  ///< adjacent rings 1 px apart see part of a blurred edge
  ConvolutionMode convolution = ConvolutionMode::automatic;

  void check() const {
    require(std::isfinite(r_min_px) && r_min_px >= 0, "r_min_px", "must be >= 0, got ", r_min_px);
    require(std::isfinite(r_max_px) && r_max_px >= 0, "r_max_px", "must be >= 0, got ", r_max_px);
    require(r_max_px == 0 || r_max_px >= std::max(1.0, r_min_px), "r_max_px",
            "must be >= max(1, r_min_px), got ", r_max_px);
    require(std::isfinite(r_min_per_region_width) && r_min_per_region_width > 0, "r_min_per_region_width",
            "must be positive, got ", r_min_per_region_width);
    require(std::isfinite(r_max_per_region_width) && r_max_per_region_width >= r_min_per_region_width,
            "r_max_per_region_width", "must be >= r_min_per_region_width, got ", r_max_per_region_width);
    require(std::isfinite(centre_weight) && centre_weight >= 0, "centre_weight", "must be >= 0, got ",
            centre_weight);
    require(std::isfinite(arc_half_angle_deg) && arc_half_angle_deg > 0 && arc_half_angle_deg <= 90,
            "arc_half_angle_deg", "must be in (0, 90], got ", arc_half_angle_deg);
    require(std::isfinite(ring_thickness_px) && ring_thickness_px >= 0.5 && ring_thickness_px <= 4,
            "ring_thickness_px", "must be in [0.5, 4], got ", ring_thickness_px);
    require(std::isfinite(denominator_offset) && denominator_offset > 0, "denominator_offset",
            "must be positive, got ", denominator_offset);
    require(std::isfinite(pre_blur_sigma_px) && pre_blur_sigma_px >= 0, "pre_blur_sigma_px",
            "must be >= 0, got ", pre_blur_sigma_px);
    require(std::isfinite(position_prior_weight) && position_prior_weight >= 0, "position_prior_weight",
            "must be >= 0, got ", position_prior_weight);
    require(std::isfinite(position_prior_sigma_per_region_size) && position_prior_sigma_per_region_size > 0,
            "position_prior_sigma_per_region_size", "must be positive, got ",
            position_prior_sigma_per_region_size);
    require(std::isfinite(min_contrast) && min_contrast >= 0 && min_contrast < 1, "min_contrast",
            "must be in [0, 1), got ", min_contrast);
    require(std::isfinite(contrast_for_full_confidence) && contrast_for_full_confidence > 0,
            "contrast_for_full_confidence", "must be positive, got ", contrast_for_full_confidence);
  }

  /// The integer radius range for a region of `region_width_px`: {r_min, r_max}, r_min >= 1.
  std::pair<int, int> radius_range(int region_width_px) const {
    double lo = r_min_px, hi = r_max_px;
    if (r_max_px == 0) {
      lo = r_min_per_region_width * region_width_px;
      hi = r_max_per_region_width * region_width_px;
    }
    const int r_min = std::max(1, int(std::lround(lo)));
    return {r_min, std::max(r_min, int(std::lround(hi)))};
  }
};

/// The improved IDO with its ring kernels and FFT spectra cached across calls (one instance per
/// thread: locate() is not safe to call concurrently on the same object).
class ImprovedIdo {
 public:
  explicit ImprovedIdo(const ImprovedIdoOptions& options = {}) : options_(options) { options_.check(); }

  const ImprovedIdoOptions& options() const { return options_; }

  /// Eye centre and iris radius inside `region` of the 8-bit grey image `gray`. Throws
  /// InvalidArgument for a bad image or region; an expected miss is success = false.
  EyeCentreResult locate(const cv::Mat& gray, const cv::Rect& region);

  /// Mean of the ring of each radius r_lo..r_hi at every centre of the region (one CV_32F image
  /// of the region's size per radius): the convolutions K'_r * I of eq 3-3. Public for tests.
  std::vector<cv::Mat> ring_means_for(const cv::Mat& patch, cv::Size region_size, int margin, int r_lo,
                                      int r_hi);

  const detail::RingKernel& ring(int radius_px);

 private:
  void subtract_black_level(cv::Mat& patch, int margin, cv::Size region_size) const;

  // Cost model fitted to bench_face_eyes (direct: one multiply-add per tap and pixel; FFT: one
  // forward transform of the patch and an inverse per radius).
  ConvolutionMode cheaper_mode(cv::Size patch_size, cv::Size region_size, int r_lo, int r_hi);
  // Measured (bench_face_eyes, CPU time): FFT / direct = 2.36 at a 34x22 region (120 px IOD),
  // 1.16 at 102x66 (360 px IOD): constants 2.3 and 3.0 in this model; 3.0 keeps both on direct.
  static constexpr double kFftCostPerPointLog = 3.0;

  std::vector<cv::Mat> ring_means_direct(const cv::Mat& patch, cv::Size region_size, int margin, int r_lo,
                                         int r_hi);

  std::vector<cv::Mat> ring_means_fft(const cv::Mat& patch, cv::Size region_size, int margin, int r_lo,
                                      int r_hi);

  /// The spectrum of ring r laid out circularly (its centre at (0, 0)) in a `dft_size` array.
  const cv::Mat& spectrum(int r, cv::Size dft_size);

  /// The peak: argmax of D_r = I'_{r+1} / (ring_r + w_c I) times the position prior over the region
  /// and r_min..r_max; the centre: the local maximum of D_r reached from it, refined by parabolas
  /// through D_r.
  EyeCentreResult search(const std::vector<cv::Mat>& ring_means, const cv::Mat& centre,
                         const cv::Rect& region, int r_min, int r_max) const;

  /// p(t)^lambda along one axis of `size` pixels: exp(-lambda (t - centre)^2 / (2 sigma^2)), all 1
  /// when the weight is 0 (plain eq 3-3).
  std::vector<float> position_prior(int size) const;

  ImprovedIdoOptions options_;
  std::map<int, detail::RingKernel> rings_;
  std::map<std::tuple<int, int, int>, cv::Mat> spectra_;
};

/// One-shot form (no cache kept between calls).
inline EyeCentreResult improved_ido(const cv::Mat& gray, const cv::Rect& region,
                                    const ImprovedIdoOptions& options = {}) {
  return ImprovedIdo(options).locate(gray, region);
}

}  // namespace rigsense::face
