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
  SrpPhat(const MicArray& array, const SrpPhatOptions& options = {});

  const MicArray& array() const { return array_; }
  const SrpPhatOptions& options() const { return options_; }
  int pair_count() const { return int(pairs_.size()); }

  /// Adds one frame: `frame_length` samples of every channel, interleaved with `stride` floats
  /// between frames (stride = channels for an (N, C) block).
  void add_frame(const float* interleaved, size_t stride);

  /// Adds every full frame of an (N, C) interleaved block, `hop_length` apart.
  void add_block(const float* interleaved, size_t frames);

  int frames() const { return frames_; }

  /// Scales the accumulated cross-spectra by `factor` in [0, 1] (exponential forgetting for
  /// per-frame streaming estimates: each keeps a short, fading history).
  void decay(double factor);

  /// Forgets the accumulated cross-spectra (the onset history stays: streaming keeps it).
  void clear();
  /// clear() and forget the onset history too (a new, unrelated recording).
  void reset();

  /// The maximum of P over [azimuth_min, azimuth_max] from the frames added since clear().
  SrpPeak locate();

  /// The exact steered response P(azimuth) of the frames since clear() (all bins, unweighted).
  double steered_response(double azimuth_rad) const;

  /// Time difference of arrival t_i - t_j of pair p (seconds) under the options' wave model.
  double tau_s(size_t p, double azimuth_rad) const { return delay(p, azimuth_rad).tau; }

 private:
  static constexpr int kMinBufferedFrames = 8;    ///< fewer: no reliable percentile, plain path
  static constexpr int kMaxBufferedFrames = 512;  ///< about 4 s at hop 128; longer: plain path

  void release_block();

  // N(f) of the buffered block into noise_, and the median over bins of 10 log10(mean_t power / N).
  double block_snr_db();

  // The noise-aware weighted sums of the buffered block (noise_ from block_snr_db()) into
  // noisy_re_/noisy_im_ (header comment); returns (sum of the weights, whether the onset mask was used).
  std::pair<double, bool> noise_weighted_sums();

  // S <- keep S + add |X|^2 and S <- keep S + add X_a X_b* (X = m u), as free functions with
  // restrict-qualified arguments so that the compiler vectorises them.
  static void smooth_auto(size_t n, float keep, float add, const float* __restrict magnitude,
                          float* __restrict power);
  static void smooth_cross(size_t n, float keep, float add, const float* __restrict ar,
                           const float* __restrict ai, const float* __restrict ma, const float* __restrict br,
                           const float* __restrict bi, const float* __restrict mb, float* __restrict cr,
                           float* __restrict ci);

  bool coherence_weighted() const { return options_.coherence_memory > 0; }

  // CDR / (1 + CDR) of pair p at bin b from the smoothed spectra of noise_weighted_sums(): the
  // coherence Gx = S_ij / sqrt(S_ii S_jj) and the DOA-independent estimator of Schwarz &
  // Kellermann 2015 (their "proposed 3") with the pair's diffuse coherence Gn, r = Re Gx:
  //   CDR = (Gn r - |Gx|^2 - sqrt(Gn^2 r^2 - Gn^2 |Gx|^2 + Gn^2 - 2 Gn r + |Gx|^2)) / (|Gx|^2 - 1),
  // clipped at 0, |Gx| limited to 1 - 1e-10.
  double coherent_weight(size_t p, size_t b) const;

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
  Delay delay(size_t p, double azimuth_rad) const;

  // P on the coarse grid from the inverse FFT of each pair's summed
  // cross-spectrum, read with linear interpolation; one call of cv::dft for all pairs of all
  // `sets` (its set-up cost dominates at this size). The unscaled inverse FFT of a one-sided
  // spectrum is 2 Re{sum}: halved here so it reads P.
  std::vector<std::vector<double>> coarse_responses(std::initializer_list<Sums> sets);

  // P, P' and P'' at `azimuth_rad` with phasors by recurrence over the bins (exact, no grid):
  //   P'  = -sum_ij tau'_ij Im S1_ij,  P'' = -sum_ij (tau''_ij Im S1_ij + tau'_ij^2 Re S2_ij),
  //   S_q = sum_f w_f^q G_ij(f) exp(j w_f tau_ij),  w_f = 2 pi f.
  // Complex arithmetic is spelled out: std::complex products call __muldc3 without -ffast-math.
  Response response(const Sums& sums, double azimuth_rad) const;

  // Newton's method on P from grid point g (started at the parabola through its neighbours),
  // each step bounded by the grid step. When it does not converge to an interior maximum (near
  // end-fire the grid is coarse in delay and P is flat in theta), a golden-section search on the
  // exact P over the azimuths within one sample of delay of g (widest pair) takes over.
  // Returns (azimuth, P).
  std::pair<double, double> refine(const Sums& sums, const std::vector<double>& coarse, size_t g) const;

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
