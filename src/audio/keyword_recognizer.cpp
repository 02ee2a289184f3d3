// KeywordRecognizer over pocketsphinx 5prealpha: keyword spotting (ps_set_kws) for a phrase
// list, or a JSGF grammar (ps_set_jsgf_file). Settings from ../shared/reference/keywords/kws.c.
// Compiled only with RIGSENSE_HAVE_POCKETSPHINX; pocketsphinx's own logging is switched off
// (the library never prints).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "rigsense/audio/keyword_recognizer.hpp"

#ifdef RIGSENSE_HAVE_POCKETSPHINX
#include <pocketsphinx.h>
#include <sphinxbase/ckd_alloc.h>
#include <sphinxbase/cmn.h>
#include <sphinxbase/err.h>
#include <sphinxbase/feat.h>
#endif

namespace rigsense::audio {

#ifdef RIGSENSE_HAVE_POCKETSPHINX

bool keyword_recognition_available() { return true; }

namespace {
bool is_jsgf(const std::string& path) {
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  return first.rfind("#JSGF", 0) == 0;
}

std::string format_threshold(double threshold) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", threshold);
  return text;
}
}  // namespace

struct KeywordRecognizer::Impl {
  KeywordRecognizerOptions options;
  std::vector<KeywordPhrase> phrases;
  bool jsgf = false;
  cmd_ln_t* config = nullptr;
  ps_decoder_t* decoder = nullptr;
  // The live cepstral mean right after loading: restored at each recognize() so that calls do
  // not depend on the audio of earlier calls (measured: "hello there" after "turn the light off"
  // gave 'turn left', alone it gives nothing).
  std::vector<mfcc_t> initial_cepstral_mean;

  ~Impl() {
    if (decoder) ps_free(decoder);
    if (config) cmd_ln_free_r(config);
  }

  const KeywordPhrase* find(const std::string& phrase) const {
    for (const auto& p : phrases)
      if (p.phrase == phrase) return &p;
    return nullptr;
  }
};

KeywordRecognizer::KeywordRecognizer(const std::string& dictionary_path,
                                     const KeywordRecognizerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.check();
  impl_->options = options;
  namespace fs = std::filesystem;
  if (!fs::exists(dictionary_path))
    throw FileError("keyword dictionary: " + dictionary_path + ": cannot open");
  const std::string hmm = options.model_dir + "/en-us", dict = options.model_dir + "/cmudict-en-us.dict";
  if (!fs::exists(hmm) || !fs::exists(dict))
    throw FileError("keyword recognizer: acoustic model not found under " + options.model_dir +
                    " (install pocketsphinx-en-us)");
  err_set_logfp(nullptr);
  const std::string plp = format_threshold(options.phone_loop_probability);
  impl_->config = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-dict", dict.c_str(), "-logfn",
                              "/dev/null", "-kws_plp", plp.c_str(), nullptr);
  if (!impl_->config) throw FileError("keyword recognizer: pocketsphinx rejected its configuration");
  impl_->decoder = ps_init(impl_->config);
  if (!impl_->decoder)
    throw FileError("keyword recognizer: pocketsphinx could not load " + options.model_dir);

  impl_->jsgf = is_jsgf(dictionary_path);
  if (impl_->jsgf) {
    if (ps_set_jsgf_file(impl_->decoder, "rigsense", dictionary_path.c_str()) < 0)
      throw FileError("keyword recognizer: " + dictionary_path +
                      ": not a valid JSGF grammar (or a word is missing"
                      " from the pronouncing dictionary)");
  } else {
    impl_->phrases = read_keyword_dictionary(dictionary_path, options.default_threshold);
    for (const auto& p : impl_->phrases) {
      std::istringstream words(p.phrase);
      std::string word;
      while (words >> word) {
        char* pronunciation = ps_lookup_word(impl_->decoder, word.c_str());
        require(pronunciation != nullptr, "dictionary", "the word '", word, "' of '", p.phrase,
                "' is not in the pronouncing dictionary ", dict);
        ckd_free(pronunciation);
      }
    }
    // pocketsphinx reads the keyword list from a file: write ours (ids stripped) to a temp one.
    std::random_device entropy;
    const fs::path list = fs::temp_directory_path() / ("rigsense_kws_" + std::to_string(entropy()) + ".txt");
    {
      std::ofstream out(list);
      for (const auto& p : impl_->phrases) out << p.phrase << " /" << format_threshold(p.threshold) << "/\n";
      if (!out) throw FileError("keyword recognizer: cannot write " + list.string());
    }
    const int status = ps_set_kws(impl_->decoder, "rigsense", list.c_str());
    std::error_code ignored;
    fs::remove(list, ignored);
    if (status < 0)
      throw FileError("keyword recognizer: pocketsphinx rejected the keyword list " + dictionary_path);
  }
  ps_set_search(impl_->decoder, "rigsense");
  feat_t* features = ps_get_feat(impl_->decoder);
  if (features && features->cmn_struct) {
    impl_->initial_cepstral_mean.resize(size_t(features->cmn_struct->veclen));
    cmn_live_get(features->cmn_struct, impl_->initial_cepstral_mean.data());
  }
}

KeywordRecognizer::~KeywordRecognizer() = default;
KeywordRecognizer::KeywordRecognizer(KeywordRecognizer&&) noexcept = default;
KeywordRecognizer& KeywordRecognizer::operator=(KeywordRecognizer&&) noexcept = default;

const std::vector<KeywordPhrase>& KeywordRecognizer::phrases() const { return impl_->phrases; }
std::string KeywordRecognizer::mode() const { return impl_->jsgf ? "jsgf" : "kws"; }

std::vector<KeywordHit> KeywordRecognizer::recognize(const float* samples, size_t count,
                                                     double sample_rate_hz) {
  require(sample_rate_hz == impl_->options.sample_rate_hz, "sample_rate_hz", "must be the model's ",
          impl_->options.sample_rate_hz, " Hz, got ", sample_rate_hz, " (resample to 16 kHz mono first)");
  require(count == 0 || samples != nullptr, "samples", "is null");
  const size_t pad = size_t(std::lround(impl_->options.leading_silence_s * sample_rate_hz));
  std::vector<int16> pcm(pad + count, 0);
  for (size_t i = 0; i < count; ++i) {
    require(std::isfinite(samples[i]), "samples", "contains a non-finite value at ", i);
    pcm[pad + i] = int16(std::lround(std::clamp(double(samples[i]) * 32768.0, -32768.0, 32767.0)));
  }
  const double pad_s = double(pad) / sample_rate_hz;
  ps_decoder_t* ps = impl_->decoder;
  constexpr double frames_per_s = 100.0;  // pocketsphinx's default -frate
  std::vector<KeywordHit> hits;
  // Segment frames count from the start of the stream across utterance restarts (measured on
  // 5prealpha): a new stream per call makes them relative to this call's audio.
  const auto end_utterance = [&] { ps_end_utt(ps); };
  const auto collect = [&](const char* hypothesis, int32 score) {
    for (ps_seg_t* seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
      const char* word = ps_seg_word(seg);
      if (!word) continue;
      std::string text = word;
      while (!text.empty() && text.back() == ' ') text.pop_back();     // kws words end with a space
      if (text.empty() || text[0] == '<' || text[0] == '[') continue;  // <s>, </s>, <sil>, [NOISE]
      int start_frame = 0, end_frame = 0;
      ps_seg_frames(seg, &start_frame, &end_frame);
      KeywordHit hit;
      hit.phrase = text;
      const KeywordPhrase* known = impl_->find(text);
      hit.id = known ? known->id : text;
      hit.start_s = std::max(0.0, double(start_frame) / frames_per_s - pad_s);
      hit.end_s = std::max(0.0, double(end_frame + 1) / frames_per_s - pad_s);
      // The same keyword can be reported twice around an utterance restart: keep one.
      if (!impl_->jsgf && !hits.empty() && hits.back().phrase == text && hit.start_s < hits.back().end_s)
        continue;
      hit.score = score;
      if (impl_->jsgf) {
        // A grammar yields words: report the whole hypothesis once, spanning its words.
        if (!hits.empty() && hits.back().score == score && hits.back().id == "__utt__") {
          hits.back().end_s = hit.end_s;
          continue;
        }
        hit.id = "__utt__";
      }
      hits.push_back(hit);
    }
    if (impl_->jsgf && !hits.empty() && hits.back().id == "__utt__")
      hits.back().phrase = hits.back().id = hypothesis;
  };
  ps_start_stream(ps);
  feat_t* features = ps_get_feat(ps);
  if (features && features->cmn_struct && !impl_->initial_cepstral_mean.empty())
    cmn_live_set(features->cmn_struct, impl_->initial_cepstral_mean.data());
  ps_start_utt(ps);
  constexpr size_t chunk = 512;
  for (size_t done = 0; done < pcm.size(); done += chunk) {
    const size_t n = std::min(chunk, pcm.size() - done);
    ps_process_raw(ps, pcm.data() + done, n, FALSE, FALSE);
    if (impl_->jsgf) continue;
    int32 score = 0;
    const char* hypothesis = ps_get_hyp(ps, &score);
    if (hypothesis) {
      collect(hypothesis, score);
      end_utterance();  // restart so the keyword is not reported again
      ps_start_utt(ps);
    }
  }
  end_utterance();
  int32 score = 0;
  const char* hypothesis = ps_get_hyp(ps, &score);
  if (hypothesis && *hypothesis) collect(hypothesis, score);
  return hits;
}

#else  // no pocketsphinx

bool keyword_recognition_available() { return false; }

struct KeywordRecognizer::Impl {};

KeywordRecognizer::KeywordRecognizer(const std::string&, const KeywordRecognizerOptions&) {
  throw FileError(
      "keyword recognizer: rigsense was built without pocketsphinx (install libpocketsphinx-dev and "
      "pocketsphinx-en-us, then reconfigure)");
}
KeywordRecognizer::~KeywordRecognizer() = default;
KeywordRecognizer::KeywordRecognizer(KeywordRecognizer&&) noexcept = default;
KeywordRecognizer& KeywordRecognizer::operator=(KeywordRecognizer&&) noexcept = default;
const std::vector<KeywordPhrase>& KeywordRecognizer::phrases() const {
  static const std::vector<KeywordPhrase> none;
  return none;
}
std::string KeywordRecognizer::mode() const { return "none"; }
std::vector<KeywordHit> KeywordRecognizer::recognize(const float*, size_t, double) { return {}; }

#endif

}  // namespace rigsense::audio
