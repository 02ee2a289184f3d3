#pragma once
// Hand waving (report 001 F20 identifyTrajectory: waving / not waving) from the hand's trajectory
// relative to its shoulder, in the body frame (features.hpp): the lateral and the vertical
// coordinate of hand - shoulder are each cut into legs by a zig-zag (a turning point is an
// extreme followed by a reversal of at least `amplitude_m`). A leg is a wave stroke when it passes
// is_stroke() (wave_stroke.hpp): it lasts between `min_leg_s` and `max_leg_s` (the frequency
// band), the hand rises `raised_margin_m` above the shoulder in it ("arms above the shoulder and
// moving left and right", report 001 §3.2) and stays above the elbow (`elbow_margin_m`), the hand
// moves in the frontal plane (`max_depth_ratio`: not hammering, punching or throwing) along the
// leg's axis rather than across it (`max_cross_ratio`: not drawing), and a lateral leg does not end
// with the hands together (`clap_distance_m`: not clapping). `min_legs` consecutive strokes on one
// hand and one axis make a wave (4 = two cycles).
//
// detect_waving() sees the whole sequence and marks every frame of a wave, from its first turning
// point to its last. WaveDetector is the causal, streaming version: it says "waving" from the
// moment the min_legs-th stroke is confirmed until the current leg outlasts max_leg_s.
#include <algorithm>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "rigsense/body/features.hpp"
#include "rigsense/body/wave_options.hpp"
#include "rigsense/body/wave_stroke.hpp"

namespace rigsense::body {

/// Streaming zig-zag: confirms an extreme once the signal has come back from it by `amplitude`.
class ZigZag {
 public:
  explicit ZigZag(double amplitude) : amplitude_(amplitude) {}

  /// Feeds one sample; returns the turning point it confirms, if any.
  std::optional<TurningPoint> push(int index, double time_s, double value) {
    const TurningPoint sample{index, time_s, value};
    if (!started_) {
      high_ = low_ = extreme_ = sample;
      started_ = true;
      return std::nullopt;
    }
    if (direction_ == 0) {
      if (value > high_.value) high_ = sample;
      if (value < low_.value) low_ = sample;
      if (high_.value - value >= amplitude_) return turn(-1, sample, high_);
      if (value - low_.value >= amplitude_) return turn(+1, sample, low_);
      return std::nullopt;
    }
    if ((direction_ > 0 && value > extreme_.value) || (direction_ < 0 && value < extreme_.value)) {
      extreme_ = sample;
      return std::nullopt;
    }
    if (std::abs(extreme_.value - value) >= amplitude_) return turn(-direction_, sample, extreme_);
    return std::nullopt;
  }
  /// The extreme of the leg in progress (not yet confirmed), if a direction is known.
  std::optional<TurningPoint> pending() const {
    if (direction_ == 0) return std::nullopt;
    return extreme_;
  }

 private:
  TurningPoint turn(int direction, const TurningPoint& sample, const TurningPoint& confirmed) {
    direction_ = direction;
    extreme_ = sample;
    return confirmed;
  }
  double amplitude_;
  bool started_ = false;
  int direction_ = 0;
  TurningPoint high_{}, low_{}, extreme_{};
};

/// The hand relative to its shoulder in the body frame: (lateral, vertical); nullopt if unusable.
inline std::optional<Eigen::Vector2d> hand_offset(const Skeleton& s, bool left, const Eigen::Vector3d& up) {
  const Joint hand = left ? Joint::hand_left : Joint::hand_right;
  const Joint shoulder = left ? Joint::shoulder_left : Joint::shoulder_right;
  if (!s.usable(hand) || !s.usable(shoulder)) return std::nullopt;
  const auto frame = body_frame(s, up);
  if (!frame) return std::nullopt;
  const Eigen::Vector3d offset = frame->axes.transpose() * (s.position(hand) - s.position(shoulder));
  return Eigen::Vector2d(offset.x(), offset.y());
}

struct WaveResult {
  std::vector<std::uint8_t> waving;  ///< per input frame: 1 where a hand is waving
  int frames_without_hands = 0;      ///< frames whose hands/shoulders were not usable
  int out_of_order_frames = 0;       ///< frames whose timestamp went backwards (skipped)
  int waves = 0;                     ///< runs of strokes found (per hand and axis)
};

/// Marks the frames of every wave in a time-ordered sequence (whole-sequence, non-causal).
inline WaveResult detect_waving(const std::vector<Skeleton>& frames, const WaveOptions& options = {}) {
  options.check();
  WaveResult result;
  const int n = int(frames.size());
  result.waving.assign(std::size_t(n), 0);
  // Each hand's samples, from the frames that are in time order (the others are skipped).
  std::array<std::vector<WaveSample>, 2> samples;
  double last_time = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const Skeleton& s = frames[std::size_t(i)];
    if (!std::isfinite(s.timestamp_s) || s.timestamp_s < last_time) {
      ++result.out_of_order_frames;
      continue;
    }
    last_time = s.timestamp_s;
    bool any = false;
    for (int hand = 0; hand < 2; ++hand) {
      if (const auto sample = wave_sample(s, hand == 0, i, options.up)) {
        samples[std::size_t(hand)].push_back(*sample);
        any = true;
      }
    }
    if (!any) ++result.frames_without_hands;
  }
  for (int hand = 0; hand < 2; ++hand) {
    const std::vector<WaveSample>& mine = samples[std::size_t(hand)];
    for (const WaveChannel& channel : wave_channels(options)) {
      ZigZag zigzag(channel.amplitude_m);
      std::vector<TurningPoint> turns;
      for (const WaveSample& s : mine) {
        if (const auto turn = zigzag.push(s.index, s.time_s, s.offset_m[channel.axis]))
          turns.push_back(*turn);
      }
      if (const auto last = zigzag.pending()) turns.push_back(*last);
      auto stroke = [&](const TurningPoint& a, const TurningPoint& b) {
        auto by_index = [](const WaveSample& s, int index) { return s.index < index; };
        const auto first = std::lower_bound(mine.begin(), mine.end(), a.index, by_index);
        const auto last = std::lower_bound(first, mine.end(), b.index + 1, by_index);
        return is_stroke(a, b, channel, first, last, options);
      };
      std::size_t k = 0;
      while (k + 1 < turns.size()) {
        if (!stroke(turns[k], turns[k + 1])) {
          ++k;
          continue;
        }
        std::size_t end = k + 1;
        while (end + 1 < turns.size() && stroke(turns[end], turns[end + 1])) ++end;
        if (int(end - k) >= options.min_legs) {
          ++result.waves;
          for (int i = turns[k].index; i <= turns[end].index; ++i) result.waving[std::size_t(i)] = 1;
        }
        k = end;
      }
    }
  }
  return result;
}

/// Causal waving detector for a live stream (one body).
class WaveDetector {
 public:
  explicit WaveDetector(const WaveOptions& options = {}) : options_((options.check(), options)) { reset(); }

  /// Feeds the next skeleton; returns whether a hand is waving now. A frame whose timestamp goes
  /// backwards is skipped (counted in out_of_order_frames()) and returns the previous answer.
  bool push(const Skeleton& s) {
    if (!std::isfinite(s.timestamp_s) || s.timestamp_s < last_time_s_) {
      ++out_of_order_frames_;
      return waving_;
    }
    last_time_s_ = s.timestamp_s;
    bool waving = false;
    for (int hand = 0; hand < 2; ++hand) {
      const auto sample = wave_sample(s, hand == 0, index_, options_.up);
      for (std::size_t k = 0; k < kinds_.size(); ++k) {
        Channel& c = channels_[hand * kinds_.size() + k];
        if (sample) {
          c.samples.push_back(*sample);
          const double value = sample->offset_m[kinds_[k].axis];
          if (const auto turn = c.zigzag.push(index_, s.timestamp_s, value)) close_leg(c, kinds_[k], *turn);
        }
        waving = waving || (c.strokes >= options_.min_legs && c.last_turn &&
                            s.timestamp_s - c.last_turn->time_s <= options_.max_leg_s);
      }
    }
    ++index_;
    waving_ = waving;
    return waving;
  }
  bool waving() const { return waving_; }
  int out_of_order_frames() const { return out_of_order_frames_; }
  void reset() {
    kinds_ = wave_channels(options_);
    channels_.clear();
    for (int hand = 0; hand < 2; ++hand) {
      for (const WaveChannel& kind : kinds_)
        channels_.push_back(Channel{ZigZag(kind.amplitude_m), {}, std::nullopt, 0});
    }
    waving_ = false;
    index_ = 0;
    last_time_s_ = -std::numeric_limits<double>::infinity();
  }

 private:
  struct Channel {
    ZigZag zigzag;
    std::deque<WaveSample> samples;  ///< this hand's samples since the last turning point
    std::optional<TurningPoint> last_turn;
    int strokes;  ///< consecutive strokes ending at last_turn
  };
  void close_leg(Channel& c, const WaveChannel& kind, const TurningPoint& turn) {
    const bool stroke =
        c.last_turn && is_stroke(*c.last_turn, turn, kind, c.samples.begin(), c.samples.end(), options_);
    c.strokes = stroke ? c.strokes + 1 : 0;
    c.last_turn = turn;
    while (!c.samples.empty() && c.samples.front().index < turn.index) c.samples.pop_front();
  }
  WaveOptions options_;
  std::vector<WaveChannel> kinds_;  ///< the zig-zags of one hand (wave_channels)
  std::vector<Channel> channels_;   ///< per hand (left first), per kind
  bool waving_ = false;
  int index_ = 0;
  double last_time_s_ = 0;
  int out_of_order_frames_ = 0;
};

}  // namespace rigsense::body
