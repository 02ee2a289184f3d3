// ImprovedIdo (include/rigsense/face/ido.hpp has the equations): compiled once here.
#include "rigsense/face/ido.hpp"

#include <algorithm>
#include <cmath>

namespace rigsense::face {

EyeCentreResult ImprovedIdo::locate(const cv::Mat& gray, const cv::Rect& region) {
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
    cv::GaussianBlur(patch, smooth, cv::Size(), options_.centre_blur_sigma_px, options_.centre_blur_sigma_px,
                     cv::BORDER_REPLICATE);
    centre = smooth(cv::Rect(margin, margin, region.width, region.height)).clone();
  }
  return search(ring_means, centre, region, r_min, r_max);
}

std::vector<cv::Mat> ImprovedIdo::ring_means_for(const cv::Mat& patch, cv::Size region_size, int margin,
                                                 int r_lo, int r_hi) {
  ConvolutionMode mode = options_.convolution;
  if (mode == ConvolutionMode::automatic) mode = cheaper_mode(patch.size(), region_size, r_lo, r_hi);
  return mode == ConvolutionMode::fft ? ring_means_fft(patch, region_size, margin, r_lo, r_hi)
                                      : ring_means_direct(patch, region_size, margin, r_lo, r_hi);
}

const detail::RingKernel& ImprovedIdo::ring(int radius_px) {
  auto it = rings_.find(radius_px);
  if (it == rings_.end()) {
    it = rings_
             .emplace(radius_px, detail::make_ring_kernel(radius_px, options_.ring_thickness_px,
                                                          options_.arc_half_angle_deg * CV_PI / 180.0))
             .first;
  }
  return it->second;
}

void ImprovedIdo::subtract_black_level(cv::Mat& patch, int margin, cv::Size region_size) const {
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

ConvolutionMode ImprovedIdo::cheaper_mode(cv::Size patch_size, cv::Size region_size, int r_lo, int r_hi) {
  double taps = 0;
  for (int r = r_lo; r <= r_hi; ++r) taps += double(ring(r).points.size());
  const double direct_cost = taps * region_size.area();
  const double dft_area =
      double(cv::getOptimalDFTSize(patch_size.width)) * cv::getOptimalDFTSize(patch_size.height);
  const double fft_cost =
      kFftCostPerPointLog * (r_hi - r_lo + 2) * dft_area * std::log2(std::max(2.0, dft_area));
  return direct_cost <= fft_cost ? ConvolutionMode::direct : ConvolutionMode::fft;
}

std::vector<cv::Mat> ImprovedIdo::ring_means_direct(const cv::Mat& patch, cv::Size region_size, int margin,
                                                    int r_lo, int r_hi) {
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

std::vector<cv::Mat> ImprovedIdo::ring_means_fft(const cv::Mat& patch, cv::Size region_size, int margin,
                                                 int r_lo, int r_hi) {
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

const cv::Mat& ImprovedIdo::spectrum(int r, cv::Size dft_size) {
  const auto key = std::make_tuple(r, dft_size.width, dft_size.height);
  auto it = spectra_.find(key);
  if (it != spectra_.end()) return it->second;
  const detail::RingKernel& kernel = ring(r);
  cv::Mat wrapped = cv::Mat::zeros(dft_size, CV_32F);
  for (const detail::RingPoint& p : kernel.points) {
    wrapped.at<float>((p.dy + dft_size.height) % dft_size.height, (p.dx + dft_size.width) % dft_size.width) +=
        kernel.weight();
  }
  cv::Mat transformed;
  cv::dft(wrapped, transformed);
  return spectra_.emplace(key, transformed).first->second;
}

EyeCentreResult ImprovedIdo::search(const std::vector<cv::Mat>& ring_means, const cv::Mat& centre,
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

std::vector<float> ImprovedIdo::position_prior(int size) const {
  std::vector<float> factors(size, 1.f);
  if (options_.position_prior_weight == 0) return factors;
  const double sigma = std::max(1e-6, options_.position_prior_sigma_per_region_size * size);
  for (int t = 0; t < size; ++t) {
    const double offset = (t - 0.5 * (size - 1)) / sigma;
    factors[t] = float(std::exp(-0.5 * options_.position_prior_weight * offset * offset));
  }
  return factors;
}

}  // namespace rigsense::face
