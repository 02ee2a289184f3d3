// F21 identifyVoice (report 001 V27 Voice_descriptor_id: "the person's ID who arises the voice")
// as wired: the front Kinect's audio cut into utterances as the speech module cuts it
// (utterance_cutter.hpp, gate: the speech_level threshold), each utterance given to the speaker
// recogniser (audio::SpeakerRecognizer, one GMM per enrolled speaker over MFCCs) loaded from the
// config's voice_model, on a worker thread. V27 gets the speaker's label, one utterance per set,
// stamped with the set in which it became known (as F22); a valid message's note carries the
// probability. With the threshold voice_min_probability (default 0) an utterance whose best
// speaker is less probable is published as an unknown voice.
#include <cmath>
#include <deque>
#include <optional>

#include "decimal_text.hpp"
#include "rigsense/audio/speaker_recognizer.hpp"
#include "rigsense/rig/module.hpp"
#include "utterance_cutter.hpp"

namespace rigsense::rig {
namespace {

class VoiceModule final : public Module {
 public:
  std::string name() const override { return "voice"; }

  void process(const FrameSet& set, bool, ModuleContext& context) override {
    collect_finished(context);
    if (!heard_.empty()) {
      publish(set.timestamp_s, heard_.front(), context);
      heard_.pop_front();
    }
    const std::vector<const Frame*> blocks = cutter_.front_audio(set);
    if (!blocks.empty()) {
      if (!load(cutter_.rate_hz(), context)) return;
      if (!heard_any_) context.sources.set("voice_id", {cutter_.sensor()}, "listening: no voice heard yet");
      cutter_.add_all(blocks, context.threshold("speech_level", 0.01));
    }
    worker_.recognise_next(cutter_, recognizer_ ? &*recognizer_ : nullptr);
  }

 private:
  bool load(double rate_hz, ModuleContext& context) {
    if (!recognizer_ && load_error_.empty()) {
      try {
        recognizer_.emplace(audio::SpeakerRecognizer::load(context.voice_model));
        if (std::abs(rate_hz - recognizer_->options().mfcc.sample_rate_hz) > 1e-6) {
          load_error_ = "the voice model is for " + two_decimals(recognizer_->options().mfcc.sample_rate_hz) +
                        " Hz audio, " + cutter_.sensor() + " gives " + two_decimals(rate_hz);
          recognizer_.reset();
        }
      } catch (const std::exception& e) {
        load_error_ = std::string("cannot load the voice model: ") + e.what();
      }
    }
    if (load_error_.empty()) return true;
    context.sources.set("voice_id", {}, load_error_);
    return false;
  }

  void collect_finished(ModuleContext& context) {
    const auto r = worker_.take_finished(context.sources, {"voice_id"}, {cutter_.sensor()});
    if (r && r->success) heard_.push_back(*r);  // too few voiced frames (a click, a cough): no voice
  }

  void publish(double timestamp_s, const audio::SpeakerRecognition& r, ModuleContext& context) {
    heard_any_ = true;
    if (!(r.probability >= context.threshold("voice_min_probability", 0.0))) {
      context.world.invalidate("voice_id", timestamp_s);
      context.sources.set("voice_id", {},
                          "unknown voice: best " + std::to_string(r.label) + " with probability " +
                              two_decimals(r.probability) + " < voice_min_probability");
      return;
    }
    context.world.set_voice_id(timestamp_s, r.label);
    context.sources.set("voice_id", {cutter_.sensor()}, "probability " + two_decimals(r.probability));
  }

  UtteranceCutter cutter_;
  std::optional<audio::SpeakerRecognizer> recognizer_;
  std::string load_error_;
  bool heard_any_ = false;
  std::deque<audio::SpeakerRecognition> heard_;  // recognised, not yet written to V27, oldest first
  // Last: destroyed first, so it waits for the work that uses recognizer_.
  UtteranceWorker<audio::SpeakerRecognition> worker_;
};

}  // namespace

std::unique_ptr<Module> make_voice_module() { return std::make_unique<VoiceModule>(); }

}  // namespace rigsense::rig
