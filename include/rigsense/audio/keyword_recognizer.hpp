#pragma once
// Keywords and short sentences from a customisable dictionary (report 001, section 3.5: "a
// dictionary is designed to store the predefined key words and related short sentences"), over
// Debian's pocketsphinx (libpocketsphinx-dev 5prealpha + pocketsphinx-en-us).
//
// Dictionary file, one phrase per line (blank lines and lines starting with '#' are skipped):
//     [ID:] phrase words [/threshold/]
// e.g. "greet: hello robot /1e-20/". ID is the phrase's speech_ID (the seed's); without one the
// phrase itself is the id. The threshold is pocketsphinx's keyword-spotting threshold (larger
// accepts less). ../shared/reference/keywords/kws.c uses 1e-20 with -kws_plp 1e-10; the default
// here is 1e-10, measured to reject more sentences outside the dictionary (docs/audio.md).
// A file starting with "#JSGF" is a JSGF grammar instead: the hypothesis of each utterance is
// returned (the grammar forces a match, so it cannot reject sentences outside it: use the
// keyword list for that).
//
// Compiled only with pocketsphinx (RIGSENSE_HAVE_POCKETSPHINX in rigsense_core); without it the
// constructor throws FileError and keyword_recognition_available() is false.
#include <memory>
#include <string>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::audio {

struct KeywordRecognizerOptions {
  std::string model_dir = "/usr/share/pocketsphinx/model/en-us";  ///< holds en-us/ and cmudict-en-us.dict
  /// For phrases without /threshold/. 1e-10: on espeak-ng speech (5 dithers x 14 sentences
  /// outside the dictionary) 1 false alarm against 11 at the reference's 1e-20, every positive
  /// found (docs/audio.md).
  double default_threshold = 1e-10;
  double phone_loop_probability = 1e-10;  ///< -kws_plp
  double sample_rate_hz = 16000.0;        ///< the acoustic model's rate: input must match
  /// Silence put before the audio of each call (times stay relative to the audio): a phrase at
  /// the very start was missed without it ("turn left. hello robot." gave only 'hello robot').
  double leading_silence_s = 0.3;

  void check(const char* argument = "keyword_options") const {
    require(!model_dir.empty(), argument, "model_dir is empty");
    require(default_threshold > 0 && default_threshold <= 1, argument,
            "default_threshold must be in (0, 1], got ", default_threshold);
    require(phone_loop_probability > 0 && phone_loop_probability <= 1, argument,
            "phone_loop_probability must be in (0, 1], got ", phone_loop_probability);
    require(leading_silence_s >= 0 && leading_silence_s <= 5, argument,
            "leading_silence_s must be in [0, 5], got ", leading_silence_s);
  }
};

struct KeywordPhrase {
  std::string id;
  std::string phrase;
  double threshold = 1e-10;
};

struct KeywordHit {
  std::string phrase;             ///< as written in the dictionary (lower case)
  std::string id;                 ///< the dictionary's id for it (speech_ID)
  double start_s = 0, end_s = 0;  ///< from the start of the audio given to recognize()
  double score = 0;               ///< pocketsphinx path score (log domain, larger is better)
};

/// Parses a keyword dictionary (the format above); throws FileError naming file and line.
std::vector<KeywordPhrase> read_keyword_dictionary(const std::string& path, double default_threshold = 1e-10);

/// True when rigsense_core was built with pocketsphinx.
bool keyword_recognition_available();

class KeywordRecognizer {
 public:
  /// Loads the model and the dictionary. Throws FileError when pocketsphinx is absent, the model
  /// or dictionary cannot be read, and InvalidArgument for a word missing from the
  /// pronouncing dictionary (named in the message).
  explicit KeywordRecognizer(const std::string& dictionary_path,
                             const KeywordRecognizerOptions& options = {});
  ~KeywordRecognizer();
  KeywordRecognizer(KeywordRecognizer&&) noexcept;
  KeywordRecognizer& operator=(KeywordRecognizer&&) noexcept;

  /// Phrases found in mono `samples` ([-1, 1]) in order of time. `sample_rate_hz` must be the
  /// model's (16 kHz): InvalidArgument otherwise, and for NaN samples.
  std::vector<KeywordHit> recognize(const float* samples, size_t count, double sample_rate_hz);

  const std::vector<KeywordPhrase>& phrases() const;
  std::string mode() const;  ///< "kws" or "jsgf"

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rigsense::audio
