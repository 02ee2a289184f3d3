#pragma once
// Live direction of arrival: push buffers as they come (any length), get an estimate every
// `frames_per_estimate` frames (1: per frame; (0.5 s - frame) / hop + 1: half-second blocks).
// The direct-path (onset) history carries over from one estimate to the next, so per-frame
// estimates keep the precedence weighting of srp_phat.hpp, and the cross-spectra fade with time
// constant `history_s` instead of being cleared (0: each estimate stands alone): one 32 ms frame
// is too little speech for a stable direction on its own.
#include <cmath>
#include <vector>

#include "rigsense/audio/doa.hpp"
#include "rigsense/audio/frame_source.hpp"

namespace rigsense::audio {

class StreamingDoa {
 public:
  StreamingDoa(const MicArray& array, const DoaOptions& options = {}, int frames_per_estimate = 1,
               double history_s = 0.1)
      : options_((options.check(), options)),
        srp_(array, options.srp),
        source_(array.channels(), options.srp.frame_length, options.srp.hop_length),
        frames_per_estimate_(frames_per_estimate) {
    require(frames_per_estimate >= 1, "frames_per_estimate", "must be >= 1, got ", frames_per_estimate);
    require(std::isfinite(history_s) && history_s >= 0, "history_s", "must be >= 0, got ", history_s);
    const double estimate_s = double(frames_per_estimate) * options.srp.hop_length / array.sample_rate_hz;
    memory_ = history_s > 0 ? std::exp(-estimate_s / history_s) : 0.0;
  }

  /// Appends `frames` interleaved samples; returns the estimates completed by them, in order
  /// (each with time_s = the stream time of the end of its last frame). Silent stretches give
  /// success=false estimates with status too_quiet.
  std::vector<DoaEstimate> push(const float* interleaved, size_t frames) {
    detail::require_block(interleaved, frames, srp_.array().channels(), srp_.array().sample_rate_hz,
                          srp_.array());
    source_.push(interleaved, frames);
    std::vector<DoaEstimate> out;
    const size_t n = size_t(options_.srp.frame_length);
    while (source_.ready()) {
      const float* frame = source_.peek();
      // Gate and count clipping frame by frame, then locate once per estimate.
      accumulate_gated_frame(frame, n);
      const double end_s =
          double(source_.frame_start_sample() + (long long)(n)) / srp_.array().sample_rate_hz;
      source_.pop();
      if (++frames_in_estimate_ < frames_per_estimate_) continue;
      current_.clipped_fraction = clipped_ / double(samples_);
      finish_estimate(srp_, n, options_, current_);
      current_.time_s = end_s;
      out.push_back(current_);
      current_ = DoaEstimate{};
      if (memory_ > 0)
        srp_.decay(memory_);
      else
        srp_.clear();
      frames_in_estimate_ = 0;
      clipped_ = 0;
      samples_ = 0;
    }
    return out;
  }

  void reset() {
    srp_.reset();
    source_ = FrameSource(srp_.array().channels(), options_.srp.frame_length, options_.srp.hop_length);
    current_ = DoaEstimate{};
    frames_in_estimate_ = 0;
    clipped_ = 0;
    samples_ = 0;
  }

 private:
  void accumulate_gated_frame(const float* frame, size_t n) {
    const int channels = srp_.array().channels();
    for (size_t i = 0; i < n * size_t(channels); ++i) clipped_ += std::abs(frame[i]) >= options_.clip_level;
    samples_ += n * size_t(channels);
    const double level = detail::rms_dbfs(frame, n, channels);
    current_.rms_dbfs = std::max(current_.rms_dbfs, level);
    if (level < options_.min_rms_dbfs) return;
    srp_.add_frame(frame, size_t(channels));
    ++current_.frames_used;
  }

  DoaOptions options_;
  SrpPhat srp_;
  FrameSource source_;
  int frames_per_estimate_;
  double memory_ = 0;
  int frames_in_estimate_ = 0;
  DoaEstimate current_;
  double clipped_ = 0;
  size_t samples_ = 0;
};

}  // namespace rigsense::audio
