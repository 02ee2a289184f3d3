#pragma once
// The rig runner (report 001 §4, §5.1; thesis ch. VI): source threads -> time matching -> modules
// (detection stage every N sets or on a confidence drop, tracking stage in between) -> the world
// state (world::WorldState) -> one snapshot per frame set -> the 25 primitives
// (world/primitives.hpp) on ZeroMQ and in the JSONL log. The calling thread is the
// controlling thread: it starts and stops the sources and runs the modules.
//   run   sensors (live or replayed) -> primitives
//   node  sensors -> this machine's results (skeleton, faces in the world frame) with timestamps
//         on its own clock, for a fuser; its control socket answers clock probes
//   fuse  nodes -> clock offsets (probes over their control sockets) -> fused skeleton and faces
//         -> primitives
#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "rigsense/rig/runner_config.hpp"

namespace rigsense::rig {

struct RunnerSummary {
  double wall_s = 0;
  std::int64_t frame_sets = 0;
  std::int64_t messages = 0;
  double latency_median_ms = 0;  ///< frame-in (host time of the lead frame) to publish
  double latency_p95_ms = 0;
  std::map<std::string, double> stream_fps;  ///< frames delivered / wall time, per stream
  std::map<std::string, std::int64_t> stream_frames;
  std::map<std::string, std::int64_t> stream_dropped;
  std::map<std::string, std::int64_t>
      stream_corrupt;                       ///< frames that arrived unreadable (counted, passed on)
  std::vector<std::string> session_issues;  ///< what a replayed session's reader skipped
  /// Input a source received and could not use, by source id and kind (a tracker's malformed or
  /// out-of-order messages: SourceStats::faults).
  std::map<std::string, std::map<std::string, std::int64_t>> source_faults;
  std::vector<std::string> events;  ///< source state changes, node losses, ... in order
  /// What the recording lost (frames not written or dropped, a manifest not finalised), in words;
  /// "" when nothing was recorded or the session holds every frame. rigsense-runner exits 3 then.
  std::string recording_problem;
};

class Runner {
 public:
  explicit Runner(RunnerConfig config);
  ~Runner();
  Runner(const Runner&) = delete;
  Runner& operator=(const Runner&) = delete;

  /// Binds the sockets, opens the outputs, starts the source threads (and, for fuse, the probes).
  void start();
  /// Runs until the sources end, duration_s passes, `stop` becomes true or a "shutdown" arrives.
  /// `on_status` gets a one-line status about once a second (the tool prints it).
  void run(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& on_status = nullptr);
  /// Stops the threads, flushes the log, finalises the recording, writes status.json. Idempotent.
  RunnerSummary finish();

  std::string status_json() const;
  std::string status_line() const;
  const std::string& publish_endpoint() const;
  const std::string& control_endpoint() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rigsense::rig
