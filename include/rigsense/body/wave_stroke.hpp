#pragma once
// What one leg of the waving zig-zag must look like to be a stroke (wave.hpp). One function for
// the whole-sequence and the streaming detector, so that both apply the same rule to the same
// samples: those from the leg's first turning point to its last, both included.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "rigsense/body/features.hpp"
#include "rigsense/body/wave_options.hpp"

namespace rigsense::body {

/// One hand in one frame, in the body frame (features.hpp).
struct WaveSample {
  int index = 0;  ///< frame of the sequence
  double time_s = 0;
  Eigen::Vector3d offset_m;    ///< hand - its shoulder: (lateral, vertical, depth)
  double above_elbow_m = NAN;  ///< hand - elbow along up; NaN without the elbow
  double hands_apart_m = NAN;  ///< |hand_left - hand_right|; NaN without the other hand
};

/// The sample of one hand in `s`, or nullopt without the hand, its shoulder or a body frame.
inline std::optional<WaveSample> wave_sample(const Skeleton& s, bool left, int index,
                                             const Eigen::Vector3d& up) {
  const Joint hand = left ? Joint::hand_left : Joint::hand_right;
  const Joint shoulder = left ? Joint::shoulder_left : Joint::shoulder_right;
  const Joint elbow = left ? Joint::elbow_left : Joint::elbow_right;
  const Joint other = left ? Joint::hand_right : Joint::hand_left;
  if (!s.usable(hand) || !s.usable(shoulder)) return std::nullopt;
  const auto frame = body_frame(s, up);
  if (!frame) return std::nullopt;
  WaveSample sample;
  sample.index = index;
  sample.time_s = s.timestamp_s;
  sample.offset_m = frame->axes.transpose() * (s.position(hand) - s.position(shoulder));
  if (s.usable(elbow)) sample.above_elbow_m = frame->axes.col(1).dot(s.position(hand) - s.position(elbow));
  if (s.usable(other)) sample.hands_apart_m = (s.position(hand) - s.position(other)).norm();
  return sample;
}

struct TurningPoint {
  int index;  ///< sample index (frame of the sequence)
  double time_s;
  double value;
};

/// The zig-zags that cut a hand's trajectory into legs: the coordinate, the reversal, and whether
/// its legs are judged as forearm strokes.
struct WaveChannel {
  int axis;  ///< 0 lateral, 1 vertical
  bool forearm;
  double amplitude_m;
};

/// Per hand: lateral and vertical legs of `amplitude_m` (the original two), and lateral legs of
/// `forearm_amplitude_m` when it is on (vertical ones when `vertical_strokes`).
inline std::vector<WaveChannel> wave_channels(const WaveOptions& options) {
  std::vector<WaveChannel> channels{{0, false, options.amplitude_m}};
  if (options.vertical_strokes) channels.push_back({1, false, options.amplitude_m});
  if (options.forearm_amplitude_m > 0) channels.push_back({0, true, options.forearm_amplitude_m});
  return channels;
}

/// Whether the leg from turning point `a` to `b` of `channel` is a wave stroke. [first, last) are
/// the hand's samples in time order (those outside frames a.index .. b.index are ignored; frames
/// without the hand are simply absent).
template <typename Iterator>
bool is_stroke(const TurningPoint& a, const TurningPoint& b, const WaveChannel& channel, Iterator first,
               Iterator last, const WaveOptions& options) {
  const double duration_s = b.time_s - a.time_s;
  if (duration_s > options.max_leg_s || duration_s < options.min_leg_s) return false;
  const int axis = channel.axis;
  bool raised = false, forearm_raised = false, hands_meet = false;
  int elbow_samples = 0, above_elbow = 0, count = 0;
  // Ranges of the 3-frame running mean: a joint's noise (a few cm per frame) would otherwise
  // count as motion across the stroke.
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d high = -low, previous[2];
  for (Iterator it = first; it != last; ++it) {
    const WaveSample& s = *it;
    if (s.index < a.index || s.index > b.index) continue;
    raised = raised || s.offset_m.y() >= options.raised_margin_m;
    forearm_raised = forearm_raised || s.offset_m.y() >= options.forearm_raised_margin_m;
    if (!std::isnan(s.above_elbow_m)) {
      ++elbow_samples;
      above_elbow += s.above_elbow_m >= options.elbow_margin_m;
    }
    if (count >= 2) {
      const Eigen::Vector3d mean = (s.offset_m + previous[0] + previous[1]) / 3;
      low = low.cwiseMin(mean), high = high.cwiseMax(mean);
    }
    previous[count % 2] = s.offset_m;
    ++count;
    // Clapping: the hands meet where the lateral leg turns (a wave's hands pass each other).
    if (axis == 0 && s.index == b.index && s.hands_apart_m < options.clap_distance_m) hands_meet = true;
  }
  if (hands_meet) return false;
  if (count < 3) low.setZero(), high.setZero();  // too few frames to say more than the reversal
  const Eigen::Vector3d range = high - low;
  const double along = std::abs(b.value - a.value);
  if (range.z() > options.max_depth_ratio * along) return false;
  if (!channel.forearm) return raised;
  // A forearm stroke: the hand above the elbow, moving sideways more than up and down.
  if (!forearm_raised || 2 * above_elbow < std::max(1, elbow_samples)) return false;
  return range.y() <= options.max_cross_ratio * along;
}

}  // namespace rigsense::body
