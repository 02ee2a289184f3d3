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
#include <optional>
#include <vector>

#include "rigsense/audio/keyword_recognizer.hpp"
#include "rigsense/rig/module.hpp"
#include "utterance_cutter.hpp"

namespace rigsense::rig {
namespace {

class SpeechModule final : public Module {
 public:
  std::string name() const override { return "speech"; }

  void process(const FrameSet& set, bool, ModuleContext& context) override {
    collect_finished(context);
    // One phrase per set: V28 holds one utterance, and each must reach a published F22.
    if (!hits_.empty()) {
      context.world.set_speech(set.timestamp_s, hits_.front());
      context.sources.set("speech", {cutter_.sensor()});
      hits_.pop_front();
      heard_any_ = true;
    }
    const std::vector<const Frame*> blocks = cutter_.front_audio(set);
    if (!blocks.empty()) {
      if (!load(cutter_.rate_hz(), context)) return;
      if (!heard_any_)
        context.sources.set("speech", {cutter_.sensor()}, "listening: no phrase of the dictionary heard yet");
      cutter_.add_all(blocks, context.threshold("speech_level", 0.01));
    }
    worker_.recognise_next(cutter_, recognizer_ ? &*recognizer_ : nullptr);
  }

 private:
  /// Loads the recogniser on the first audio; false (and V28 invalid, saying why) if it cannot.
  bool load(double rate_hz, ModuleContext& context) {
    if (!recognizer_ && load_error_.empty()) {
      try {
        audio::KeywordRecognizerOptions options;
        if (std::abs(rate_hz - options.sample_rate_hz) > 1e-6) {
          load_error_ = "the speech model needs 16 kHz audio, " + cutter_.sensor() + " gives " +
                        std::to_string(rate_hz);
        } else {
          recognizer_.emplace(context.speech_dictionary, options);
        }
      } catch (const std::exception& e) {
        load_error_ = std::string("speech recognition unavailable: ") + e.what();
      }
    }
    if (load_error_.empty()) return true;
    context.sources.set("speech", {}, load_error_);
    return false;
  }

  void collect_finished(ModuleContext& context) {
    const auto hits = worker_.take_finished(context.sources, {"speech"}, {cutter_.sensor()});
    if (!hits) return;
    for (const auto& hit : *hits) {
      world::Speech speech;
      speech.text = hit.phrase;
      const auto& phrases = recognizer_->phrases();
      for (std::size_t i = 0; i < phrases.size(); ++i) {
        if (phrases[i].id == hit.id) speech.id = int(i);
      }
      hits_.push_back(speech);
    }
  }

  UtteranceCutter cutter_;
  std::optional<audio::KeywordRecognizer> recognizer_;
  std::string load_error_;
  bool heard_any_ = false;
  std::deque<world::Speech> hits_;  // recognised, not yet written to V28, oldest first
  // Last: destroyed first, so it waits for the work that uses recognizer_.
  UtteranceWorker<std::vector<audio::KeywordHit>> worker_;
};

}  // namespace

std::unique_ptr<Module> make_speech_module() { return std::make_unique<SpeechModule>(); }

}  // namespace rigsense::rig
