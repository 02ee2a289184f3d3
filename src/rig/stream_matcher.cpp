#include "rigsense/rig/stream_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/core.hpp>

namespace rigsense::rig {

const Frame* FrameSet::find(const std::string& sensor, world::StreamKind stream) const {
  const auto it = frames.find(sensor + "/" + world::stream_name(stream));
  return it == frames.end() ? nullptr : &it->second;
}

void MatcherOptions::check() const {
  require(tolerance_s >= 0 && std::isfinite(tolerance_s), "match_tolerance_s", "must be >= 0, got ",
          tolerance_s);
  require(max_wait_s >= 0 && std::isfinite(max_wait_s), "match_max_wait_s", "must be >= 0, got ", max_wait_s);
  require(max_buffered > 0, "max_buffered", "must be positive");
}

StreamMatcher::StreamMatcher(MatcherOptions options) : options_((options.check(), options)) {}

StreamMatcher::StreamState* StreamMatcher::find(const std::string& key) {
  for (auto& s : streams_) {
    if (s.key == key) return &s;
  }
  return nullptr;
}

void StreamMatcher::add_stream(const std::string& key, bool can_lead) {
  if (find(key)) return;
  StreamState state;
  state.key = key;
  state.can_lead = can_lead;
  streams_.push_back(std::move(state));
}

void StreamMatcher::set_alive(const std::string& key, bool alive) {
  if (auto* s = find(key)) s->alive = alive;
}

void StreamMatcher::push(Frame frame, double arrival_monotonic_s) {
  const std::string key = frame.stream_key();
  StreamState* s = find(key);
  if (!s) {
    add_stream(key, frame.stream == world::StreamKind::colour);
    s = find(key);
  }
  s->continuous = frame.stream == world::StreamKind::audio;
  s->last_arrival_s = std::max(s->last_arrival_s, arrival_monotonic_s);
  s->frames.push_back({std::move(frame), arrival_monotonic_s});
  while (s->frames.size() > options_.max_buffered) {
    s->frames.pop_front();
    ++unmatched_;
  }
}

std::string StreamMatcher::lead() const {
  // A leader is a stream that can lead and is alive or still holds frames; colour first.
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& s : streams_) {
      if ((pass == 1 || s.can_lead) && (s.alive || !s.frames.empty())) return s.key;
    }
  }
  return {};
}

std::size_t StreamMatcher::buffered(const std::string& sensor) const {
  std::size_t most = 0;
  for (const auto& s : streams_) {
    if (s.key.compare(0, sensor.size() + 1, sensor + "/") == 0) most = std::max(most, s.frames.size());
  }
  return most;
}

void StreamMatcher::take_continuous(StreamState& s, double until_s, FrameSet& set) {
  std::vector<cv::Mat> blocks;
  std::optional<Frame> first;
  while (!s.frames.empty() && s.frames.front().frame.capture_time_s <= until_s) {
    Frame& block = s.frames.front().frame;
    // A block whose shape differs (another rate or channel count) cannot be joined: it waits for
    // the next set rather than being dropped.
    if (first && (block.audio.cols != first->audio.cols || block.audio.type() != first->audio.type() ||
                  block.audio_rate_hz != first->audio_rate_hz || block.corrupt != first->corrupt)) {
      break;
    }
    if (!block.audio.empty()) blocks.push_back(block.audio);
    if (!first) first = std::move(block);
    s.frames.pop_front();
  }
  if (!first) return;
  if (blocks.size() > 1) cv::vconcat(blocks, first->audio);
  set.frames.emplace(s.key, std::move(*first));
}

std::vector<FrameSet> StreamMatcher::pop_ready(double now_monotonic_s) { return pop(now_monotonic_s, true); }
std::vector<FrameSet> StreamMatcher::flush() { return pop(0, false); }

std::vector<FrameSet> StreamMatcher::pop(double now_monotonic_s, bool wait) {
  std::vector<FrameSet> out;
  while (true) {
    const std::string lead_key = lead();
    StreamState* lead_stream = lead_key.empty() ? nullptr : find(lead_key);
    if (!lead_stream || lead_stream->frames.empty()) break;
    const Buffered& lead_frame = lead_stream->frames.front();
    const double t = lead_frame.frame.capture_time_s;
    // Frames too old to match this or any later lead frame go first, so a full buffer always
    // holds frames at or after t - tolerance (and the runner's backpressure cannot deadlock).
    for (auto& s : streams_) {
      if (&s == lead_stream || s.continuous) continue;
      while (!s.frames.empty() && s.frames.front().frame.capture_time_s < t - options_.tolerance_s) {
        s.frames.pop_front();
        ++unmatched_;
      }
    }
    if (wait) {
      bool waiting = false;
      for (const auto& s : streams_) {
        if (&s == lead_stream || !s.alive) continue;
        const bool seen_later = !s.frames.empty() && s.frames.back().frame.capture_time_s >= t;
        if (seen_later) continue;
        const bool lead_recent = now_monotonic_s - lead_frame.arrival_s < options_.max_wait_s;
        const bool still_streaming =
            options_.wait_while_streaming && now_monotonic_s - s.last_arrival_s < options_.max_wait_s;
        if (lead_recent || still_streaming) waiting = true;
      }
      if (waiting) break;
    }
    FrameSet set;
    set.timestamp_s = t;
    set.frame_in_host_s = lead_frame.frame.host_time_s;
    set.lead = lead_key;
    for (auto& s : streams_) {
      if (&s == lead_stream) continue;  // too-old frames went above, before the wait
      if (s.continuous) {
        take_continuous(s, t + options_.tolerance_s, set);
        continue;
      }
      std::size_t best = s.frames.size();
      double best_dt = options_.tolerance_s;
      for (std::size_t i = 0; i < s.frames.size(); ++i) {
        const double dt = std::abs(s.frames[i].frame.capture_time_s - t);
        if (dt <= best_dt) best_dt = dt, best = i;
        if (s.frames[i].frame.capture_time_s > t + options_.tolerance_s) break;
      }
      if (best < s.frames.size()) {
        // Frames before the chosen one cannot serve a later lead frame better.
        for (std::size_t i = 0; i < best; ++i) {
          s.frames.pop_front();
          ++unmatched_;
        }
        set.frames.emplace(s.key, std::move(s.frames.front().frame));
        s.frames.pop_front();
      }
    }
    set.frames.emplace(lead_key, std::move(lead_stream->frames.front().frame));
    lead_stream->frames.pop_front();
    out.push_back(std::move(set));
  }
  return out;
}

}  // namespace rigsense::rig
