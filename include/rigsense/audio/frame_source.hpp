#pragma once
// A streaming frame source for live buffers: push interleaved chunks of any length (libfreenect
// delivers int32 PCM per microphone; float32 and int16 are accepted too), pop overlapping frames
// of `frame_length` samples every `hop_length` samples. Keeps at most one frame of backlog
// beyond what has been pushed and not yet consumed.
#include <cstdint>
#include <cstring>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::audio {

class FrameSource {
 public:
  FrameSource(int channels, int frame_length, int hop_length)
      : channels_(channels), frame_length_(frame_length), hop_length_(hop_length) {
    require(channels >= 1, "channels", "must be >= 1, got ", channels);
    require(frame_length >= 1, "frame_length", "must be >= 1, got ", frame_length);
    require(hop_length >= 1 && hop_length <= frame_length, "hop_length", "must be in [1, frame_length], got ",
            hop_length);
  }

  int channels() const { return channels_; }
  int frame_length() const { return frame_length_; }
  int hop_length() const { return hop_length_; }

  /// Appends `frames` interleaved float samples (full scale 1.0).
  void push(const float* interleaved, size_t frames) {
    require(frames == 0 || interleaved != nullptr, "interleaved", "is null");
    buffer_.insert(buffer_.end(), interleaved, interleaved + frames * size_t(channels_));
  }
  /// Appends int32 PCM (full scale 2^31, libfreenect's format).
  void push_int32(const int32_t* interleaved, size_t frames) {
    push_scaled(interleaved, frames, 1.0 / 2147483648.0);
  }
  /// Appends int16 PCM (full scale 2^15).
  void push_int16(const int16_t* interleaved, size_t frames) {
    push_scaled(interleaved, frames, 1.0 / 32768.0);
  }

  /// True when a whole frame is buffered.
  bool ready() const { return buffer_.size() - start_ >= size_t(frame_length_) * size_t(channels_); }

  /// Pointer to the next frame (frame_length x channels interleaved, valid until the next call
  /// of push or pop) and its start in samples since the stream began; nullptr when not ready.
  const float* peek() const { return ready() ? buffer_.data() + start_ : nullptr; }
  long long frame_start_sample() const { return consumed_frames_; }

  /// Advances by one hop. Returns false when no whole frame was buffered.
  bool pop() {
    if (!ready()) return false;
    start_ += size_t(hop_length_) * size_t(channels_);
    consumed_frames_ += hop_length_;
    // Compact now and then so the buffer does not grow with the stream.
    if (start_ > buffer_.size() / 2) {
      buffer_.erase(buffer_.begin(), buffer_.begin() + std::ptrdiff_t(start_));
      start_ = 0;
    }
    return true;
  }

 private:
  template <typename Integer>
  void push_scaled(const Integer* interleaved, size_t frames, double scale) {
    require(frames == 0 || interleaved != nullptr, "interleaved", "is null");
    const size_t count = frames * size_t(channels_);
    const size_t old = buffer_.size();
    buffer_.resize(old + count);
    for (size_t i = 0; i < count; ++i) buffer_[old + i] = float(double(interleaved[i]) * scale);
  }

  int channels_, frame_length_, hop_length_;
  std::vector<float> buffer_;
  size_t start_ = 0;
  long long consumed_frames_ = 0;
};

}  // namespace rigsense::audio
