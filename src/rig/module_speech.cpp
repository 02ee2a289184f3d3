// F22 recognizeSpeech (report 001 §3.5: keywords and short sentences from a customisable
// dictionary) as wired: the front Kinect's audio, the mean of its microphones, cut into
// utterances by energy and each utterance recognised by pocketsphinx (audio::KeywordRecognizer)
// against the config's speech_dictionary. V28 gets one entry per phrase found: its index in the
// dictionary and the phrase.
//
// Recognition costs a few tenths of a second per utterance, far more than a frame period, so it
// runs on a worker thread (one utterance at a time, the others queued in order) and its hits are
// written by the first frame set after it finishes, stamped with that set's time: the time the
// rig knew, which is what a live consumer sees. A flat-out replay therefore places hits by how
// fast the machine recognised, not by the audio; at recorded speed they come 0.5 s (the closing
// silence) plus the recognition time after the phrase ends.
#include <cmath>
#include <deque>
#include <future>
#include <optional>
#include <vector>

#include "rigsense/audio/keyword_recognizer.hpp"
#include "rigsense/rig/module.hpp"

namespace rigsense::rig {
namespace {

constexpr double kFrameS = 0.02;          // energy is measured on 20 ms frames
constexpr double kPreRollS = 0.3;         // audio kept before the first loud frame (word onsets are soft)
constexpr double kClosingSilenceS = 0.5;  // this much quiet ends an utterance
constexpr double kMaxUtteranceS = 8.0;    // a longer one is cut here (noise that never stops)

class SpeechModule final : public Module {
 public:
  std::string name() const override { return "speech"; }

  ~SpeechModule() override {
    if (in_flight_.valid()) in_flight_.wait();  // the worker uses recognizer_
  }

  void process(const FrameSet& set, bool, ModuleContext& context) override {
    collect_finished(context);
    // One phrase per set: V28 holds one utterance, and each must reach a published F22.
    if (!hits_.empty()) {
      context.world.set_speech(set.timestamp_s, hits_.front());
      context.sources.set("speech", {sensor_});
      hits_.pop_front();
      heard_any_ = true;
    }
    for (const auto& [key, frame] : set.frames) {
      if (frame.stream != StreamKind::audio || frame.corrupt || frame.audio.empty()) continue;
      if (frame.audio.type() != CV_32FC1) continue;
      if (sensor_.empty()) sensor_ = frame.sensor_id;  // the first Kinect with audio: the front one
      if (frame.sensor_id != sensor_) continue;
      if (!load(frame.audio_rate_hz, context)) return;
      if (!heard_any_)
        context.sources.set("speech", {sensor_}, "listening: no phrase of the dictionary heard yet");
      const auto level = context.thresholds.find("speech_level");
      const double gate = level != context.thresholds.end() ? level->second : 0.01;
      add_samples(frame.audio, gate);
    }
    start_next();
  }

 private:
  /// Loads the recogniser on the first audio; false (and V28 invalid, saying why) if it cannot.
  bool load(double rate_hz, ModuleContext& context) {
    if (!recognizer_ && load_error_.empty()) {
      try {
        audio::KeywordRecognizerOptions options;
        if (std::abs(rate_hz - options.sample_rate_hz) > 1e-6) {
          load_error_ =
              "the speech model needs 16 kHz audio, " + sensor_ + " gives " + std::to_string(rate_hz);
        } else {
          recognizer_.emplace(context.speech_dictionary, options);
          frame_samples_ = int(std::lround(kFrameS * rate_hz));
          rate_hz_ = rate_hz;
        }
      } catch (const std::exception& e) {
        load_error_ = std::string("speech recognition unavailable: ") + e.what();
      }
    }
    if (load_error_.empty()) return true;
    context.sources.set("speech", {}, load_error_);
    return false;
  }

  /// Frames the block into 20 ms frames, mono, and grows or closes the current utterance.
  void add_samples(const cv::Mat& block, double gate_rms) {
    const int channels = block.cols;
    for (int r = 0; r < block.rows; ++r) {
      const float* row = block.ptr<float>(r);
      float mono = 0;
      for (int c = 0; c < channels; ++c) mono += row[c];
      frame_.push_back(mono / float(channels));
      if (int(frame_.size()) == frame_samples_) end_frame(gate_rms);
    }
  }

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
        pending_.push_back(std::move(utterance_));
        utterance_.clear();
        speaking_ = false;
      }
    }
    recent_.insert(recent_.end(), frame_.begin(), frame_.end());
    while (recent_.size() > pre_roll) recent_.pop_front();
    frame_.clear();
  }

  /// Starts recognising the oldest closed utterance if the worker is free.
  void start_next() {
    if (in_flight_.valid() || pending_.empty()) return;
    auto samples = std::make_shared<std::vector<float>>(std::move(pending_.front()));
    pending_.pop_front();
    audio::KeywordRecognizer* recognizer = &*recognizer_;
    const double rate_hz = rate_hz_;
    in_flight_ = std::async(std::launch::async, [recognizer, samples, rate_hz] {
      return recognizer->recognize(samples->data(), samples->size(), rate_hz);
    });
  }

  void collect_finished(ModuleContext& context) {
    if (!in_flight_.valid() || in_flight_.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
      return;
    std::vector<audio::KeywordHit> hits;
    try {
      hits = in_flight_.get();
    } catch (const std::exception& e) {
      context.sources.set("speech", {sensor_}, std::string("recognition failed: ") + e.what());
      return;
    }
    for (const auto& hit : hits) {
      world::Speech speech;
      speech.text = hit.phrase;
      const auto& phrases = recognizer_->phrases();
      for (std::size_t i = 0; i < phrases.size(); ++i) {
        if (phrases[i].id == hit.id) speech.id = int(i);
      }
      hits_.push_back(speech);
    }
  }

  std::string sensor_;
  std::optional<audio::KeywordRecognizer> recognizer_;
  std::string load_error_;
  double rate_hz_ = 16000;
  int frame_samples_ = 320;
  std::vector<float> frame_;
  std::deque<float> recent_;  // the last kPreRollS of audio, for the next utterance's onset
  std::vector<float> utterance_;
  bool speaking_ = false;
  double quiet_s_ = 0;
  std::deque<std::vector<float>> pending_;  // closed utterances not yet recognised, oldest first
  std::future<std::vector<audio::KeywordHit>> in_flight_;
  bool heard_any_ = false;
  std::deque<world::Speech> hits_;  // recognised, not yet written to V28, oldest first
};

}  // namespace

std::unique_ptr<Module> make_speech_module() { return std::make_unique<SpeechModule>(); }

}  // namespace rigsense::rig
