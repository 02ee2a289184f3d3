#include "rigsense/rig/source_worker.hpp"

#include <algorithm>
#include <chrono>

#include "rigsense/rig/clock.hpp"

namespace rigsense::rig {

void SourceWorkerOptions::check() const {
  require(queue_capacity > 0, "queue_capacity", "must be at least 1, got ", queue_capacity);
  require(reconnect_initial_s > 0 && reconnect_max_s >= reconnect_initial_s, "reconnect_initial_s",
          "must be > 0 and <= reconnect_max_s, got ", reconnect_initial_s, " and ", reconnect_max_s);
  require(max_reconnects >= -1, "max_reconnects", "must be -1 (forever) or >= 0, got ", max_reconnects);
  require(fps_window_s > 0, "fps_window_s", "must be positive, got ", fps_window_s);
}

const char* source_state_name(SourceState state) {
  switch (state) {
    case SourceState::idle:
      return "idle";
    case SourceState::connecting:
      return "connecting";
    case SourceState::running:
      return "running";
    case SourceState::reconnecting:
      return "reconnecting";
    case SourceState::ended:
      return "ended";
    case SourceState::failed:
      return "failed";
    case SourceState::stopped:
      return "stopped";
  }
  return "unknown";
}

SourceWorker::SourceWorker(std::unique_ptr<Source> source, SourceWorkerOptions options,
                           std::function<void()> on_frame)
    : source_(std::move(source)),
      options_((options.check(), options)),
      on_frame_(std::move(on_frame)),
      id_(source_ ? source_->id() : std::string()),
      queue_(options_.queue_capacity, options_.drop_policy) {
  require(source_ != nullptr, "source", "must not be null");
  stats_.id = id_;
  stats_.kind = source_->kind();
}

SourceWorker::~SourceWorker() { stop(); }

void SourceWorker::start() {
  if (thread_.joinable()) return;
  stop_requested_ = false;
  thread_ = std::thread([this] { run(); });
}

void SourceWorker::stop() {
  stop_requested_ = true;
  wait_cv_.notify_all();
  queue_.close();  // unblocks a producer waiting under DropPolicy::block
  if (thread_.joinable()) thread_.join();
}

SourceStats SourceWorker::stats() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  SourceStats copy = stats_;
  // Rates decay to zero when a stream goes quiet, so a dead sensor shows 0 fps, not its last rate.
  const double now = monotonic_time_s();
  for (auto& [key, stream] : copy.streams) {
    const auto it = recent_frame_times_.find(key);
    if (it == recent_frame_times_.end()) continue;
    const auto fresh = std::count_if(it->second.begin(), it->second.end(),
                                     [&](double t) { return now - t <= options_.fps_window_s; });
    stream.fps = double(fresh) / options_.fps_window_s;
    if (fresh >= 2) {
      // Over a short run the window is not yet full: rate over the span actually seen.
      const double span =
          it->second.back() - *std::find_if(it->second.begin(), it->second.end(),
                                            [&](double t) { return now - t <= options_.fps_window_s; });
      if (span > 0 && span < options_.fps_window_s) stream.fps = double(fresh - 1) / span;
    }
  }
  return copy;
}

bool SourceWorker::finished() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  const bool done = stats_.state == SourceState::ended || stats_.state == SourceState::failed ||
                    stats_.state == SourceState::stopped;
  return done && queue_.size() == 0;
}

bool SourceWorker::healthy() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return stats_.state == SourceState::running;
}

bool SourceWorker::wait_or_stop(double seconds) {
  std::unique_lock<std::mutex> lock(wait_mutex_);
  return wait_cv_.wait_for(lock, std::chrono::duration<double>(seconds),
                           [&] { return stop_requested_.load(); });
}

void SourceWorker::set_state(SourceState state, const std::string& error) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  stats_.state = state;
  if (!error.empty() || state == SourceState::running) stats_.last_error = error;
}

void SourceWorker::count(const Frame& frame, bool kept) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  const std::string key = frame.stream_key();
  StreamStats& stream = stats_.streams[key];
  ++stream.frames;
  if (!kept) ++stream.dropped;
  if (frame.corrupt) ++stream.corrupt;
  stream.last_host_time_s = frame.host_time_s;
  auto& times = recent_frame_times_[key];
  const double now = monotonic_time_s();
  times.push_back(now);
  while (!times.empty() && now - times.front() > options_.fps_window_s) times.pop_front();
}

void SourceWorker::count_faults(const ReadResult& result) {
  if (result.faults.empty()) return;
  std::lock_guard<std::mutex> lock(stats_mutex_);
  for (const auto& [kind, n] : result.faults) stats_.faults[kind] += n;
  if (!result.fault_note.empty()) stats_.last_fault = result.fault_note;
}

void SourceWorker::run() {
  double backoff_s = options_.reconnect_initial_s;
  int failures = 0;
  auto give_up_or_wait = [&](const std::string& why) {
    // Returns true when the worker should stop for good.
    if (options_.max_reconnects >= 0 && failures >= options_.max_reconnects) {
      set_state(SourceState::failed, why);
      return true;
    }
    ++failures;
    {
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.reconnects;
    }
    set_state(SourceState::reconnecting, why);
    if (wait_or_stop(backoff_s)) return true;
    backoff_s = std::min(backoff_s * 2, options_.reconnect_max_s);
    return false;
  };

  while (!stop_requested_) {
    set_state(SourceState::connecting);
    try {
      source_->open();
    } catch (const std::exception& e) {
      if (give_up_or_wait(e.what())) break;
      continue;
    }
    set_state(SourceState::running);
    bool reconnect = false;
    while (!stop_requested_ && !reconnect) {
      ReadResult result;
      try {
        result = source_->read();
      } catch (const std::exception& e) {
        result.status = ReadStatus::failed;
        result.message = e.what();
      }
      count_faults(result);
      switch (result.status) {
        case ReadStatus::frames:
          backoff_s = options_.reconnect_initial_s;
          failures = 0;
          for (Frame& frame : result.frames) {
            Frame copy_for_count;
            copy_for_count.sensor_id = frame.sensor_id;
            copy_for_count.stream = frame.stream;
            copy_for_count.corrupt = frame.corrupt;
            copy_for_count.host_time_s = frame.host_time_s;
            if (streams_seen_.insert(frame.stream).second)
              queue_.set_capacity(options_.queue_capacity * streams_seen_.size());
            const bool kept = queue_.push(std::move(frame));
            count(copy_for_count, kept || stop_requested_);
            if (on_frame_) on_frame_();
          }
          break;
        case ReadStatus::timeout:
          break;
        case ReadStatus::ended:
          source_->close();
          set_state(SourceState::ended);
          if (on_frame_) on_frame_();
          return;
        case ReadStatus::failed:
          source_->close();
          reconnect = true;
          if (give_up_or_wait(result.message)) {
            if (on_frame_) on_frame_();
            if (!stop_requested_) return;
          }
          break;
      }
    }
  }
  source_->close();
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    if (stats_.state != SourceState::failed) stats_.state = SourceState::stopped;
  }
  if (on_frame_) on_frame_();
}

}  // namespace rigsense::rig
