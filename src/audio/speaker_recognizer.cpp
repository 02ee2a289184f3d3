// Speaker identification by per-speaker diagonal GMMs over MFCCs (speaker_recognizer.hpp).
#include "rigsense/audio/speaker_recognizer.hpp"

#include <opencv2/ml.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

namespace rigsense::audio {

struct SpeakerRecognizer::Models {
  std::vector<cv::Ptr<cv::ml::EM>> per_class;  // in classes_ order
};

SpeakerRecognizer::SpeakerRecognizer(const SpeakerRecognizerOptions& options)
    : options_(options), models_(std::make_unique<Models>()) {
  options_.check();
}
SpeakerRecognizer::~SpeakerRecognizer() = default;
SpeakerRecognizer::SpeakerRecognizer(SpeakerRecognizer&&) noexcept = default;
SpeakerRecognizer& SpeakerRecognizer::operator=(SpeakerRecognizer&&) noexcept = default;

bool SpeakerRecognizer::trained() const { return !models_->per_class.empty(); }

cv::Mat SpeakerRecognizer::features(const float* samples, std::size_t count) const {
  std::vector<double> energy_db;
  const cv::Mat all = mfcc(samples, count, options_.mfcc, &energy_db);
  if (all.empty()) return cv::Mat(0, options_.mfcc.coefficients - 1, CV_64F);
  const double loudest = *std::max_element(energy_db.begin(), energy_db.end());
  // Relative to the loudest frame, and above an absolute floor so that silence has no voice.
  const double floor_db = options_.min_rms_dbfs + 10 * std::log10(double(options_.mfcc.frame_samples()));
  cv::Mat voiced;
  for (int t = 0; t < all.rows; ++t) {
    const double e = energy_db[std::size_t(t)];
    if (e >= loudest - options_.voiced_range_db && e >= floor_db)
      voiced.push_back(all.row(t).colRange(1, all.cols));
  }
  if (voiced.empty()) return cv::Mat(0, options_.mfcc.coefficients - 1, CV_64F);
  return voiced;
}

namespace {

void check_audio(const float* samples, std::size_t count, double rate_hz, const MfccOptions& o,
                 const std::string& what) {
  require(std::abs(rate_hz - o.sample_rate_hz) < 1e-6, what.c_str(), "sample rate must be ", o.sample_rate_hz,
          " Hz (the model's), got ", rate_hz);
  for (std::size_t i = 0; i < count; ++i)
    require(std::isfinite(samples[i]), what.c_str(), "sample ", i, " is not finite");
}

/// The options a saved model carries, each with its name in the file: one list for save and load.
/// (seed and max_iterations only matter when training.) `Options` is const when saving.
template <typename Options, typename Visit>
void visit_saved_options(Options& o, Visit visit) {
  visit("sample_rate_hz", o.mfcc.sample_rate_hz);
  visit("frame_s", o.mfcc.frame_s);
  visit("hop_s", o.mfcc.hop_s);
  visit("fft_size", o.mfcc.fft_size);
  visit("mel_bands", o.mfcc.mel_bands);
  visit("coefficients", o.mfcc.coefficients);
  visit("low_hz", o.mfcc.low_hz);
  visit("high_hz", o.mfcc.high_hz);
  visit("pre_emphasis", o.mfcc.pre_emphasis);
  visit("components", o.components);
  visit("voiced_range_db", o.voiced_range_db);
  visit("min_voiced_frames", o.min_voiced_frames);
  visit("min_rms_dbfs", o.min_rms_dbfs);
}

}  // namespace

void SpeakerRecognizer::train(const std::vector<std::vector<float>>& utterances,
                              const std::vector<int>& labels, double sample_rate_hz) {
  require(utterances.size() == labels.size(), "labels", "need one label per utterance, got ", labels.size(),
          " for ", utterances.size());
  std::map<int, cv::Mat> frames_of;
  for (std::size_t i = 0; i < utterances.size(); ++i) {
    check_audio(utterances[i].data(), utterances[i].size(), sample_rate_hz, options_.mfcc,
                "utterances[" + std::to_string(i) + "]");
    const cv::Mat f = features(utterances[i].data(), utterances[i].size());
    if (!f.empty()) frames_of[labels[i]].push_back(f);
  }
  require(frames_of.size() >= 2, "labels",
          "need utterances of at least two speakers with voiced frames, got ", frames_of.size());
  auto models = std::make_unique<Models>();
  std::vector<int> classes;
  for (const auto& [label, frames] : frames_of) {
    require(frames.rows >= 10 * options_.components, "labels", "speaker ", label, " has ", frames.rows,
            " voiced frames, too few for ", options_.components, " components (need ",
            10 * options_.components, ")");
    cv::Ptr<cv::ml::EM> em = cv::ml::EM::create();
    em->setClustersNumber(options_.components);
    em->setCovarianceMatrixType(cv::ml::EM::COV_MAT_DIAGONAL);
    em->setTermCriteria(
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, options_.max_iterations, 1e-6));
    cv::theRNG().state = std::uint64_t(options_.seed) + 0x9E3779B97F4A7C15ULL;  // k-means initialisation
    if (!em->trainEM(frames))
      throw InvalidArgument("labels: EM did not converge for speaker " + std::to_string(label));
    models->per_class.push_back(em);
    classes.push_back(label);
  }
  models_ = std::move(models);
  classes_ = std::move(classes);
}

SpeakerRecognition SpeakerRecognizer::recognize(const float* samples, std::size_t count,
                                                double sample_rate_hz) const {
  check_audio(samples, count, sample_rate_hz, options_.mfcc, "samples");
  SpeakerRecognition r;
  if (!trained()) return r;
  const cv::Mat f = features(samples, count);
  r.voiced_frames = f.rows;
  if (f.rows < options_.min_voiced_frames) return r;
  for (const auto& em : models_->per_class) {
    double sum = 0;
    for (int t = 0; t < f.rows; ++t) sum += em->predict2(f.row(t), cv::noArray())[0];
    r.log_likelihoods.push_back(sum / f.rows);
  }
  const auto best = std::max_element(r.log_likelihoods.begin(), r.log_likelihoods.end());
  double normaliser = 0;
  for (double l : r.log_likelihoods) normaliser += std::exp(l - *best);
  r.success = true;
  r.label = classes_[std::size_t(best - r.log_likelihoods.begin())];
  r.mean_log_likelihood = *best;
  r.probability = 1.0 / normaliser;
  return r;
}

void SpeakerRecognizer::save(const std::string& path) const {
  require(trained(), "path", "the recogniser is not trained");
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw FileError(path + ": cannot be written");
  fs << "format"
     << "rigsense-speaker-1";
  visit_saved_options(options_, [&](const char* name, const auto& value) { fs << name << value; });
  fs << "classes" << classes_;
  for (std::size_t i = 0; i < classes_.size(); ++i) {
    fs << "model_" + std::to_string(i) << "{";
    models_->per_class[i]->write(fs);
    fs << "}";
  }
}

SpeakerRecognizer SpeakerRecognizer::load(const std::string& path) {
  if (!std::ifstream(path).good()) throw FileError(path + ": cannot be read");
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw FileError(path + ": not a speaker model (" + e.what() + ")");
  }
  if (!fs.isOpened()) throw FileError(path + ": cannot be read");
  if (std::string(fs["format"]) != "rigsense-speaker-1")
    throw FileError(path + ": not a rigsense speaker model (format rigsense-speaker-1)");
  SpeakerRecognizerOptions o;
  visit_saved_options(o, [&](const char* name, auto& value) { fs[name] >> value; });
  SpeakerRecognizer r(o);
  fs["classes"] >> r.classes_;
  if (r.classes_.size() < 2) throw FileError(path + ": fewer than two speakers");
  for (std::size_t i = 0; i < r.classes_.size(); ++i) {
    const cv::FileNode node = fs["model_" + std::to_string(i)];
    if (node.empty()) throw FileError(path + ": model_" + std::to_string(i) + " is missing");
    cv::Ptr<cv::ml::EM> em = cv::ml::EM::create();
    em->read(node);
    if (!em->isTrained())
      throw FileError(path + ": model_" + std::to_string(i) + " is not a trained mixture");
    r.models_->per_class.push_back(em);
  }
  return r;
}

}  // namespace rigsense::audio
