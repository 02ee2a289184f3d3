#pragma once
// SRP-PHAT direction of arrival over an azimuth grid, refined to a fraction of a degree.
//
//   X_m(f)        windowed spectrum of microphone m in one frame (Hann, rfft)
//   G_ij(f)       = X_i X_j* / |X_i X_j*|                                  (PHAT, Knapp & Carter 1976)
//   tau_ij(theta) = t_i - t_j = -(p_i - p_j) . u(theta) / c,  u = (sin theta, 0, cos theta)
//   P(theta)      = sum_ij sum_f w(t, f) Re{ G_ij(f) exp(+j 2 pi f tau_ij(theta)) }  (DiBiase 2000)
//
// The coarse search reads P on a grid from each pair's inverse-FFT cross-correlation (GCC-PHAT,
// whole-sample lags, linearly interpolated), then Newton's method on the exact P (closed-form first and
// second derivatives) refines the best local maxima: one sample of delay on the Kinect array is
// about 5.4 deg at broadside, so whole-sample lags cannot resolve the +-5 deg band.
//
// Direct-path weighting w(t, f) (precedence effect): a time-frequency bin counts only when its
// power rises by `onset_ratio` over the recursive average of the previous frames. Onsets are
// dominated by the direct sound, reflections arrive later, so this removes most of the pull of
// floor/ceiling images towards 0 deg that a linear array suffers. On the reference room set
// (RT60 0.3 s, 0.5 s blocks) it takes SRP-PHAT from 1.34 to about 0.5 deg RMSE (docs/audio.md).
// Blocks with too few onset bins fall back to the unweighted sum.
//
// Noise-aware weighting (low SNR): with white noise at 10 dB most bins are noise-dominated and
// few pass the onset test, because the noise floor dilutes every power rise. From the block's own
//   N(f)    = `noise_floor_percentile`-th percentile over the block's frames of the bin's power
// (summed over microphones), a block is noise-limited when the median over the band of
// mean_t power(t, f) / N(f) is below `noise_limited_snr_db`: for a bin of pure white noise the
// ratio is 2.6 dB (mean / 20th percentile of a chi-square with 8 degrees of freedom), so 4 dB
// means that half the band is within about 1.4 dB of pure noise. Such blocks (when all their
// frames are buffered, i.e. not after decay()) are re-weighted at locate():
//   S(t, f) = max(0, power(t, f) - N(f))                      (the bin's signal part)
//   onset   = S(t, f) > `noisy_onset_ratio` max(A(t - 1, f), N(f)),  A <- m A + (1 - m) S
//   w(t, f) = onset(t, f) max(0, 1 - N(f) / power(t, f))      (spectral-subtraction gain)
// and w = max(0, 1 - N / power) on all bins when fewer than `min_onset_bins` onsets remain.
// Coherence weighting of those blocks (`coherence_memory` > 0): pair (i, j) weighs its bin by
//   w_ij(t, f) = w(t, f) CDR_ij / (1 + CDR_ij),  CDR from G_x = S_ij / sqrt(S_ii S_jj),
//   S_ij <- m S_ij + (1 - m) X_i X_j*,  diffuse model sin(k d_ij) / (k d_ij)
// (the coherent-to-diffuse ratio of Schwarz & Kellermann 2015, IEEE/ACM TASLP 23(6), their
// DOA-independent estimator): noise and late reverberation are incoherent between microphones,
// the direct sound is not. Only on the onset bins: a block that falls back to the gain on all
// bins keeps it alone (the estimator on every bin would cost more than the rest of the block).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <complex>
#include <initializer_list>
#include <limits>
#include <opencv2/core.hpp>
#include <tuple>
#include <utility>
#include <vector>

#include "rigsense/audio/detail/row_dft_plan.hpp"
#include "rigsense/audio/mic_array.hpp"
#include "rigsense/core/errors.hpp"

namespace rigsense::audio {

struct SrpPhatOptions {
  int frame_length = 512;  ///< samples per FFT frame
  int hop_length = 128;    ///< samples between frames of a block
  double min_frequency_hz = 200.0;
  double max_frequency_hz = 7000.0;
  double speed_of_sound_m_per_s = 343.0;
  double azimuth_min_deg = -90.0;  ///< search range; a linear array along x only resolves [-90, 90]
  double azimuth_max_deg = 90.0;
  double coarse_step_deg = 1.0;
  int refined_peaks = 2;      ///< local maxima of the coarse grid refined by Newton
  double onset_ratio = 6.0;   ///< direct-path weighting threshold on the power rise; 0: off
  double onset_memory = 0.3;  ///< weight of the past in the recursive power average, [0, 1)
  int min_onset_bins = 32;    ///< fewer onset bins than this in a block: use all bins
  /// Noise-aware weighting: percentile (0-100) of each bin's power over a block's frames taken as
  /// its noise floor; 0: off (the onset weighting alone, as before).
  double noise_floor_percentile = 20.0;
  double noisy_onset_ratio = 4.0;  ///< onset threshold on the noise-subtracted power
  /// A block whose median bin is less than this (dB) above its noise floor is noise-limited and
  /// gets the noise-aware weighting; others keep the plain onset weighting.
  double noise_limited_snr_db = 4.0;
  /// Coherence weighting in noise-limited blocks: forgetting factor of the recursive cross- and
  /// auto-spectra from which each pair's coherence, and from it the coherent-to-diffuse ratio
  /// (Schwarz & Kellermann 2015, DOA-independent estimator), is read per frame and bin; the pair's
  /// weight is multiplied by CDR / (1 + CDR) on the onset bins. 0: off (the noise-aware weighting
  /// alone, as before).
  double coherence_memory = 0.68;
  /// 0: far field (plane waves). > 0: spherical waves from this distance to the array origin,
  /// tau_ij = (|s - p_i| - |s - p_j|) / c with s = distance u(theta). The Kinect array is not
  /// symmetric, so a far-field model of a source at 1.5 m is biased by about +0.3 deg.
  double source_distance_m = 0.0;

  /// Every field (keep in step with the list above): plans are reused only for equal options.
  bool operator==(const SrpPhatOptions& o) const {
    const auto fields = [](const SrpPhatOptions& x) {
      return std::tie(x.frame_length, x.hop_length, x.min_frequency_hz, x.max_frequency_hz,
                      x.speed_of_sound_m_per_s, x.azimuth_min_deg, x.azimuth_max_deg, x.coarse_step_deg,
                      x.refined_peaks, x.onset_ratio, x.onset_memory, x.min_onset_bins,
                      x.noise_floor_percentile, x.noisy_onset_ratio, x.noise_limited_snr_db,
                      x.coherence_memory, x.source_distance_m);
    };
    return fields(*this) == fields(o);
  }
  bool operator!=(const SrpPhatOptions& o) const { return !(*this == o); }

  void check(const char* argument = "srp_options") const {
    require(frame_length >= 32 && frame_length % 2 == 0, argument,
            "frame_length must be even and >= 32, got ", frame_length);
    require(hop_length >= 1 && hop_length <= frame_length, argument,
            "hop_length must be in [1, frame_length], got ", hop_length);
    require(std::isfinite(min_frequency_hz) && std::isfinite(max_frequency_hz) && min_frequency_hz >= 0 &&
                max_frequency_hz > min_frequency_hz,
            argument, "need 0 <= min_frequency_hz < max_frequency_hz, got ", min_frequency_hz, " and ",
            max_frequency_hz);
    require(std::isfinite(speed_of_sound_m_per_s) && speed_of_sound_m_per_s > 0, argument,
            "speed_of_sound_m_per_s must be positive, got ", speed_of_sound_m_per_s);
    require(std::isfinite(azimuth_min_deg) && std::isfinite(azimuth_max_deg) &&
                azimuth_min_deg < azimuth_max_deg && azimuth_max_deg - azimuth_min_deg <= 360.0,
            argument, "need azimuth_min_deg < azimuth_max_deg within 360 deg, got ", azimuth_min_deg, " and ",
            azimuth_max_deg);
    require(std::isfinite(coarse_step_deg) && coarse_step_deg > 0 && coarse_step_deg <= 10, argument,
            "coarse_step_deg must be in (0, 10], got ", coarse_step_deg);
    require(refined_peaks >= 1 && refined_peaks <= 16, argument, "refined_peaks must be in [1, 16], got ",
            refined_peaks);
    require(std::isfinite(onset_ratio) && onset_ratio >= 0, argument, "onset_ratio must be >= 0, got ",
            onset_ratio);
    require(onset_memory >= 0 && onset_memory < 1, argument, "onset_memory must be in [0, 1), got ",
            onset_memory);
    require(std::isfinite(source_distance_m) && source_distance_m >= 0, argument,
            "source_distance_m must be >= 0 (0: far field), got ", source_distance_m);
    require(min_onset_bins >= 1, argument, "min_onset_bins must be >= 1, got ", min_onset_bins);
    require(
        std::isfinite(noise_floor_percentile) && noise_floor_percentile >= 0 && noise_floor_percentile < 100,
        argument, "noise_floor_percentile must be in [0, 100), got ", noise_floor_percentile);
    require(std::isfinite(noisy_onset_ratio) && noisy_onset_ratio >= 0, argument,
            "noisy_onset_ratio must be >= 0, got ", noisy_onset_ratio);
    require(coherence_memory >= 0 && coherence_memory < 1, argument,
            "coherence_memory must be in [0, 1), got ", coherence_memory);
    require(std::isfinite(noise_limited_snr_db), argument, "noise_limited_snr_db must be finite, got ",
            noise_limited_snr_db);
  }
};

/// The SRP maximum of the frames added since the last clear().
struct SrpPeak {
  bool success = false;  ///< false when no frame was added
  double azimuth_rad = std::numeric_limits<double>::quiet_NaN();
  /// Prominence of the peak of the unweighted response over the incoherent level (0 for random
  /// phases): P_all(peak) / P_ideal in [0, 1], P_ideal = pairs x frames x bins (every PHAT phasor
  /// aligned). Noise-dominated and reverberant bins lower it: it falls as conditions get worse.
  double confidence = 0;
  double coherence = 0;  ///< P_peak / P_ideal of the bins used for the direction (onset bins when weighted)
  bool direct_path_weighted = false;  ///< true when the onset bins were used (not the fallback)
  bool noise_weighted = false;        ///< true when the noise-aware weighting was used
  int frames = 0;
};

class SrpPhat {
 public:
  SrpPhat(const MicArray& array, const SrpPhatOptions& options = {}) : array_(array), options_(options) {
    array_.check();
    options_.check();
    const int n = options_.frame_length;
    const double fs = array_.sample_rate_hz;
    first_bin_ = std::max(1, int(std::ceil(options_.min_frequency_hz * n / fs)));
    last_bin_ = std::min(n / 2 - 1, int(std::floor(options_.max_frequency_hz * n / fs)));
    require(last_bin_ >= first_bin_, "srp_options", "the frequency band [", options_.min_frequency_hz, ", ",
            options_.max_frequency_hz, "] Hz holds no FFT bin at ", fs, " Hz");
    bins_ = last_bin_ - first_bin_ + 1;
    window_.resize(n);
    for (int i = 0; i < n; ++i) window_[i] = float(0.5 - 0.5 * std::cos(2 * M_PI * i / n));  // periodic Hann
    const int m = array_.channels();
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j) pairs_.push_back({i, j, array_.positions_m[i] - array_.positions_m[j]});
    for (size_t p = 0; p < pairs_.size(); ++p)
      if (pairs_[p].baseline_m.norm() > pairs_[widest_pair_].baseline_m.norm()) widest_pair_ = p;
    // Coherence of a spherically isotropic diffuse field between the pair's microphones:
    // sin(k d) / (k d), k = 2 pi f / c (the noise model of the coherent-to-diffuse ratio).
    diffuse_coherence_.resize(pairs_.size() * size_t(bins_));
    for (size_t p = 0; p < pairs_.size(); ++p)
      for (int b = 0; b < bins_; ++b) {
        const double kd = 2 * M_PI * (first_bin_ + b) * fs / n / options_.speed_of_sound_m_per_s *
                          pairs_[p].baseline_m.norm();
        diffuse_coherence_[p * size_t(bins_) + size_t(b)] = kd > 1e-12 ? std::sin(kd) / kd : 1.0;
      }
    frame_ = cv::Mat(m, n, CV_32F);
    spectra_ = cv::Mat(m, n, CV_32F);
    frame_dft_ = detail::RowDftPlan(m, n);
    unit_re_.assign(size_t(m) * bins_, 0.f);
    unit_im_.assign(size_t(m) * bins_, 0.f);
    magnitude_.assign(size_t(m) * bins_, 0.f);
    onset_mask_.assign(bins_, 0.f);
    power_.assign(bins_, 0.f);
    recent_power_.assign(bins_, 0.f);
    for (auto* sums : {&onset_re_, &onset_im_, &all_re_, &all_im_}) sums->assign(pairs_.size() * bins_, 0.0);
    // Coarse grid and the lag (in half samples) of each pair at each grid azimuth.
    const double step = options_.coarse_step_deg;
    for (double a = options_.azimuth_min_deg; a <= options_.azimuth_max_deg + 1e-9; a += step)
      grid_rad_.push_back(a * M_PI / 180.0);
    coarse_size_ = n;  // whole-sample lags: enough to find the lobe, Newton does the rest
    grid_lag_.resize(grid_rad_.size() * pairs_.size());
    for (size_t g = 0; g < grid_rad_.size(); ++g)
      for (size_t p = 0; p < pairs_.size(); ++p)
        grid_lag_[g * pairs_.size() + p] = tau_s(p, grid_rad_[g]) * fs * (coarse_size_ / double(n));
  }

  const MicArray& array() const { return array_; }
  const SrpPhatOptions& options() const { return options_; }
  int pair_count() const { return int(pairs_.size()); }

  /// Adds one frame: `frame_length` samples of every channel, interleaved with `stride` floats
  /// between frames (stride = channels for an (N, C) block).
  void add_frame(const float* interleaved, size_t stride) {
    const int m = array_.channels(), n = options_.frame_length;
    for (int c = 0; c < m; ++c) {
      float* row = frame_.ptr<float>(c);
      for (int i = 0; i < n; ++i) row[i] = interleaved[size_t(i) * stride + size_t(c)] * window_[i];
    }
    frame_dft_.apply(frame_, spectra_);  // CCS rows: Re0, Re1, Im1, Re2, Im2, ...
    std::fill(power_.begin(), power_.end(), 0.f);
    for (int c = 0; c < m; ++c) {
      const float* ccs = spectra_.ptr<float>(c);
      float* re = &unit_re_[size_t(c) * bins_];
      float* im = &unit_im_[size_t(c) * bins_];
      float* magnitude = &magnitude_[size_t(c) * bins_];
      for (int b = 0; b < bins_; ++b) {
        const int k = first_bin_ + b;
        const float x = ccs[2 * k - 1], y = ccs[2 * k];
        const float magnitude2 = x * x + y * y;
        power_[b] += magnitude2;
        const float inverse = magnitude2 > 1e-30f ? 1.f / std::sqrt(magnitude2) : 0.f;
        re[b] = x * inverse;
        im[b] = y * inverse;
        magnitude[b] = magnitude2 * inverse;
      }
    }
    const bool use_onsets = options_.onset_ratio > 0;
    std::fill(onset_mask_.begin(), onset_mask_.end(), 0.f);
    int onsets = 0;
    if (use_onsets) {
      const float ratio = float(options_.onset_ratio), memory = float(options_.onset_memory);
      for (int b = 0; b < bins_; ++b) {
        // The first frame has no past: it seeds the average and counts as no onset.
        const bool onset = frames_seen_ > 0 && power_[b] > ratio * recent_power_[b] && power_[b] > 0;
        onset_mask_[b] = onset ? 1.f : 0.f;
        onsets += onset;
        recent_power_[b] =
            frames_seen_ > 0 ? memory * recent_power_[b] + (1 - memory) * power_[b] : power_[b];
      }
    }
    // The noise-aware weighting needs every frame of the block: keep power and G per frame.
    const bool keep = options_.noise_floor_percentile > 0 && block_valid_;
    if (keep && block_frames_ >= kMaxBufferedFrames) {
      block_valid_ = false;  // too long to buffer: the plain onset weighting
      release_block();
      block_power_ = {}, block_re_ = {}, block_im_ = {}, block_magnitude_ = {};
    } else if (keep) {
      // The buffers only grow (by doubling) and are reused from block to block: no allocation
      // or zero-filling per block once they have reached a block's length.
      const size_t stride = unit_re_.size();  // X / |X| of every channel
      if (size_t(block_frames_ + 1) * stride > block_re_.size()) {
        const size_t frames = std::max<size_t>(64, 2 * size_t(block_frames_));
        block_power_.resize(frames * bins_);
        block_re_.resize(frames * stride);
        block_im_.resize(frames * stride);
        if (coherence_weighted()) block_magnitude_.resize(frames * stride);
      }
      std::copy(power_.begin(), power_.end(), block_power_.begin() + long(size_t(block_frames_) * bins_));
      std::copy(unit_re_.begin(), unit_re_.end(), block_re_.begin() + long(size_t(block_frames_) * stride));
      std::copy(unit_im_.begin(), unit_im_.end(), block_im_.begin() + long(size_t(block_frames_) * stride));
      if (coherence_weighted())
        std::copy(magnitude_.begin(), magnitude_.end(),
                  block_magnitude_.begin() + long(size_t(block_frames_) * stride));
      ++block_frames_;
    }
    // G_ij = u_i conj(u_j) with u = X / |X| (PHAT), summed over frames: all bins and onset bins.
    for (size_t p = 0; p < pairs_.size(); ++p) {
      const float* ar = &unit_re_[size_t(pairs_[p].i) * bins_];
      const float* ai = &unit_im_[size_t(pairs_[p].i) * bins_];
      const float* br = &unit_re_[size_t(pairs_[p].j) * bins_];
      const float* bi = &unit_im_[size_t(pairs_[p].j) * bins_];
      double* all_re = &all_re_[p * bins_];
      double* all_im = &all_im_[p * bins_];
      double* onset_re = &onset_re_[p * bins_];
      double* onset_im = &onset_im_[p * bins_];
      for (int b = 0; b < bins_; ++b) {
        const float gr = ar[b] * br[b] + ai[b] * bi[b], gi = ai[b] * br[b] - ar[b] * bi[b];
        all_re[b] += gr;
        all_im[b] += gi;
        const float w = onset_mask_[b];
        onset_re[b] += w * gr;
        onset_im[b] += w * gi;
      }
    }
    onset_count_ += onsets;
    frames_weight_ += 1.0;
    ++frames_;
    ++frames_seen_;
  }

  /// Adds every full frame of an (N, C) interleaved block, `hop_length` apart.
  void add_block(const float* interleaved, size_t frames) {
    const size_t n = size_t(options_.frame_length), hop = size_t(options_.hop_length);
    for (size_t start = 0; start + n <= frames; start += hop)
      add_frame(interleaved + start * size_t(array_.channels()), size_t(array_.channels()));
  }

  int frames() const { return frames_; }

  /// Scales the accumulated cross-spectra by `factor` in [0, 1] (exponential forgetting for
  /// per-frame streaming estimates: each keeps a short, fading history).
  void decay(double factor) {
    require(factor >= 0 && factor <= 1, "factor", "must be in [0, 1], got ", factor);
    for (auto* sums : {&onset_re_, &onset_im_, &all_re_, &all_im_})
      for (double& v : *sums) v *= factor;
    onset_count_ *= factor;
    frames_weight_ *= factor;
    if (factor < 1) {  // faded frames: the block is no longer a block (streaming keeps the plain path)
      block_valid_ = false;
      release_block();
    }
  }

  /// Forgets the accumulated cross-spectra (the onset history stays: streaming keeps it).
  void clear() {
    for (auto* sums : {&onset_re_, &onset_im_, &all_re_, &all_im_})
      std::fill(sums->begin(), sums->end(), 0.0);
    frames_ = 0;
    frames_weight_ = 0;
    onset_count_ = 0;
    block_valid_ = true;
    release_block();
  }
  /// clear() and forget the onset history too (a new, unrelated recording).
  void reset() {
    clear();
    frames_seen_ = 0;
    std::fill(recent_power_.begin(), recent_power_.end(), 0.f);
  }

  /// The maximum of P over [azimuth_min, azimuth_max] from the frames added since clear().
  SrpPeak locate() {
    SrpPeak peak;
    peak.frames = frames_;
    if (frames_ == 0) return peak;
    peak.direct_path_weighted = options_.onset_ratio > 0 && onset_count_ >= options_.min_onset_bins;
    const Sums all{all_re_.data(), all_im_.data()};
    Sums sums = peak.direct_path_weighted ? Sums{onset_re_.data(), onset_im_.data()} : all;
    double ideal =
        double(pairs_.size()) * (peak.direct_path_weighted ? onset_count_ : frames_weight_ * bins_);
    peak.noise_weighted = options_.noise_floor_percentile > 0 && block_valid_ && block_frames_ == frames_ &&
                          frames_ >= kMinBufferedFrames && block_snr_db() < options_.noise_limited_snr_db;
    if (peak.noise_weighted) {
      const auto [weight, onsets_used] = noise_weighted_sums();
      if (weight > 0) {
        peak.direct_path_weighted = onsets_used;
        sums = Sums{noisy_re_.data(), noisy_im_.data()};
        ideal = double(pairs_.size()) * weight;
      } else {
        peak.noise_weighted = false;
      }
    }
    const std::vector<double> coarse = coarse_responses({sums}).front();

    // Refine the best local maxima of the grid on the exact P; keep the highest. A second
    // maximum is refined only when the grid puts it close to the first (a near tie).
    std::vector<size_t> maxima;
    for (size_t g = 0; g < coarse.size(); ++g) {
      const bool left_ok = g == 0 || coarse[g] >= coarse[g - 1];
      const bool right_ok = g + 1 == coarse.size() || coarse[g] > coarse[g + 1];
      if (left_ok && right_ok) maxima.push_back(g);
    }
    std::sort(maxima.begin(), maxima.end(), [&](size_t a, size_t b) { return coarse[a] > coarse[b]; });
    double best_value = -std::numeric_limits<double>::infinity(), best_azimuth = grid_rad_[0];
    for (size_t rank = 0; rank < maxima.size() && rank < size_t(options_.refined_peaks); ++rank) {
      const size_t g = maxima[rank];
      if (rank > 0 && coarse[g] < 0.8 * coarse[maxima[0]]) break;
      const auto [azimuth, value] = refine(sums, coarse, g);
      if (value > best_value) best_value = value, best_azimuth = azimuth;
    }
    peak.success = true;
    peak.azimuth_rad = best_azimuth;
    peak.coherence = std::clamp(best_value / ideal, 0.0, 1.0);
    // The confidence always reads the unweighted response: the onset bins are chosen for being
    // coherent, so their coherence barely moves with the room; all bins tell how clean it is.
    const double all_ideal = double(pairs_.size()) * frames_weight_ * bins_;
    const double at_peak = peak.direct_path_weighted ? response(all, best_azimuth).value : best_value;
    peak.confidence = std::clamp(at_peak / all_ideal, 0.0, 1.0);
    return peak;
  }

  /// The exact steered response P(azimuth) of the frames since clear() (all bins, unweighted).
  double steered_response(double azimuth_rad) const {
    return response(Sums{all_re_.data(), all_im_.data()}, azimuth_rad).value;
  }

  /// Time difference of arrival t_i - t_j of pair p (seconds) under the options' wave model.
  double tau_s(size_t p, double azimuth_rad) const { return delay(p, azimuth_rad).tau; }

 private:
  static constexpr int kMinBufferedFrames = 8;    ///< fewer: no reliable percentile, plain path
  static constexpr int kMaxBufferedFrames = 512;  ///< about 4 s at hop 128; longer: plain path

  void release_block() {
    block_frames_ = 0;  // the buffers keep their size (reused)
  }

  // N(f) of the buffered block into noise_, and the median over bins of 10 log10(mean_t power / N).
  double block_snr_db() {
    const int frames = block_frames_;
    const size_t bins = size_t(bins_);
    noise_.resize(bins);
    column_.resize(size_t(frames));
    column_snr_.resize(bins);
    // Percentile with linear interpolation between order statistics (numpy's default).
    const double position = options_.noise_floor_percentile / 100.0 * (frames - 1);
    const size_t lo = size_t(std::floor(position));
    const double fraction = position - double(lo);
    for (size_t b = 0; b < bins; ++b) {
      for (int t = 0; t < frames; ++t) column_[size_t(t)] = block_power_[size_t(t) * bins + b];
      std::nth_element(column_.begin(), column_.begin() + long(lo), column_.end());
      const float low = column_[lo];
      const float high =
          lo + 1 < size_t(frames) ? *std::min_element(column_.begin() + long(lo) + 1, column_.end()) : low;
      noise_[b] = float(low + fraction * (high - low));
    }
    for (size_t b = 0; b < bins; ++b) {
      double mean = 0;
      for (int t = 0; t < frames; ++t) mean += block_power_[size_t(t) * bins + b];
      mean /= frames;
      column_snr_[b] = noise_[b] > 0 ? mean / noise_[b] : std::numeric_limits<double>::infinity();
    }
    // Median over the bins (the mean of the two middle ones for an even count, like numpy).
    const size_t middle = bins / 2;
    std::nth_element(column_snr_.begin(), column_snr_.begin() + long(middle), column_snr_.end());
    double median = column_snr_[middle];
    if (bins % 2 == 0)
      median = 0.5 * (median + *std::max_element(column_snr_.begin(), column_snr_.begin() + long(middle)));
    return 10 * std::log10(median);
  }

  // The noise-aware weighted sums of the buffered block (noise_ from block_snr_db()) into
  // noisy_re_/noisy_im_ (header comment); returns (sum of the weights, whether the onset mask was used).
  std::pair<double, bool> noise_weighted_sums() {
    const int frames = block_frames_;
    const size_t bins = size_t(bins_);
    // Onsets of the noise-subtracted power and the spectral-subtraction gain.
    weights_.assign(size_t(frames) * bins, 0.f);
    recent_signal_.assign(bins, 0.f);
    const float ratio = float(options_.noisy_onset_ratio), memory = float(options_.onset_memory);
    const bool use_onsets = options_.onset_ratio > 0;
    int onsets = 0;
    for (int t = 0; t < frames; ++t) {
      const float* power = &block_power_[size_t(t) * bins];
      float* w = &weights_[size_t(t) * bins];
      for (size_t b = 0; b < bins; ++b) {
        const float signal = std::max(0.f, power[b] - noise_[b]);
        const bool onset =
            use_onsets && t > 0 && signal > 0 && signal > ratio * std::max(recent_signal_[b], noise_[b]);
        onsets += onset;
        w[b] = onset ? 1.f : 0.f;
        recent_signal_[b] = t > 0 ? memory * recent_signal_[b] + (1 - memory) * signal : signal;
      }
    }
    const bool use_mask = use_onsets && onsets >= options_.min_onset_bins;
    double weight = 0;
    for (int t = 0; t < frames; ++t) {
      const float* power = &block_power_[size_t(t) * bins];
      float* w = &weights_[size_t(t) * bins];
      for (size_t b = 0; b < bins; ++b) {
        const float gain = power[b] > noise_[b] ? 1.f - noise_[b] / power[b] : 0.f;
        w[b] = (use_mask ? w[b] : 1.f) * gain;
        weight += w[b];
      }
    }
    noisy_re_.assign(pairs_.size() * bins, 0.0);
    noisy_im_.assign(pairs_.size() * bins, 0.0);
    // w G_ij summed over frames, G_ij = u_i conj(u_j) from the kept X / |X|, bins with w > 0 only
    // (the onset mask keeps a few percent of them). With the coherence weighting (onset mask only),
    // each pair's w is multiplied by CDR / (1 + CDR) of its smoothed coherence (coherent_weight()).
    const bool coherent = coherence_weighted() && use_mask;
    const size_t stride = unit_re_.size(), channels = size_t(array_.channels());
    if (coherent) {
      cross_re_.assign(pairs_.size() * bins, 0.f);
      cross_im_.assign(pairs_.size() * bins, 0.f);
      auto_power_.assign(channels * bins, 0.f);
    }
    const double memory_c = options_.coherence_memory;
    double pair_weight = 0;  // sum over pairs of the weights actually used
    active_.resize(bins);
    for (int t = 0; t < frames; ++t) {
      const float* w = &weights_[size_t(t) * bins];
      const float* ur = &block_re_[size_t(t) * stride];
      const float* ui = &block_im_[size_t(t) * stride];
      if (coherent) {  // S <- m S + (1 - m) X_i X_j* (the first frame seeds it), every bin
        const float* magnitude = &block_magnitude_[size_t(t) * stride];
        const float keep = t > 0 ? float(memory_c) : 0.f, add = 1 - keep;
        smooth_auto(channels * bins, keep, add, magnitude, auto_power_.data());
        for (size_t p = 0; p < pairs_.size(); ++p) {
          const size_t i = size_t(pairs_[p].i) * bins, j = size_t(pairs_[p].j) * bins;
          smooth_cross(bins, keep, add, ur + i, ui + i, magnitude + i, ur + j, ui + j, magnitude + j,
                       &cross_re_[p * bins], &cross_im_[p * bins]);
        }
      }
      size_t count = 0;
      for (size_t b = 0; b < bins; ++b)
        if (w[b] > 0) active_[count++] = int(b);
      if (count == 0) continue;
      for (size_t p = 0; p < pairs_.size(); ++p) {
        const float *ar = ur + size_t(pairs_[p].i) * bins, *ai = ui + size_t(pairs_[p].i) * bins;
        const float *br = ur + size_t(pairs_[p].j) * bins, *bi = ui + size_t(pairs_[p].j) * bins;
        double* sr = &noisy_re_[p * bins];
        double* si = &noisy_im_[p * bins];
        if (!coherent) {
          for (size_t k = 0; k < count; ++k) {
            const int b = active_[k];
            sr[b] += double(w[b] * (ar[b] * br[b] + ai[b] * bi[b]));
            si[b] += double(w[b] * (ai[b] * br[b] - ar[b] * bi[b]));
          }
          continue;
        }
        for (size_t k = 0; k < count; ++k) {
          const int b = active_[k];
          const double wb = w[b] * coherent_weight(p, size_t(b));
          sr[b] += wb * double(ar[b] * br[b] + ai[b] * bi[b]);
          si[b] += wb * double(ai[b] * br[b] - ar[b] * bi[b]);
          pair_weight += wb;
        }
      }
    }
    if (coherent) weight = pair_weight / double(pairs_.size());
    return {weight, use_mask};
  }

  // S <- keep S + add |X|^2 and S <- keep S + add X_a X_b* (X = m u), as free functions with
  // restrict-qualified arguments so that the compiler vectorises them.
  static void smooth_auto(size_t n, float keep, float add, const float* __restrict magnitude,
                          float* __restrict power) {
    for (size_t i = 0; i < n; ++i) power[i] = keep * power[i] + add * magnitude[i] * magnitude[i];
  }
  static void smooth_cross(size_t n, float keep, float add, const float* __restrict ar,
                           const float* __restrict ai, const float* __restrict ma, const float* __restrict br,
                           const float* __restrict bi, const float* __restrict mb, float* __restrict cr,
                           float* __restrict ci) {
    for (size_t b = 0; b < n; ++b) {
      const float scale = add * ma[b] * mb[b];
      cr[b] = keep * cr[b] + scale * (ar[b] * br[b] + ai[b] * bi[b]);
      ci[b] = keep * ci[b] + scale * (ai[b] * br[b] - ar[b] * bi[b]);
    }
  }

  bool coherence_weighted() const { return options_.coherence_memory > 0; }

  // CDR / (1 + CDR) of pair p at bin b from the smoothed spectra of noise_weighted_sums(): the
  // coherence Gx = S_ij / sqrt(S_ii S_jj) and the DOA-independent estimator of Schwarz &
  // Kellermann 2015 (their "proposed 3") with the pair's diffuse coherence Gn, r = Re Gx:
  //   CDR = (Gn r - |Gx|^2 - sqrt(Gn^2 r^2 - Gn^2 |Gx|^2 + Gn^2 - 2 Gn r + |Gx|^2)) / (|Gx|^2 - 1),
  // clipped at 0, |Gx| limited to 1 - 1e-10.
  double coherent_weight(size_t p, size_t b) const {
    const size_t bins = size_t(bins_);
    const double power = double(auto_power_[size_t(pairs_[p].i) * bins + b]) *
                         double(auto_power_[size_t(pairs_[p].j) * bins + b]);
    if (!(power > 0)) return 0.0;
    const double inverse = 1 / std::sqrt(power);
    double re = cross_re_[p * bins + b] * inverse, im = cross_im_[p * bins + b] * inverse;
    double magnitude2 = re * re + im * im;
    constexpr double kLimit = 1 - 1e-10;
    if (magnitude2 > kLimit * kLimit) {
      const double shrink = kLimit / std::sqrt(magnitude2);
      re *= shrink, im *= shrink, magnitude2 = kLimit * kLimit;
    }
    const double n = diffuse_coherence_[p * bins + b];
    const double root =
        std::sqrt(std::max(0.0, n * n * re * re - n * n * magnitude2 + n * n - 2 * n * re + magnitude2));
    const double cdr = std::max(0.0, (n * re - magnitude2 - root) / (magnitude2 - 1));
    return cdr / (1 + cdr);
  }

  struct Sums {
    const double* re;  ///< pairs x bins, real parts of the summed G_ij
    const double* im;
  };
  struct Pair {
    int i, j;
    Eigen::Vector3d baseline_m;  ///< p_i - p_j
  };
  struct Response {
    double value, first, second;  ///< P, dP/dtheta, d2P/dtheta2
  };
  struct Delay {
    double tau, first, second;  ///< tau_ij and its derivatives in theta
  };

  // Far field: tau = -(p_i - p_j) . u / c, u' = (cos, 0, -sin), u'' = -u.
  // Near field: d_m = |s - p_m| with s = r u; d' = v . s' / d, d'' = (s'.s' + v . s'') / d - (v . s')^2 /
  // d^3.
  Delay delay(size_t p, double azimuth_rad) const {
    const double c = options_.speed_of_sound_m_per_s, sin_a = std::sin(azimuth_rad),
                 cos_a = std::cos(azimuth_rad);
    const Eigen::Vector3d u(sin_a, 0, cos_a), du(cos_a, 0, -sin_a);
    if (options_.source_distance_m <= 0) {
      const Eigen::Vector3d& d = pairs_[p].baseline_m;
      const double tau = -d.dot(u) / c;
      return {tau, -d.dot(du) / c, -tau};
    }
    const double r = options_.source_distance_m;
    const Eigen::Vector3d source = r * u, ds = r * du, dds = -source;
    Delay out{0, 0, 0};
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d v = source - array_.positions_m[size_t(side == 0 ? pairs_[p].i : pairs_[p].j)];
      const double d = v.norm(), vs = v.dot(ds);
      const double sign = side == 0 ? 1.0 : -1.0;
      out.tau += sign * d / c;
      out.first += sign * vs / d / c;
      out.second += sign * ((ds.dot(ds) + v.dot(dds)) / d - vs * vs / (d * d * d)) / c;
    }
    return out;
  }

  // P on the coarse grid from the inverse FFT of each pair's summed
  // cross-spectrum, read with linear interpolation; one call of cv::dft for all pairs of all
  // `sets` (its set-up cost dominates at this size). The unscaled inverse FFT of a one-sided
  // spectrum is 2 Re{sum}: halved here so it reads P.
  std::vector<std::vector<double>> coarse_responses(std::initializer_list<Sums> sets) {
    const int rows = int(sets.size() * pairs_.size());
    coarse_ccs_ = cv::Mat::zeros(rows, coarse_size_, CV_32F);
    int row = 0;
    for (const Sums& sums : sets) {
      for (size_t p = 0; p < pairs_.size(); ++p, ++row) {
        float* ccs = coarse_ccs_.ptr<float>(row);
        for (int b = 0; b < bins_; ++b) {
          const int k = first_bin_ + b;
          ccs[2 * k - 1] = float(sums.re[p * bins_ + b]);
          ccs[2 * k] = float(sums.im[p * bins_ + b]);
        }
      }
    }
    cv::dft(coarse_ccs_, coarse_corr_, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_ROWS);
    std::vector<std::vector<double>> out;
    for (size_t set = 0; set < sets.size(); ++set) {
      std::vector<double> coarse(grid_rad_.size(), 0.0);
      for (size_t g = 0; g < grid_rad_.size(); ++g) {
        double sum = 0;
        for (size_t p = 0; p < pairs_.size(); ++p) {
          const double lag = grid_lag_[g * pairs_.size() + p];
          const double floor_lag = std::floor(lag), t = lag - floor_lag;
          const int i0 = ((int(floor_lag) % coarse_size_) + coarse_size_) % coarse_size_;
          const int i1 = (i0 + 1) % coarse_size_;
          const float* r = coarse_corr_.ptr<float>(int(set * pairs_.size() + p));
          sum += (1 - t) * r[i0] + t * r[i1];
        }
        coarse[g] = 0.5 * sum;
      }
      out.push_back(std::move(coarse));
    }
    return out;
  }

  // P, P' and P'' at `azimuth_rad` with phasors by recurrence over the bins (exact, no grid):
  //   P'  = -sum_ij tau'_ij Im S1_ij,  P'' = -sum_ij (tau''_ij Im S1_ij + tau'_ij^2 Re S2_ij),
  //   S_q = sum_f w_f^q G_ij(f) exp(j w_f tau_ij),  w_f = 2 pi f.
  // Complex arithmetic is spelled out: std::complex products call __muldc3 without -ffast-math.
  Response response(const Sums& sums, double azimuth_rad) const {
    const double fs = array_.sample_rate_hz, n = options_.frame_length;
    const double omega_step = 2 * M_PI * fs / n;
    Response out{0, 0, 0};
    for (size_t p = 0; p < pairs_.size(); ++p) {
      const auto [tau, tau1, tau2] = delay(p, azimuth_rad);
      double pr = std::cos(omega_step * first_bin_ * tau), pi = std::sin(omega_step * first_bin_ * tau);
      const double rr = std::cos(omega_step * tau), ri = std::sin(omega_step * tau);
      double s0 = 0, s1 = 0, s2 = 0;  // Re S0, Im S1, Re S2
      const double* gr = sums.re + p * bins_;
      const double* gi = sums.im + p * bins_;
      for (int b = 0; b < bins_; ++b) {
        const double omega = omega_step * (first_bin_ + b);
        const double tr = gr[b] * pr - gi[b] * pi, ti = gr[b] * pi + gi[b] * pr;
        s0 += tr;
        s1 += omega * ti;
        s2 += omega * omega * tr;
        const double next_r = pr * rr - pi * ri;
        pi = pr * ri + pi * rr;
        pr = next_r;
      }
      out.value += s0;
      out.first += -tau1 * s1;
      out.second += -(tau2 * s1 + tau1 * tau1 * s2);
    }
    return out;
  }

  // Newton's method on P from grid point g (started at the parabola through its neighbours),
  // each step bounded by the grid step. When it does not converge to an interior maximum (near
  // end-fire the grid is coarse in delay and P is flat in theta), a golden-section search on the
  // exact P over the azimuths within one sample of delay of g (widest pair) takes over.
  // Returns (azimuth, P).
  std::pair<double, double> refine(const Sums& sums, const std::vector<double>& coarse, size_t g) const {
    const double step = options_.coarse_step_deg * M_PI / 180.0;
    const double range_lo = options_.azimuth_min_deg * M_PI / 180.0,
                 range_hi = options_.azimuth_max_deg * M_PI / 180.0;
    const double lo = std::max(range_lo, grid_rad_[g] - 4 * step);
    const double hi = std::min(range_hi, grid_rad_[g] + 4 * step);
    double azimuth = grid_rad_[g];
    if (g > 0 && g + 1 < coarse.size()) {
      const double curvature = coarse[g - 1] - 2 * coarse[g] + coarse[g + 1];
      if (curvature < 0)
        azimuth += step * std::clamp(0.5 * (coarse[g - 1] - coarse[g + 1]) / curvature, -0.5, 0.5);
    }
    Response r = response(sums, azimuth);
    bool converged = false;
    for (int iteration = 0; iteration < 12 && !converged; ++iteration) {
      if (!(r.second < 0)) break;  // not concave here: leave it to the bracketed search
      const double delta = std::clamp(-r.first / r.second, -step, step);
      const double next = std::clamp(azimuth + delta, lo, hi);
      const Response trial = response(sums, next);
      if (trial.value < r.value - 1e-9 * std::abs(r.value)) break;  // overshoot: bracketed search
      converged = std::abs(next - azimuth) < 2e-6;                  // 1e-4 deg
      azimuth = next;
      r = trial;
    }
    const bool interior = azimuth > lo + 1e-9 && azimuth < hi - 1e-9;
    if (converged && r.second < 0 && (interior || azimuth <= range_lo + 1e-9 || azimuth >= range_hi - 1e-9))
      return {azimuth, r.value};
    // Bracket: grid azimuths whose widest-pair lag is within one sample of g's.
    const size_t stride = pairs_.size(), widest = widest_pair_;
    const double lag_g = grid_lag_[g * stride + widest];
    size_t first = g, last = g;
    while (first > 0 && std::abs(grid_lag_[(first - 1) * stride + widest] - lag_g) <= 1.0) --first;
    while (last + 1 < grid_rad_.size() && std::abs(grid_lag_[(last + 1) * stride + widest] - lag_g) <= 1.0)
      ++last;
    double a = first > 0 ? grid_rad_[first - 1] : grid_rad_[first];
    double b = last + 1 < grid_rad_.size() ? grid_rad_[last + 1] : grid_rad_[last];
    const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - ratio * (b - a), x2 = a + ratio * (b - a);
    double f1 = response(sums, x1).value, f2 = response(sums, x2).value;
    while (b - a > 2e-5) {  // about 1e-3 deg
      if (f1 < f2) {
        a = x1, x1 = x2, f1 = f2, x2 = a + ratio * (b - a), f2 = response(sums, x2).value;
      } else {
        b = x2, x2 = x1, f2 = f1, x1 = b - ratio * (b - a), f1 = response(sums, x1).value;
      }
    }
    const double best = 0.5 * (a + b);
    const double value = response(sums, best).value;
    return value >= r.value ? std::pair{best, value} : std::pair{azimuth, r.value};
  }

  MicArray array_;
  SrpPhatOptions options_;
  int first_bin_ = 0, last_bin_ = 0, bins_ = 0, coarse_size_ = 0;
  std::vector<float> window_;
  std::vector<Pair> pairs_;
  cv::Mat frame_, spectra_, coarse_ccs_, coarse_corr_;
  detail::RowDftPlan frame_dft_;          // frame_ -> spectra_, planned once
  std::vector<float> unit_re_, unit_im_;  ///< X / |X| per channel and bin
  std::vector<float> power_, recent_power_, onset_mask_;
  std::vector<double> onset_re_, onset_im_, all_re_, all_im_;  ///< summed G per pair and bin
  // The block's frames for the noise-aware weighting: power (frames x bins), X / |X| (frames x
  // channels x bins).
  std::vector<float> block_power_, block_re_, block_im_, noise_, column_, weights_, recent_signal_;
  std::vector<float> magnitude_, block_magnitude_;  ///< |X| per channel and bin (coherence weighting)
  std::vector<double> noisy_re_, noisy_im_, column_snr_;
  // Coherence weighting: smoothed cross-spectra (pairs x bins), auto-spectra (channels x bins), and
  // the diffuse-field coherence of each pair (pairs x bins).
  std::vector<float> cross_re_, cross_im_, auto_power_;
  std::vector<double> diffuse_coherence_;
  std::vector<int> active_;
  int block_frames_ = 0;
  bool block_valid_ = true;  ///< false after decay() until clear(): frames no longer all count 1
  std::vector<double> grid_rad_, grid_lag_;
  size_t widest_pair_ = 0;
  int frames_ = 0, frames_seen_ = 0;
  double frames_weight_ = 0, onset_count_ = 0;  ///< counts, fractional after decay()
};

}  // namespace rigsense::audio
