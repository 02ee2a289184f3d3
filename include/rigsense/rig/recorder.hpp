#pragma once
// Recording of live sensors to the session format, on its own thread so a slow disk never stalls
// the pipeline: frames queue (bounded, drop_newest: a frame the disk cannot take is counted, and
// the recording stays in order) and the session writer (world/session_writer.hpp, flushed per
// frame) writes them. close() drains the queue and finalises the manifest; a manifest the disk
// refuses then (a full disk) is not thrown: the session keeps the manifest written when its last
// stream appeared, every frame up to the last complete one replays, and close_error() says why.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "rigsense/geometry/rig.hpp"
#include "rigsense/rig/bounded_queue.hpp"
#include "rigsense/rig/frame.hpp"

namespace rigsense::world {
class SessionWriter;
}  // namespace rigsense::world

namespace rigsense::rig {

class Recorder {
 public:
  Recorder(const std::string& directory, const geometry::Rig& rig, std::size_t queue_capacity = 256);
  ~Recorder();
  void add(const Frame& frame);
  /// Drains the queue, closes the files and rewrites the manifest. Does not throw: what failed
  /// is in close_error(). Idempotent.
  void close();
  std::size_t dropped() const { return queue_.dropped(); }
  std::int64_t written() const { return written_; }
  /// Frames the session writer could not write (a full disk, an unwritable folder): each is left
  /// out whole (no index line without its file) and the next is tried, so recording resumes
  /// when the disk takes them again; the audio stops at its first failed block (said in the error).
  std::int64_t failed() const { return failed_; }
  std::string last_error() const {
    std::lock_guard<std::mutex> lock(error_mutex_);
    return last_error_;
  }
  /// Why close() could not finalise the session ("" when it did, or before close).
  std::string close_error() const {
    std::lock_guard<std::mutex> lock(error_mutex_);
    return close_error_;
  }
  /// Everything handed to add() is in the session, and the session is finalised: no frame
  /// failed or dropped, and close() (once called) rewrote the manifest.
  bool complete() const { return failed() == 0 && dropped() == 0 && close_error().empty(); }

 private:
  void run();
  std::unique_ptr<world::SessionWriter> writer_;
  BoundedQueue<Frame> queue_;
  std::thread thread_;
  std::atomic<std::int64_t> written_{0}, failed_{0};
  mutable std::mutex error_mutex_;
  std::string last_error_, close_error_;
  double first_time_s_ = -1;
};

}  // namespace rigsense::rig
