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
#include <vector>

#include "rigsense/audio/keyword_recognizer.hpp"
#include "utterance_module.hpp"

namespace rigsense::rig {
namespace {

class SpeechModule final
    : public UtteranceModule<audio::KeywordRecognizer, std::vector<audio::KeywordHit>, world::Speech> {
 public:
  std::string name() const override { return "speech"; }

 private:
  std::string entry() const override { return "speech"; }
  std::string listening_note() const override { return "listening: no phrase of the dictionary heard yet"; }
  std::string load_failure_prefix() const override { return "speech recognition unavailable: "; }

  std::string load(double rate_hz, ModuleContext& context) override {
    audio::KeywordRecognizerOptions options;
    if (std::abs(rate_hz - options.sample_rate_hz) > 1e-6)
      return "the speech model needs 16 kHz audio, " + cutter().sensor() + " gives " +
             std::to_string(rate_hz);
    recognizer_.emplace(context.speech_dictionary, options);
    return "";
  }

  /// Each phrase found, as V28 holds it: its index in the dictionary and the phrase.
  void heard(const std::vector<audio::KeywordHit>& hits, std::deque<world::Speech>& out) override {
    for (const auto& hit : hits) {
      world::Speech speech;
      speech.text = hit.phrase;
      const auto& phrases = recognizer_->phrases();
      for (std::size_t i = 0; i < phrases.size(); ++i) {
        if (phrases[i].id == hit.id) speech.id = int(i);
      }
      out.push_back(speech);
    }
  }

  void write(double timestamp_s, const world::Speech& speech, ModuleContext& context) override {
    context.world.set_speech(timestamp_s, speech);
    context.sources.set("speech", {cutter().sensor()});
  }
};

}  // namespace

std::unique_ptr<Module> make_speech_module() { return std::make_unique<SpeechModule>(); }

}  // namespace rigsense::rig
