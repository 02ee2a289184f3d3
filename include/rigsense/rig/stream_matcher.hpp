#pragma once
// Streams matched by time within a tolerance (report 001 §5.1: the sensors' data "needs to be
// synchronized"). One stream leads (the first live colour stream, by config order; the next one
// takes over when it drops out). For each lead frame at time t, every other live stream
// contributes its frame nearest to t if it is within `tolerance_s`; the matcher waits until each
// live stream has shown a frame at or after t (so "nearest" is known) or `max_wait_s` has passed
// since the lead frame arrived. A stream that is down is not waited for: the rest go on.
// Audio is continuous, not sampled: a set carries every audio block since the previous set up to
// t + tolerance, concatenated in order (blocks are ~1/30 s and sets can be 0.2 s apart; taking
// one block per set dropped the rest and starved the sound module).
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "rigsense/rig/frame.hpp"

namespace rigsense::rig {

struct FrameSet {
  double timestamp_s = 0;               ///< the lead frame's capture time
  double frame_in_host_s = 0;           ///< the lead frame's host (wall) time: where latencies start
  std::string lead;                     ///< the lead stream's key
  std::map<std::string, Frame> frames;  ///< by stream key
  /// The frame of this sensor and stream in the set, or nullptr.
  const Frame* find(const std::string& sensor, world::StreamKind stream) const;
};

struct MatcherOptions {
  double tolerance_s = 0.020;
  double max_wait_s = 0.1;  ///< live: a frame period or so; flat-out replay: larger
  /// Flat out (sources paced by the CPU, not a clock): also keep waiting for a stream while it is
  /// still delivering, i.e. its last frame arrived less than max_wait_s ago. A slow stream (a
  /// loaded or sanitized build) then loses nothing, and one that has ended or stalled is given up
  /// max_wait_s after its last frame.
  bool wait_while_streaming = false;
  std::size_t max_buffered = 64;  ///< per stream; older frames are discarded beyond it
  void check() const;
};

class StreamMatcher {
 public:
  explicit StreamMatcher(MatcherOptions options = {});
  /// Declares a stream (order matters for the choice of lead; colour streams lead first).
  void add_stream(const std::string& key, bool can_lead);
  /// A stream that is down (reconnecting, ended) is not waited for.
  void set_alive(const std::string& key, bool alive);
  /// `arrival_monotonic_s`: when the runner took it from the queue.
  void push(Frame frame, double arrival_monotonic_s);
  /// The sets ready now.
  std::vector<FrameSet> pop_ready(double now_monotonic_s);
  /// Every set that can still be formed, without waiting (at the end of a replay).
  std::vector<FrameSet> flush();
  std::string lead() const;
  /// Frames buffered in the fullest stream of `sensor`: the runner stops taking that sensor's
  /// frames while it is near max_buffered, so a source's `block` policy reaches the source.
  std::size_t buffered(const std::string& sensor) const;
  std::size_t max_buffered() const { return options_.max_buffered; }
  std::size_t unmatched() const { return unmatched_; }

 private:
  struct Buffered {
    Frame frame;
    double arrival_s;
  };
  struct StreamState {
    std::string key;
    bool can_lead = false;
    bool continuous = false;  ///< audio: every block goes into a set, none is skipped
    bool alive = true;
    double last_arrival_s = -1e300;  ///< monotonic time of its newest frame
    std::deque<Buffered> frames;
  };
  std::vector<FrameSet> pop(double now_monotonic_s, bool wait);
  /// Moves every block of continuous stream `s` up to `until_s` into `set`, joined.
  void take_continuous(StreamState& s, double until_s, FrameSet& set);
  StreamState* find(const std::string& key);

  MatcherOptions options_;
  std::vector<StreamState> streams_;
  std::size_t unmatched_ = 0;
};

}  // namespace rigsense::rig
