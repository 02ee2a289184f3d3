#pragma once
// Recording of live sensors to the session format, on its own thread so a slow disk never stalls
// the pipeline: frames queue (bounded, drop_newest: a frame the disk cannot take is counted, and
// the recording stays in order) and the session writer (rig/session_writer.hpp, flushed per
// frame) writes them. close() drains the queue and finalises the manifest.
#include <memory>
#include <string>
#include <thread>

#include "rigsense/geometry/rig.hpp"
#include "rigsense/rig/bounded_queue.hpp"
#include "rigsense/rig/frame.hpp"

namespace rigsense::rig {

class SessionWriter;

class Recorder {
 public:
  Recorder(const std::string& directory, const geometry::Rig& rig, std::size_t queue_capacity = 256);
  ~Recorder();
  void add(const Frame& frame);
  void close();
  std::size_t dropped() const { return queue_.dropped(); }
  std::int64_t written() const { return written_; }
  const std::string& last_error() const { return last_error_; }

 private:
  void run();
  std::unique_ptr<SessionWriter> writer_;
  BoundedQueue<Frame> queue_;
  std::thread thread_;
  std::atomic<std::int64_t> written_{0};
  std::string last_error_;
  double first_time_s_ = -1;
};

}  // namespace rigsense::rig
