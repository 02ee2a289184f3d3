#pragma once
// Hand waving (report 001 F20 identifyTrajectory: waving / not waving) from the hand's trajectory
// relative to its shoulder, in the body frame (features.hpp): the lateral and the vertical
// coordinate of hand - shoulder are each cut into legs by a zig-zag (a turning point is an
// extreme followed by a reversal of at least `amplitude_m`). A leg is a wave stroke when it lasts
// at most `max_leg_s` and the hand is raised above the shoulder by `raised_margin_m` somewhere in
// it ("arms above the shoulder and moving left and right", report 001 §3.2). `min_legs`
// consecutive strokes on one hand and one axis make a wave; clapping (hands below the shoulders),
// pushing and throwing (one stroke, not repeated) do not.
//
// detect_waving() sees the whole sequence and marks every frame of a wave, from its first turning
// point to its last. WaveDetector is the causal, streaming version: it says "waving" from the
// moment the min_legs-th stroke is confirmed until the current leg outlasts max_leg_s.
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "rigsense/body/features.hpp"

namespace rigsense::body {

struct WaveOptions {
  double amplitude_m = 0.30;      ///< smallest reversal that ends a leg
  int min_legs = 3;               ///< consecutive strokes that make a wave (3 = one and a half cycles)
  double max_leg_s = 1.2;         ///< a slower leg is not a stroke
  double raised_margin_m = 0.15;  ///< the hand must rise this far above its shoulder in each stroke
  Eigen::Vector3d up = default_up();

  void check() const {
    require(std::isfinite(amplitude_m) && amplitude_m > 0, "amplitude_m", "must be > 0, got ", amplitude_m);
    require(min_legs >= 1, "min_legs", "must be >= 1, got ", min_legs);
    require(std::isfinite(max_leg_s) && max_leg_s > 0, "max_leg_s", "must be > 0, got ", max_leg_s);
    require(std::isfinite(raised_margin_m), "raised_margin_m", "must be finite, got ", raised_margin_m);
    require(up.allFinite() && up.norm() > 1e-9, "up", "must be a finite non-zero vector");
  }
};

struct TurningPoint {
  int index;  ///< sample index (frame of the sequence)
  double time_s;
  double value;
};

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
  // Which frames feed the trajectories: usable and in time order.
  std::vector<std::array<std::optional<Eigen::Vector2d>, 2>> offsets(static_cast<std::size_t>(n));
  double last_time = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const Skeleton& s = frames[std::size_t(i)];
    if (!std::isfinite(s.timestamp_s) || s.timestamp_s < last_time) {
      ++result.out_of_order_frames;
      continue;
    }
    last_time = s.timestamp_s;
    offsets[std::size_t(i)] = {hand_offset(s, true, options.up), hand_offset(s, false, options.up)};
    if (!offsets[std::size_t(i)][0] && !offsets[std::size_t(i)][1]) ++result.frames_without_hands;
  }
  for (int hand = 0; hand < 2; ++hand) {
    for (int axis = 0; axis < 2; ++axis) {
      ZigZag zigzag(options.amplitude_m);
      std::vector<TurningPoint> turns;
      for (int i = 0; i < n; ++i) {
        const auto& offset = offsets[std::size_t(i)][std::size_t(hand)];
        if (!offset) continue;
        if (const auto turn = zigzag.push(i, frames[std::size_t(i)].timestamp_s, (*offset)[axis])) {
          turns.push_back(*turn);
        }
      }
      if (const auto last = zigzag.pending()) turns.push_back(*last);
      // A leg [a, b] is a stroke when short enough and the hand rises above the shoulder in it.
      auto stroke = [&](const TurningPoint& a, const TurningPoint& b) {
        if (b.time_s - a.time_s > options.max_leg_s) return false;
        for (int i = a.index; i <= b.index; ++i) {
          const auto& offset = offsets[std::size_t(i)][std::size_t(hand)];
          if (offset && offset->y() >= options.raised_margin_m) return true;
        }
        return false;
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
      const auto offset = hand_offset(s, hand == 0, options_.up);
      for (int axis = 0; axis < 2; ++axis) {
        Channel& c = channels_[std::size_t(2 * hand + axis)];
        if (offset) {
          c.heights.emplace_back(index_, offset->y());
          if (const auto turn = c.zigzag.push(index_, s.timestamp_s, (*offset)[axis])) close_leg(c, *turn);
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
    channels_.assign(4, Channel{ZigZag(options_.amplitude_m), {}, std::nullopt, 0});
    waving_ = false;
    index_ = 0;
    last_time_s_ = -std::numeric_limits<double>::infinity();
  }

 private:
  struct Channel {
    ZigZag zigzag;
    std::deque<std::pair<int, double>> heights;  ///< (index, hand height above shoulder) since last turn
    std::optional<TurningPoint> last_turn;
    int strokes;  ///< consecutive strokes ending at last_turn
  };
  void close_leg(Channel& c, const TurningPoint& turn) {
    bool raised = false;
    for (const auto& [index, height] : c.heights) {
      if (index <= turn.index && height >= options_.raised_margin_m) raised = true;
    }
    const bool stroke = c.last_turn && turn.time_s - c.last_turn->time_s <= options_.max_leg_s && raised;
    c.strokes = stroke ? c.strokes + 1 : 0;
    c.last_turn = turn;
    while (!c.heights.empty() && c.heights.front().first < turn.index) c.heights.pop_front();
  }
  WaveOptions options_;
  std::vector<Channel> channels_;
  bool waving_ = false;
  int index_ = 0;
  double last_time_s_ = 0;
  int out_of_order_frames_ = 0;
};

}  // namespace rigsense::body
