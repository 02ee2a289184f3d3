// Replays one sensor of a recorded session (docs/session-format.md, read by rigsense::world::
// open_session): its colour and depth images, its audio in blocks and its skeletons, merged in
// time order. At recorded speed it paces against a time origin shared by every sensor of the
// session (the runner sets it), so separate threads stay in step; flat out it reads as fast as
// the queue takes them (use DropPolicy::block so nothing is lost). An image that does not decode
// arrives as a corrupt frame: counted and reported, and the replay goes on.
#include <algorithm>
#include <cmath>
#include <thread>

#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/sources.hpp"
#include "rigsense/world/session.hpp"
#include "rigsense/world/session_wav.hpp"

namespace rigsense::rig {
namespace {

using world::open_session;
using world::read_colour;
using world::read_depth;
using world::Session;
using world::SessionReadOptions;
using world::Stream;
using world::stream_name;
using world::StreamKind;
using world::WavBlockReader;

struct ReplayEvent {
  double timestamp_s;
  StreamKind stream;
  std::size_t index;  ///< into frames / skeletons / audio blocks
};

class ReplaySource final : public Source {
 public:
  explicit ReplaySource(SourceConfig config) : config_(std::move(config)) {}
  const std::string& id() const override { return config_.id; }
  std::string kind() const override { return "replay"; }

  void open() override {
    if (opened_) return;  // a session folder does not come back after a failure; keep the position
    SessionReadOptions options;
    options.verify_last_frame = true;
    try {
      session_ = open_session(config_.uri, options);
    } catch (const std::exception& e) {
      throw SourceError(config_.id + ": cannot replay session: " + e.what());
    }
    bool any = false;
    for (StreamKind kind : {StreamKind::colour, StreamKind::depth, StreamKind::audio, StreamKind::skeleton}) {
      const Stream* stream = session_.find(config_.id, kind);
      if (!stream || !has_stream(config_, stream_name(kind))) continue;
      any = true;
      streams_[int(kind)] = stream;
      if (kind == StreamKind::colour || kind == StreamKind::depth) {
        for (std::size_t i = 0; i < stream->frames.size(); ++i)
          events_.push_back({stream->frames[i].timestamp_s, kind, i});
      } else if (kind == StreamKind::skeleton) {
        for (std::size_t i = 0; i < stream->skeletons.size(); ++i) {
          events_.push_back({stream->skeletons[i].timestamp_s, kind, i});
        }
      } else if (stream->audio) {
        // Read block by block as the replay reaches it: memory stays one block, however long.
        wav_ = std::make_unique<WavBlockReader>(stream->audio->file);
        audio_rate_hz_ = stream->audio->sample_rate_hz;
        block_samples_ = std::max(1, int(std::lround(config_.audio_block_s * audio_rate_hz_)));
        const std::int64_t blocks = std::min(stream->audio->frames, wav_->info().frames) / block_samples_;
        for (std::int64_t b = 0; b < blocks; ++b) {
          events_.push_back({stream->audio->start_timestamp_s + double(b * block_samples_) / audio_rate_hz_,
                             kind, std::size_t(b)});
        }
      }
    }
    if (!any)
      throw SourceError(config_.id + ": device not found: session '" + config_.uri + "' has no stream of it");
    std::stable_sort(events_.begin(), events_.end(), [](const ReplayEvent& a, const ReplayEvent& b) {
      return a.timestamp_s < b.timestamp_s;
    });
    origin_s_ = std::isnan(config_.replay_origin_s) ? events_.front().timestamp_s : config_.replay_origin_s;
    if (config_.loop) {
      lap_s_ = session_length_s();
      for (const auto& e : events_) ++stream_length_[int(e.stream)];
    }
    start_monotonic_s_ = config_.start_monotonic_s > 0 ? config_.start_monotonic_s : monotonic_time_s();
    opened_ = true;
  }

  ReadResult read() override {
    ReadResult result;
    if (next_ >= events_.size() && config_.loop) {
      next_ = 0;
      ++laps_;
    }
    if (next_ >= events_.size()) {
      result.status = ReadStatus::ended;
      return result;
    }
    const ReplayEvent& event = events_[next_];
    const double timestamp_s = event.timestamp_s + double(laps_) * lap_s_;
    if (config_.realtime) {
      const double due = start_monotonic_s_ + (timestamp_s - origin_s_) / config_.speed;
      const double wait = due - monotonic_time_s();
      if (wait > 0.1) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        return result;
      }
      if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    }
    ++next_;
    Frame frame;
    frame.sensor_id = config_.id;
    frame.stream = event.stream;
    frame.sequence = std::int64_t(event.index) + laps_ * stream_length_[int(event.stream)];
    frame.capture_time_s = timestamp_s;
    frame.device_time_s = timestamp_s;
    frame.host_time_s = wall_time_s();
    const Stream& stream = *streams_[int(event.stream)];
    try {
      switch (event.stream) {
        case StreamKind::colour:
          frame.image = read_colour(stream.frames[event.index]);
          break;
        case StreamKind::depth:
          frame.image = read_depth(stream.frames[event.index]);
          break;
        case StreamKind::skeleton:
          frame.skeleton_in_sensor = stream.skeletons[event.index].skeleton_in_sensor;
          frame.bodies_in_sensor = stream.skeletons[event.index].bodies_in_sensor;
          break;
        case StreamKind::audio:
          frame.audio_rate_hz = audio_rate_hz_;
          frame.audio = wav_->read(std::int64_t(event.index) * block_samples_, block_samples_);
          break;
        case StreamKind::log:
          break;
      }
    } catch (const std::exception&) {
      frame.corrupt = true;
      frame.image.release();
    }
    if ((event.stream == StreamKind::colour || event.stream == StreamKind::depth) && frame.image.empty()) {
      frame.corrupt = true;
    }
    result.status = ReadStatus::frames;
    result.frames.push_back(std::move(frame));
    return result;
  }

  void close() override {}

 private:
  /// One lap of a looped replay: from the origin to the session's last sample (every sensor's,
  /// so the sensors of one session stay in step), plus one frame period.
  double session_length_s() const {
    double last_s = origin_s_, period_s = 1.0 / 30;
    for (const auto& stream : session_.streams) {
      if (stream.frames.size() > 1)
        period_s = (stream.frames.back().timestamp_s - stream.frames.front().timestamp_s) /
                   double(stream.frames.size() - 1);
    }
    for (const auto& stream : session_.streams) {
      if (!stream.frames.empty()) last_s = std::max(last_s, stream.frames.back().timestamp_s);
      if (!stream.skeletons.empty()) last_s = std::max(last_s, stream.skeletons.back().timestamp_s);
      if (stream.audio && stream.audio->sample_rate_hz > 0)
        last_s = std::max(last_s, stream.audio->start_timestamp_s +
                                      double(stream.audio->frames) / stream.audio->sample_rate_hz - period_s);
    }
    return last_s - origin_s_ + period_s;
  }

  SourceConfig config_;
  Session session_;
  const Stream* streams_[5] = {nullptr, nullptr, nullptr, nullptr, nullptr};
  std::vector<ReplayEvent> events_;
  std::unique_ptr<WavBlockReader> wav_;
  int audio_rate_hz_ = 0;
  int block_samples_ = 1;
  std::size_t next_ = 0;
  double origin_s_ = 0, start_monotonic_s_ = 0;
  double lap_s_ = 0;                    ///< loop: how far each lap moves the session's times on
  std::int64_t laps_ = 0;               ///< loop: laps played before this one
  std::int64_t stream_length_[5] = {};  ///< loop: events per stream kind in one lap
  bool opened_ = false;
};

}  // namespace

std::unique_ptr<Source> make_replay_source(const SourceConfig& config) {
  return std::make_unique<ReplaySource>(config);
}

}  // namespace rigsense::rig
