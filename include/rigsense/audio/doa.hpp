#pragma once
// Direction of arrival of the loudest sound, block-wise (e.g. 0.5 s) or per frame from a live
// stream, with the gating the seed asks for ("the loudest sound higher than a threshold"):
//   - frames quieter than `min_rms_dbfs` are skipped; a block with none left is success=false
//     (status too_quiet), so no direction is ever invented from silence;
//   - clipped blocks (more than `max_clipped_fraction` samples at full scale) are success=false;
//   - NaN / infinite samples, a channel count that does not match the array, or a sample rate
//     other than the array's are bad input: InvalidArgument.
// The direction itself is SRP-PHAT (srp_phat.hpp); azimuth positive towards +x of the array
// frame (the user's right for the Kinect, like the SDK's SoundSourceAngle).
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "rigsense/audio/mic_array.hpp"
#include "rigsense/audio/srp_phat.hpp"
#include "rigsense/core/errors.hpp"

namespace rigsense::audio {

struct DoaOptions {
  SrpPhatOptions srp;
  double min_rms_dbfs = -60.0;         ///< energy gate per frame (mean over channels, re full scale 1.0)
  double clip_level = 0.999;           ///< |sample| at or above this counts as clipped
  double max_clipped_fraction = 0.01;  ///< more clipped samples than this: success=false

  void check(const char* argument = "doa_options") const {
    srp.check(argument);
    require(std::isfinite(min_rms_dbfs) && min_rms_dbfs <= 0, argument, "min_rms_dbfs must be <= 0, got ",
            min_rms_dbfs);
    require(clip_level > 0 && clip_level <= 1, argument, "clip_level must be in (0, 1], got ", clip_level);
    require(max_clipped_fraction >= 0 && max_clipped_fraction <= 1, argument,
            "max_clipped_fraction must be in [0, 1], got ", max_clipped_fraction);
  }
};

enum class DoaStatus { ok, too_short, too_quiet, clipped };

inline const char* to_string(DoaStatus status) {
  switch (status) {
    case DoaStatus::ok:
      return "ok";
    case DoaStatus::too_short:
      return "too_short";
    case DoaStatus::too_quiet:
      return "too_quiet";
    case DoaStatus::clipped:
      return "clipped";
  }
  return "unknown";
}

struct DoaEstimate {
  bool success = false;
  DoaStatus status = DoaStatus::too_short;
  double azimuth_rad = std::numeric_limits<double>::quiet_NaN();
  double azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  double confidence = 0;  ///< in [0, 1], 0 when !success
  double coherence = 0;   ///< steered PHAT coherence at the peak (srp_phat.hpp)
  double rms_dbfs = -std::numeric_limits<double>::infinity();  ///< loudest frame
  double clipped_fraction = 0;
  int frames_used = 0;  ///< frames above the energy gate
  double time_s = 0;    ///< stream time of the end of the block (streaming only)
};

namespace detail {
inline double rms_dbfs(const float* interleaved, size_t frames, int channels) {
  double sum = 0;
  const size_t count = frames * size_t(channels);
  for (size_t i = 0; i < count; ++i) sum += double(interleaved[i]) * interleaved[i];
  const double mean = count ? sum / double(count) : 0.0;
  return mean > 0 ? 10.0 * std::log10(mean) : -std::numeric_limits<double>::infinity();
}

inline void require_block(const float* interleaved, size_t frames, int channels, double sample_rate_hz,
                          const MicArray& array) {
  require(channels == array.channels(), "samples", "has ", channels, " channel(s) but the array '",
          array.name, "' has ", array.channels(), " microphones");
  require(sample_rate_hz == array.sample_rate_hz, "sample_rate_hz", "is ", sample_rate_hz,
          " Hz but the array '", array.name, "' is sampled at ", array.sample_rate_hz,
          " Hz (resample first)");
  require(frames == 0 || interleaved != nullptr, "samples", "is null");
  const size_t count = frames * size_t(channels);
  for (size_t i = 0; i < count; ++i) {
    if (!std::isfinite(interleaved[i]))
      require(false, "samples", "contains a non-finite value (NaN or inf) at frame ", i / size_t(channels),
              ", channel ", i % size_t(channels));
  }
}
}  // namespace detail

/// Adds the frames of a block above the energy gate to `srp` and fills the gating fields of
/// `estimate`; the caller then calls locate(). Shared by the block and streaming estimators.
inline void accumulate_gated(SrpPhat& srp, const float* interleaved, size_t frames, const DoaOptions& options,
                             DoaEstimate& estimate) {
  const int channels = srp.array().channels();
  const size_t n = size_t(options.srp.frame_length), hop = size_t(options.srp.hop_length);
  size_t clipped = 0;
  const size_t count = frames * size_t(channels);
  for (size_t i = 0; i < count; ++i) clipped += std::abs(interleaved[i]) >= options.clip_level;
  estimate.clipped_fraction = count ? double(clipped) / double(count) : 0.0;
  for (size_t start = 0; start + n <= frames; start += hop) {
    const float* frame = interleaved + start * size_t(channels);
    const double level = detail::rms_dbfs(frame, n, channels);
    estimate.rms_dbfs = std::max(estimate.rms_dbfs, level);
    if (level < options.min_rms_dbfs) continue;
    srp.add_frame(frame, size_t(channels));
    ++estimate.frames_used;
  }
}

inline void finish_estimate(SrpPhat& srp, size_t frames, const DoaOptions& options, DoaEstimate& estimate) {
  estimate.success = false;
  if (frames < size_t(options.srp.frame_length)) {
    estimate.status = DoaStatus::too_short;
  } else if (estimate.clipped_fraction > options.max_clipped_fraction) {
    estimate.status = DoaStatus::clipped;
  } else if (estimate.frames_used == 0) {
    estimate.status = DoaStatus::too_quiet;
  } else {
    const SrpPeak peak = srp.locate();
    estimate.success = peak.success;
    estimate.status = DoaStatus::ok;
    estimate.azimuth_rad = peak.azimuth_rad;
    estimate.azimuth_deg = peak.azimuth_rad * 180.0 / M_PI;
    estimate.confidence = peak.confidence;
    estimate.coherence = peak.coherence;
  }
}

/// Direction of the loudest sound in one block of `frames` x `channels` interleaved samples.
/// Reuse an SrpPhat (the overload below) when estimating many blocks: it holds the FFT plans.
inline DoaEstimate estimate_doa(SrpPhat& srp, const float* interleaved, size_t frames, int channels,
                                double sample_rate_hz, const DoaOptions& options = {}) {
  detail::require_block(interleaved, frames, channels, sample_rate_hz, srp.array());
  srp.reset();
  DoaEstimate estimate;
  accumulate_gated(srp, interleaved, frames, options, estimate);
  finish_estimate(srp, frames, options, estimate);
  return estimate;
}

inline DoaEstimate estimate_doa(const float* interleaved, size_t frames, int channels, double sample_rate_hz,
                                const MicArray& array, const DoaOptions& options = {}) {
  options.check();
  array.check();
  SrpPhat srp(array, options.srp);
  return estimate_doa(srp, interleaved, frames, channels, sample_rate_hz, options);
}

/// Confidence-weighted exponential smoothing of successive estimates:
///   W_k = a W_{k-1} + c_k,  S_k = a S_{k-1} + c_k theta_k,  theta = S / W,  a = exp(-dt / time_constant)
/// and a smoothed confidence that decays towards 0 through failed (silent) estimates.
class DoaSmoother {
 public:
  explicit DoaSmoother(double time_constant_s = 1.0) : time_constant_s_(time_constant_s) {
    require(std::isfinite(time_constant_s) && time_constant_s > 0, "time_constant_s",
            "must be positive, got ", time_constant_s);
  }

  /// Folds in `estimate` observed at `time_s` (seconds, non-decreasing); returns the smoothed one.
  DoaEstimate update(const DoaEstimate& estimate, double time_s) {
    require(std::isfinite(time_s), "time_s", "must be finite, got ", time_s);
    const double dt = has_time_ ? std::max(0.0, time_s - last_time_s_) : 0.0;
    const double decay = std::exp(-dt / time_constant_s_);
    has_time_ = true;
    last_time_s_ = time_s;
    weight_ *= decay;
    weighted_azimuth_ *= decay;
    const double c = estimate.success ? estimate.confidence : 0.0;
    if (estimate.success && c > 0) {
      weight_ += c;
      weighted_azimuth_ += c * estimate.azimuth_rad;
    }
    // The first estimate seeds the confidence; later ones move it at the same rate as the angle.
    confidence_ = has_estimate_ ? decay * confidence_ + (1 - decay) * c : c;
    has_estimate_ = has_estimate_ || (estimate.success && c > 0);
    DoaEstimate out = estimate;
    out.time_s = time_s;
    out.success = weight_ > 1e-9;
    out.status = out.success ? DoaStatus::ok : estimate.status;
    out.azimuth_rad = out.success ? weighted_azimuth_ / weight_ : std::numeric_limits<double>::quiet_NaN();
    out.azimuth_deg = out.azimuth_rad * 180.0 / M_PI;
    out.confidence = out.success ? std::clamp(confidence_, 0.0, 1.0) : 0.0;
    return out;
  }

  void reset() { *this = DoaSmoother(time_constant_s_); }

 private:
  double time_constant_s_;
  double weight_ = 0, weighted_azimuth_ = 0, confidence_ = 0, last_time_s_ = 0;
  bool has_time_ = false, has_estimate_ = false;
};

}  // namespace rigsense::audio
