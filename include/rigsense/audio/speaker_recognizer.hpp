#pragma once
// Who is speaking (report 001 V27 Voice_descriptor_id, F21 identifyVoice): text-independent
// speaker identification by one Gaussian mixture per speaker over MFCC frames (Reynolds & Rose,
// IEEE Trans. Speech Audio Process. 3(1), 1995), the classic baseline.
//
//   features: MFCC c_1..c_{C-1} (mfcc.hpp; c_0, the loudness, is left out) of the voiced frames,
//             those within voiced_range_db of the utterance's loudest frame and above min_rms_dbfs
//             (the RMS of the windowed, pre-emphasised frame, full scale = 1)
//   model s:  p_s(x) = sum_j w_j N(x; mu_j, diag(sigma_j^2)), fitted by EM (OpenCV ml::EM,
//             k-means initialised, diagonal covariances)
//   decision: s* = argmax_s L_s,  L_s = (1/T) sum_t ln p_s(x_t)  (mean frame log-likelihood)
//   probability of s*: exp(L_s*) / sum_s exp(L_s), the posterior with equal priors of one
//             "average" frame; in [0, 1], not calibrated over whole utterances (frames are not
//             independent), but larger when the speakers' models disagree more.
#include <memory>
#include <string>
#include <vector>

#include "rigsense/audio/mfcc.hpp"

namespace rigsense::audio {

struct SpeakerRecognizerOptions {
  MfccOptions mfcc;
  int components = 16;          ///< mixture components per speaker (8 was 1-2 in 24 worse, docs/audio.md)
  double voiced_range_db = 30;  ///< frames quieter than the loudest by more than this are skipped
  double min_rms_dbfs = -50;    ///< quieter frames are never voiced (silence gives no decision)
  int min_voiced_frames = 20;   ///< fewer (0.2 s at the default hop): no decision
  int max_iterations = 100;     ///< EM
  int seed = 0;                 ///< k-means initialisation

  void check(const char* argument = "speaker options") const {
    mfcc.check(argument);
    require(mfcc.coefficients >= 2, argument, "mfcc.coefficients must be >= 2 (c_0 is left out)");
    require(components >= 1 && components <= 256, argument, "components must be in [1, 256], got ",
            components);
    require(voiced_range_db > 0, argument, "voiced_range_db must be positive, got ", voiced_range_db);
    require(min_voiced_frames >= 1, argument, "min_voiced_frames must be >= 1, got ", min_voiced_frames);
    require(max_iterations >= 1, argument, "max_iterations must be >= 1, got ", max_iterations);
  }
};

struct SpeakerRecognition {
  bool success = false;  ///< false: too few voiced frames (silence, too short) or not trained
  int label = 0;
  double probability = 0;
  double mean_log_likelihood = 0;  ///< L_s* per frame
  int voiced_frames = 0;
  std::vector<double> log_likelihoods;  ///< L_s per speaker, in classes() order
};

class SpeakerRecognizer {
 public:
  explicit SpeakerRecognizer(const SpeakerRecognizerOptions& options = {});
  ~SpeakerRecognizer();
  SpeakerRecognizer(SpeakerRecognizer&&) noexcept;
  SpeakerRecognizer& operator=(SpeakerRecognizer&&) noexcept;

  const SpeakerRecognizerOptions& options() const { return options_; }
  bool trained() const;
  const std::vector<int>& classes() const { return classes_; }

  /// The voiced frames' features (T x (C-1) CV_64F) of one utterance at options.mfcc's rate.
  cv::Mat features(const float* samples, std::size_t count) const;

  /// One model per label from the utterances with that label (any number, any length); throws
  /// InvalidArgument naming the utterance or label that is wrong (a rate other than the options',
  /// NaN samples, fewer than two labels, a speaker with too few voiced frames for its mixture).
  void train(const std::vector<std::vector<float>>& utterances, const std::vector<int>& labels,
             double sample_rate_hz);

  SpeakerRecognition recognize(const float* samples, std::size_t count, double sample_rate_hz) const;

  void save(const std::string& path) const;
  /// Throws FileError naming the file and what is wrong with it.
  static SpeakerRecognizer load(const std::string& path);

 private:
  struct Models;
  SpeakerRecognizerOptions options_;
  std::vector<int> classes_;
  std::unique_ptr<Models> models_;
};

}  // namespace rigsense::audio
