#pragma once
// What the speech and voice modules hear: the front Kinect's audio (the first sensor whose audio
// reaches a frame set), mixed to mono, cut into utterances by energy. A 20 ms frame whose RMS is
// at or above the gate starts one, with the 0.3 s before it (word onsets are soft); 0.5 s of quiet
// ends it, and so does 8 s in all (noise that never stops).
#include <cmath>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "background_task.hpp"
#include "rigsense/rig/stream_matcher.hpp"

namespace rigsense::rig {

class UtteranceCutter {
 public:
  static constexpr double kFrameS = 0.02;
  static constexpr double kPreRollS = 0.3;
  static constexpr double kClosingSilenceS = 0.5;
  static constexpr double kMaxUtteranceS = 8.0;

  /// The sensor whose audio is cut ("" until the first audio arrives).
  const std::string& sensor() const { return sensor_; }
  double rate_hz() const { return rate_hz_; }

  /// The set's audio blocks of the front Kinect (valid CV_32FC1 ones); fixes the sensor and rate on
  /// the first one. Returns the blocks to feed to add().
  std::vector<const Frame*> front_audio(const FrameSet& set) {
    std::vector<const Frame*> out;
    for (const auto& [key, frame] : set.frames) {
      if (frame.stream != world::StreamKind::audio || frame.corrupt || frame.audio.empty()) continue;
      if (frame.audio.type() != CV_32FC1) continue;
      if (sensor_.empty()) {
        sensor_ = frame.sensor_id;  // the first Kinect with audio: the front one
        rate_hz_ = frame.audio_rate_hz;
        frame_samples_ = int(std::lround(kFrameS * rate_hz_));
      }
      if (frame.sensor_id == sensor_) out.push_back(&frame);
    }
    return out;
  }

  /// Adds the blocks front_audio() gave (the modules gate with the threshold speech_level).
  void add_all(const std::vector<const Frame*>& blocks, double gate_rms) {
    for (const Frame* block : blocks) add(block->audio, gate_rms);
  }

  /// Mixes a (samples x channels) block to mono and grows or closes the current utterance.
  void add(const cv::Mat& block, double gate_rms) {
    const int channels = block.cols;
    for (int r = 0; r < block.rows; ++r) {
      const float* row = block.ptr<float>(r);
      float mono = 0;
      for (int c = 0; c < channels; ++c) mono += row[c];
      frame_.push_back(mono / float(channels));
      if (int(frame_.size()) == frame_samples_) end_frame(gate_rms);
    }
  }

  /// The closed utterances, oldest first (mono, rate_hz()); the caller takes them.
  std::deque<std::vector<float>>& closed() { return closed_; }

 private:
  void end_frame(double gate_rms) {
    double energy = 0;
    for (float s : frame_) energy += double(s) * s;
    const bool loud = std::sqrt(energy / double(frame_.size())) >= gate_rms;
    const std::size_t pre_roll = std::size_t(kPreRollS * rate_hz_);
    if (!speaking_ && loud) {
      speaking_ = true;
      quiet_s_ = 0;
      utterance_.assign(recent_.begin(), recent_.end());
    }
    if (speaking_) {
      utterance_.insert(utterance_.end(), frame_.begin(), frame_.end());
      quiet_s_ = loud ? 0 : quiet_s_ + kFrameS;
      if (quiet_s_ >= kClosingSilenceS || double(utterance_.size()) >= kMaxUtteranceS * rate_hz_) {
        closed_.push_back(std::move(utterance_));
        utterance_.clear();
        speaking_ = false;
      }
    }
    recent_.insert(recent_.end(), frame_.begin(), frame_.end());
    while (recent_.size() > pre_roll) recent_.pop_front();
    frame_.clear();
  }

  std::string sensor_;
  double rate_hz_ = 16000;
  int frame_samples_ = 320;
  std::vector<float> frame_;
  std::deque<float> recent_;  // the last kPreRollS of audio, for the next utterance's onset
  std::vector<float> utterance_;
  bool speaking_ = false;
  double quiet_s_ = 0;
  std::deque<std::vector<float>> closed_;
};

/// Recognition of closed utterances off the frame thread, one at a time and in order.
template <typename Result>
class UtteranceWorker : public BackgroundTask<Result> {
 public:
  /// Recognises the oldest closed utterance of `cutter` with recognizer->recognize(samples,
  /// count, rate_hz) when nothing is running (and a recogniser is loaded).
  template <typename Recognizer>
  void recognise_next(UtteranceCutter& cutter, Recognizer* recognizer) {
    if (!recognizer || this->busy() || cutter.closed().empty()) return;
    auto samples = std::make_shared<std::vector<float>>(std::move(cutter.closed().front()));
    cutter.closed().pop_front();
    const double rate_hz = cutter.rate_hz();
    this->start([recognizer, samples, rate_hz] {
      return recognizer->recognize(samples->data(), samples->size(), rate_hz);
    });
  }
};

}  // namespace rigsense::rig
