#include "rigsense/rig/recorder.hpp"

#include "rigsense/world/session_writer.hpp"

namespace rigsense::rig {

Recorder::Recorder(const std::string& directory, const geometry::Rig& rig, std::size_t queue_capacity)
    : writer_(std::make_unique<world::SessionWriter>(directory, rig)),
      queue_(queue_capacity, DropPolicy::drop_newest) {
  thread_ = std::thread([this] { run(); });
}

Recorder::~Recorder() { close(); }

void Recorder::add(const Frame& frame) { queue_.push(frame); }

void Recorder::close() {
  queue_.close();
  if (thread_.joinable()) thread_.join();
  if (!writer_) return;
  try {
    writer_->close();
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(error_mutex_);
    close_error_ = e.what();
  }
  writer_.reset();
}

void Recorder::run() {
  while (true) {
    auto frame = queue_.pop(std::chrono::milliseconds(100));
    if (!frame) {
      if (queue_.closed() && queue_.size() == 0) return;
      continue;
    }
    // Sessions use a clock that starts near zero: recorded times are wall times minus the first.
    if (first_time_s_ < 0) first_time_s_ = frame->capture_time_s;
    const double t = frame->capture_time_s - first_time_s_;
    try {
      switch (frame->stream) {
        case world::StreamKind::colour:
          writer_->add_colour(frame->sensor_id, t, frame->image);
          break;
        case world::StreamKind::depth:
          writer_->add_depth(frame->sensor_id, t, frame->image);
          break;
        case world::StreamKind::audio:
          writer_->add_audio(frame->sensor_id, t, frame->audio, frame->audio_rate_hz);
          break;
        case world::StreamKind::skeleton:
          writer_->add_skeleton(frame->sensor_id, t, frame->skeleton_in_sensor, frame->bodies_in_sensor);
          break;
        case world::StreamKind::log:
          break;
      }
      ++written_;
    } catch (const std::exception& e) {
      // a full disk, or a timestamp that did not increase: that frame is left out, the next tried
      ++failed_;
      std::lock_guard<std::mutex> lock(error_mutex_);
      last_error_ = e.what();
    }
  }
}

}  // namespace rigsense::rig
