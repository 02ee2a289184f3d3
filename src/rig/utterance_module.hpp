#pragma once
// What the two modules on utterances (speech, F22; voice, F21) share: each frame set, the
// recognition the worker finished is collected; one recognised utterance is written to the world
// (one per set, so each reaches a published primitive); the front Kinect's new audio is cut into
// utterances once the recogniser has loaded; and the next closed utterance goes to the worker.
// A module says what its recogniser is, how it loads, and what it writes.
#include <deque>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/rig/module.hpp"
#include "utterance_cutter.hpp"

namespace rigsense::rig {

/// `Recognizer::recognize(samples, count, rate_hz)` returns a `Recognition`, which gives zero or
/// more `Heard` to write.
template <typename Recognizer, typename Recognition, typename Heard>
class UtteranceModule : public Module {
 public:
  void process(const FrameSet& set, bool, ModuleContext& context) final {
    if (const auto done = worker_.take_finished(context.sources, {entry()}, {cutter_.sensor()}))
      heard(*done, heard_);
    if (!heard_.empty()) {
      write(set.timestamp_s, heard_.front(), context);
      heard_any_ = true;
      heard_.pop_front();
    }
    const std::vector<const Frame*> blocks = cutter_.front_audio(set);
    if (!blocks.empty()) {
      if (!ready(cutter_.rate_hz(), context)) return;
      if (!heard_any_) context.sources.set(entry(), {cutter_.sensor()}, listening_note());
      cutter_.add_all(blocks, context.threshold("speech_level", 0.01));
    }
    worker_.recognise_next(cutter_, recognizer_ ? &*recognizer_ : nullptr);
  }

 protected:
  /// The world entry written ("speech", "voice_id") and its note until the first utterance.
  virtual std::string entry() const = 0;
  virtual std::string listening_note() const = 0;
  /// Emplaces recognizer_ for audio at `rate_hz`; returns why it cannot ("" when it did). What
  /// it throws is reported after load_failure_prefix().
  virtual std::string load(double rate_hz, ModuleContext& context) = 0;
  virtual std::string load_failure_prefix() const = 0;
  /// What one finished recognition gives to write, appended to `out` in order.
  virtual void heard(const Recognition& recognition, std::deque<Heard>& out) = 0;
  /// Writes one recognised utterance into the world state, stamped `timestamp_s`.
  virtual void write(double timestamp_s, const Heard& heard, ModuleContext& context) = 0;

  const UtteranceCutter& cutter() const { return cutter_; }
  std::optional<Recognizer> recognizer_;

 private:
  /// Loads the recogniser on the first audio; false (and the entry invalid, saying why) if it cannot.
  bool ready(double rate_hz, ModuleContext& context) {
    if (!recognizer_ && load_error_.empty()) {
      try {
        load_error_ = load(rate_hz, context);
      } catch (const std::exception& e) {
        load_error_ = load_failure_prefix() + e.what();
      }
      if (!load_error_.empty()) recognizer_.reset();
    }
    if (load_error_.empty()) return true;
    context.sources.set(entry(), {}, load_error_);
    return false;
  }

  UtteranceCutter cutter_;
  std::string load_error_;
  bool heard_any_ = false;
  std::deque<Heard> heard_;  ///< recognised, not yet written, oldest first
  // Last: destroyed first, so it waits for the work that uses recognizer_.
  UtteranceWorker<Recognition> worker_;
};

}  // namespace rigsense::rig
