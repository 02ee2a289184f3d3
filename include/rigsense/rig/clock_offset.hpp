#pragma once
// Clock offset between a fuser and a node, measured over the node's control socket the way NTP
// does (RFC 5905 §8): the fuser sends at t0 (its clock), the node receives at t1 and replies at t2
// (its clock), the fuser receives at t3.
//   offset = ((t1 - t0) + (t2 - t3)) / 2      node clock minus fuser clock
//   delay  = (t3 - t0) - (t2 - t1)            round trip spent on the wire
// The true offset lies within offset +- delay/2, so of recent samples the one with the smallest
// delay is kept (the "clock filter" idea of NTP, without its jitter statistics).
#include <cstddef>
#include <deque>
#include <limits>

namespace rigsense::rig {

struct ClockSample {
  double offset_s, delay_s, measured_at_s;
};

class ClockOffsetEstimator {
 public:
  explicit ClockOffsetEstimator(std::size_t window = 8) : window_(window) {}

  void add(double t0, double t1, double t2, double t3) {
    const ClockSample sample{((t1 - t0) + (t2 - t3)) / 2, (t3 - t0) - (t2 - t1), t3};
    samples_.push_back(sample);
    while (samples_.size() > window_) samples_.pop_front();
  }
  bool valid() const { return !samples_.empty(); }
  /// Node clock minus local clock (seconds) from the lowest-delay recent sample; NaN when none.
  double offset_s() const { return best() ? best()->offset_s : std::numeric_limits<double>::quiet_NaN(); }
  /// Half that sample's round trip: a bound on the offset's error.
  double uncertainty_s() const {
    return best() ? best()->delay_s / 2 : std::numeric_limits<double>::infinity();
  }
  /// A node timestamp expressed on the local clock.
  double to_local(double node_time_s) const { return node_time_s - offset_s(); }
  std::size_t samples() const { return samples_.size(); }

 private:
  const ClockSample* best() const {
    const ClockSample* out = nullptr;
    for (const auto& s : samples_) {
      if (!out || s.delay_s < out->delay_s) out = &s;
    }
    return out;
  }
  std::size_t window_;
  std::deque<ClockSample> samples_;
};

}  // namespace rigsense::rig

namespace rigsense::rig {

/// A sender's clock from its messages alone, for senders that answer no clock probe (an external
/// body tracker without a clock endpoint). A message stamped `sent_s` on the sender's clock arrives
/// at `received_s` on ours: sent - received = offset - latency, so the largest value over recent
/// messages is the offset less the smallest latency seen. The estimate is late by that latency
/// (under a millisecond on loopback, a few on a LAN), always in the same direction; with a clock
/// endpoint ClockOffsetEstimator's round trips remove it.
class OneWayClockOffset {
 public:
  explicit OneWayClockOffset(std::size_t window = 64) : window_(window) {}
  void add(double sent_s, double received_s) {
    differences_.push_back(sent_s - received_s);
    while (differences_.size() > window_) differences_.pop_front();
  }
  bool valid() const { return !differences_.empty(); }
  /// Sender clock minus local clock; NaN before the first message.
  double offset_s() const {
    if (differences_.empty()) return std::numeric_limits<double>::quiet_NaN();
    double best = differences_.front();
    for (const double d : differences_) best = d > best ? d : best;
    return best;
  }
  double to_local(double sender_time_s) const { return sender_time_s - offset_s(); }

 private:
  std::size_t window_;
  std::deque<double> differences_;
};

}  // namespace rigsense::rig
