#pragma once
// One thread per source (report 001 §5.1: "each sensor owns a separate thread, and a controlling
// thread is used to coordinate the start and end of all other threads"). The worker opens the
// source, reads frames into a bounded queue with the source's drop policy, and when the device
// fails (or is absent) reports it and reconnects with exponential backoff while the rest of the
// rig goes on.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "rigsense/rig/bounded_queue.hpp"
#include "rigsense/rig/source.hpp"

namespace rigsense::rig {

struct SourceWorkerOptions {
  /// Frames held per stream of the source (the queue holds this many times the streams it has
  /// seen): a Kinect's colour, depth, skeleton and audio each get as much slack as a camera's one
  /// stream (4: 160 ms at 25 Hz) instead of sharing it.
  std::size_t queue_capacity = 4;
  DropPolicy drop_policy = DropPolicy::drop_oldest;
  double reconnect_initial_s = 0.25;  ///< first wait after a failure
  double reconnect_max_s = 8.0;       ///< the backoff doubles up to this
  int max_reconnects = -1;            ///< -1: keep trying forever; 0: never
  double fps_window_s = 2.0;          ///< rates are counted over this trailing window

  void check() const;
};

enum class SourceState { idle, connecting, running, reconnecting, ended, failed, stopped };
const char* source_state_name(SourceState state);

struct StreamStats {
  std::int64_t frames = 0;   ///< frames read from the device
  std::int64_t dropped = 0;  ///< frames the queue dropped (policy) or the source marked corrupt
  std::int64_t corrupt = 0;
  double fps = 0;  ///< over the trailing window
  double last_host_time_s = 0;
};

struct SourceStats {
  std::string id, kind;
  SourceState state = SourceState::idle;
  int reconnects = 0;
  std::string last_error;                      ///< empty while healthy
  std::map<std::string, StreamStats> streams;  ///< by stream key ("kinect0/depth")
  std::map<std::string, std::int64_t> faults;  ///< input the source could not use, by kind (ReadResult)
  std::string last_fault;                      ///< the latest one's description
};

class SourceWorker {
 public:
  /// `on_frame` is called (from the worker thread) after every push, to wake the consumer.
  SourceWorker(std::unique_ptr<Source> source, SourceWorkerOptions options = {},
               std::function<void()> on_frame = nullptr);
  ~SourceWorker();
  SourceWorker(const SourceWorker&) = delete;
  SourceWorker& operator=(const SourceWorker&) = delete;

  void start();
  /// Asks the thread to stop, closes the queue and joins. Idempotent.
  void stop();

  BoundedQueue<Frame>& queue() { return queue_; }
  const std::string& id() const { return id_; }
  SourceStats stats() const;
  /// True once the source ended or gave up and the queue is drained.
  bool finished() const;
  /// True while the last read succeeded (not reconnecting, not ended, not failed).
  bool healthy() const;

 private:
  void run();
  bool wait_or_stop(double seconds);
  void set_state(SourceState state, const std::string& error = {});
  void count(const Frame& frame, bool kept);
  void count_faults(const ReadResult& result);

  std::unique_ptr<Source> source_;
  const SourceWorkerOptions options_;
  std::function<void()> on_frame_;
  const std::string id_;
  BoundedQueue<Frame> queue_;
  std::set<world::StreamKind> streams_seen_;  // the worker thread's: the queue's capacity counts them
  std::thread thread_;
  std::atomic<bool> stop_requested_{false};
  std::mutex wait_mutex_;
  std::condition_variable wait_cv_;
  mutable std::mutex stats_mutex_;
  SourceStats stats_;
  std::map<std::string, std::deque<double>> recent_frame_times_;
};

}  // namespace rigsense::rig
