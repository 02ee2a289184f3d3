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
/// smoothing over r) and measured on FG-NET where it does not (docs/eyes-and-gaze.md).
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
  EyeCentreResult locate(const cv::Mat& gray, const cv::Rect& region) {
    detail::check_eye_input(gray, region);
    if (!detail::mostly_inside(gray, region)) return detail::failed_at_region_centre(region);
    const auto [r_min, r_max] = options_.radius_range(region.width);
    // The search needs rings up to r_max + 1 around every centre in the region.
    const int margin = r_max + 1 + int(std::ceil(0.5 * options_.ring_thickness_px));
    cv::Mat patch = detail::padded_patch(gray, region, margin);
    if (options_.pre_blur_sigma_px > 0) {
      cv::GaussianBlur(patch, patch, cv::Size(), options_.pre_blur_sigma_px, options_.pre_blur_sigma_px,
                       cv::BORDER_REPLICATE);
    }
    if (options_.glint_removal_radius_px > 0) {
      const int k = int(std::lround(options_.glint_removal_radius_px));
      cv::morphologyEx(patch, patch, cv::MORPH_OPEN,
                       cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * k + 1, 2 * k + 1)));
    }
    if (options_.black_level_percentile > 0) subtract_black_level(patch, margin, region.size());
    const std::vector<cv::Mat> ring_means = ring_means_for(patch, region.size(), margin, r_min, r_max + 1);
    cv::Mat centre = patch(cv::Rect(margin, margin, region.width, region.height));
    if (options_.centre_blur_sigma_px > 0) {
      cv::Mat smooth;
      cv::GaussianBlur(patch, smooth, cv::Size(), options_.centre_blur_sigma_px,
                       options_.centre_blur_sigma_px, cv::BORDER_REPLICATE);
      centre = smooth(cv::Rect(margin, margin, region.width, region.height)).clone();
    }
    return search(ring_means, centre, region, r_min, r_max);
  }

  /// Mean of the ring of each radius r_lo..r_hi at every centre of the region (one CV_32F image
  /// of the region's size per radius): the convolutions K'_r * I of eq 3-3. Public for tests.
  std::vector<cv::Mat> ring_means_for(const cv::Mat& patch, cv::Size region_size, int margin, int r_lo,
                                      int r_hi) {
    ConvolutionMode mode = options_.convolution;
    if (mode == ConvolutionMode::automatic) mode = cheaper_mode(patch.size(), region_size, r_lo, r_hi);
    return mode == ConvolutionMode::fft ? ring_means_fft(patch, region_size, margin, r_lo, r_hi)
                                        : ring_means_direct(patch, region_size, margin, r_lo, r_hi);
  }

  const detail::RingKernel& ring(int radius_px) {
    auto it = rings_.find(radius_px);
    if (it == rings_.end()) {
      it = rings_
               .emplace(radius_px, detail::make_ring_kernel(radius_px, options_.ring_thickness_px,
                                                            options_.arc_half_angle_deg * CV_PI / 180.0))
               .first;
    }
    return it->second;
  }

 private:
  void subtract_black_level(cv::Mat& patch, int margin, cv::Size region_size) const {
    const cv::Mat inside = patch(cv::Rect(margin, margin, region_size.width, region_size.height));
    std::vector<float> values;
    values.reserve(inside.total());
    for (int y = 0; y < inside.rows; ++y)
      values.insert(values.end(), inside.ptr<float>(y), inside.ptr<float>(y) + inside.cols);
    const size_t k =
        std::min(values.size() - 1, size_t(options_.black_level_percentile / 100.0 * values.size()));
    std::nth_element(values.begin(), values.begin() + k, values.end());
    patch -= values[k];
    cv::max(patch, 0.0, patch);
  }

  // Cost model fitted to bench_face_eyes (direct: one multiply-add per tap and pixel; FFT: one
  // forward transform of the patch and an inverse per radius).
  ConvolutionMode cheaper_mode(cv::Size patch_size, cv::Size region_size, int r_lo, int r_hi) {
    double taps = 0;
    for (int r = r_lo; r <= r_hi; ++r) taps += double(ring(r).points.size());
    const double direct_cost = taps * region_size.area();
    const double dft_area =
        double(cv::getOptimalDFTSize(patch_size.width)) * cv::getOptimalDFTSize(patch_size.height);
    const double fft_cost =
        kFftCostPerPointLog * (r_hi - r_lo + 2) * dft_area * std::log2(std::max(2.0, dft_area));
    return direct_cost <= fft_cost ? ConvolutionMode::direct : ConvolutionMode::fft;
  }
  // Measured (bench_face_eyes, CPU time): FFT / direct = 2.36 at a 34x22 region (120 px IOD),
  // 1.16 at 102x66 (360 px IOD): constants 2.3 and 3.0 in this model; 3.0 keeps both on direct.
  static constexpr double kFftCostPerPointLog = 3.0;

  std::vector<cv::Mat> ring_means_direct(const cv::Mat& patch, cv::Size region_size, int margin, int r_lo,
                                         int r_hi) {
    std::vector<cv::Mat> means;
    means.reserve(r_hi - r_lo + 1);
    for (int r = r_lo; r <= r_hi; ++r) {
      const detail::RingKernel& kernel = ring(r);
      cv::Mat sum = cv::Mat::zeros(region_size, CV_32F);
      const float w = kernel.weight();
      for (const detail::RingPoint& p : kernel.points) {
        for (int y = 0; y < region_size.height; ++y) {
          const float* source = patch.ptr<float>(margin + y + p.dy) + margin + p.dx;
          float* target = sum.ptr<float>(y);
          for (int x = 0; x < region_size.width; ++x) target[x] += source[x];
        }
      }
      sum *= w;
      means.push_back(sum);
    }
    return means;
  }

  std::vector<cv::Mat> ring_means_fft(const cv::Mat& patch, cv::Size region_size, int margin, int r_lo,
                                      int r_hi) {
    const cv::Size dft_size(cv::getOptimalDFTSize(patch.cols), cv::getOptimalDFTSize(patch.rows));
    cv::Mat padded = cv::Mat::zeros(dft_size, CV_32F);
    patch.copyTo(padded(cv::Rect(0, 0, patch.cols, patch.rows)));
    cv::Mat patch_spectrum;
    cv::dft(padded, patch_spectrum, 0, patch.rows);
    std::vector<cv::Mat> means;
    means.reserve(r_hi - r_lo + 1);
    cv::Mat product, spatial;
    for (int r = r_lo; r <= r_hi; ++r) {
      cv::mulSpectrums(patch_spectrum, spectrum(r, dft_size), product, 0);
      cv::dft(product, spatial, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
      means.push_back(spatial(cv::Rect(margin, margin, region_size.width, region_size.height)).clone());
    }
    return means;
  }

  /// The spectrum of ring r laid out circularly (its centre at (0, 0)) in a `dft_size` array.
  const cv::Mat& spectrum(int r, cv::Size dft_size) {
    const auto key = std::make_tuple(r, dft_size.width, dft_size.height);
    auto it = spectra_.find(key);
    if (it != spectra_.end()) return it->second;
    const detail::RingKernel& kernel = ring(r);
    cv::Mat wrapped = cv::Mat::zeros(dft_size, CV_32F);
    for (const detail::RingPoint& p : kernel.points) {
      wrapped.at<float>((p.dy + dft_size.height) % dft_size.height,
                        (p.dx + dft_size.width) % dft_size.width) += kernel.weight();
    }
    cv::Mat transformed;
    cv::dft(wrapped, transformed);
    return spectra_.emplace(key, transformed).first->second;
  }

  /// The peak: argmax of D_r = I'_{r+1} / (ring_r + w_c I) times the position prior over the region
  /// and r_min..r_max; the centre: the local maximum of D_r reached from it, refined by parabolas
  /// through D_r.
  EyeCentreResult search(const std::vector<cv::Mat>& ring_means, const cv::Mat& centre,
                         const cv::Rect& region, int r_min, int r_max) const {
    const float w_c = float(options_.centre_weight), offset = float(options_.denominator_offset);
    // The position prior is separable: D_r(x, y) p(x, y)^lambda = D_r(x, y) prior_x[x] prior_y[y].
    const std::vector<float> prior_x = position_prior(region.width), prior_y = position_prior(region.height);
    float best_score = -1;
    int best_r = r_min, best_x = 0, best_y = 0;
    for (int r = r_min; r <= r_max; ++r) {
      const cv::Mat& inner_ring = ring_means[r - r_min];
      const cv::Mat& outer_ring = ring_means[r + 1 - r_min];
      for (int y = 0; y < region.height; ++y) {
        const float* inner = inner_ring.ptr<float>(y);
        const float* outer = outer_ring.ptr<float>(y);
        const float* middle = centre.ptr<float>(y);
        for (int x = 0; x < region.width; ++x) {
          const float score = outer[x] / (inner[x] + w_c * middle[x] + offset) * prior_x[x] * prior_y[y];
          if (score > best_score) {
            best_score = score;
            best_r = r, best_x = x, best_y = y;
          }
        }
      }
    }
    // The prior chooses the peak of D, not the point: from the argmax of S climb to the local
    // maximum of D itself, so that the position inside the chosen peak is not pulled towards the
    // region's centre (a pull that would bias every gaze towards straight ahead).
    auto ratio_at = [&](int r, int x, int y) {
      const float inner = ring_means[r - r_min].at<float>(y, x) + w_c * centre.at<float>(y, x);
      return ring_means[r + 1 - r_min].at<float>(y, x) / (inner + offset);
    };
    if (options_.position_prior_weight > 0) {
      for (bool moved = true; moved;) {
        moved = false;
        int next_r = best_r, next_x = best_x, next_y = best_y;
        float next = ratio_at(best_r, best_x, best_y);
        for (int r = std::max(r_min, best_r - 1); r <= std::min(r_max, best_r + 1); ++r)
          for (int y = std::max(0, best_y - 1); y <= std::min(region.height - 1, best_y + 1); ++y)
            for (int x = std::max(0, best_x - 1); x <= std::min(region.width - 1, best_x + 1); ++x)
              if (ratio_at(r, x, y) > next)
                next = ratio_at(r, x, y), next_r = r, next_x = x, next_y = y, moved = true;
        best_r = next_r, best_x = next_x, best_y = next_y;
      }
    }
    const float best = ratio_at(best_r, best_x, best_y);
    // Contrast of the outer ring against the inner ring and centre, both as plain means.
    const float outer_mean = ring_means[best_r + 1 - r_min].at<float>(best_y, best_x);
    const float inner_mean =
        (ring_means[best_r - r_min].at<float>(best_y, best_x) + w_c * centre.at<float>(best_y, best_x)) /
        (1 + w_c);
    const double contrast = (outer_mean - inner_mean) / (outer_mean + inner_mean + offset);
    if (!(contrast >= options_.min_contrast)) return detail::failed_at_region_centre(region);

    double dx = 0, dy = 0, dr = 0;
    if (options_.subpixel) {
      if (best_x > 0 && best_x + 1 < region.width) {
        dx = detail::parabola_offset(ratio_at(best_r, best_x - 1, best_y), best,
                                     ratio_at(best_r, best_x + 1, best_y));
      }
      if (best_y > 0 && best_y + 1 < region.height) {
        dy = detail::parabola_offset(ratio_at(best_r, best_x, best_y - 1), best,
                                     ratio_at(best_r, best_x, best_y + 1));
      }
      if (best_r > r_min && best_r < r_max) {
        dr = detail::parabola_offset(ratio_at(best_r - 1, best_x, best_y), best,
                                     ratio_at(best_r + 1, best_x, best_y));
      }
    }
    EyeCentreResult result;
    result.success = true;
    result.centre_px = {region.x + best_x + dx, region.y + best_y + dy};
    result.radius_px = best_r + dr;
    result.confidence = std::clamp(contrast / options_.contrast_for_full_confidence, 0.0, 1.0);
    return result;
  }

  /// p(t)^lambda along one axis of `size` pixels: exp(-lambda (t - centre)^2 / (2 sigma^2)), all 1
  /// when the weight is 0 (plain eq 3-3).
  std::vector<float> position_prior(int size) const {
    std::vector<float> factors(size, 1.f);
    if (options_.position_prior_weight == 0) return factors;
    const double sigma = std::max(1e-6, options_.position_prior_sigma_per_region_size * size);
    for (int t = 0; t < size; ++t) {
      const double offset = (t - 0.5 * (size - 1)) / sigma;
      factors[t] = float(std::exp(-0.5 * options_.position_prior_weight * offset * offset));
    }
    return factors;
  }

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
