#pragma once
// C-SVC (report 001 eq 3-5; Chang & Lin, libsvm 3.24) behind a small RAII wrapper.
//
// Every kernel goes to libsvm as a precomputed Gram matrix that we build densely (Eigen), so one
// code path serves
//   linear       K(x, y) = x . y
//   rbf          K(x, y) = exp(-gamma |x - y|^2)
//   chi2         K(x, y) = exp(-gamma chi2(x, y)),  chi2 = sum (x_i - y_i)^2 / (x_i + y_i)
// and prediction needs the kernel against the support vectors only (a dense matrix-vector
// product), which is much faster than libsvm's sparse dot products on 3776-long histograms.
// Multi-class is libsvm's one-against-one with voting; probabilities are libsvm's (Platt
// sigmoids per pair, coupled by Wu, Lin & Weng 2004), trained with an internal 5-fold CV whose
// shuffle uses rand(): we seed it with srand(options.seed) before training, which is global
// state (documented; training is not thread-safe for that reason).
//
// Memory: training holds an N x (N + 2) node table (16 bytes each), about 2 MB for N = 360 and
// 400 MB for N = 5000; the trained model keeps only the support vectors.
#include <opencv2/core.hpp>

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::face {

enum class SvmKernel { linear, rbf, chi2 };
SvmKernel svm_kernel_from_name(const std::string& name, const char* argument = "kernel");
const char* svm_kernel_name(SvmKernel kernel);

enum class FeatureScaling {
  none,
  min_max,  ///< each feature to [0, 1] over the training set (libsvm's svm-scale -l 0 -u 1)
};

struct SvmOptions {
  SvmKernel kernel = SvmKernel::linear;
  double C = 1.0;
  /// rbf / chi2 width; 0 picks 1 / (D var(X)) for rbf (scikit-learn's 'scale') and
  /// 1 / mean chi2 over training pairs for chi2 (Zhang et al. 2007).
  double gamma = 0.0;
  bool probability = true;  ///< train Platt sigmoids so predict_probability works
  FeatureScaling scaling = FeatureScaling::none;
  double tolerance = 1e-3;  ///< libsvm eps
  double cache_mb = 100;
  uint32_t seed = 0;  ///< for the probability training's internal CV shuffle

  void check(const char* argument = "svm options") const {
    require(std::isfinite(C) && C > 0, argument, "C must be positive, got ", C);
    require(std::isfinite(gamma) && gamma >= 0, argument, "gamma must be >= 0 (0: automatic), got ", gamma);
    require(std::isfinite(tolerance) && tolerance > 0, argument, "tolerance must be positive, got ",
            tolerance);
    require(std::isfinite(cache_mb) && cache_mb > 0, argument, "cache_mb must be positive, got ", cache_mb);
  }
};

class SvmClassifier {
 public:
  explicit SvmClassifier(const SvmOptions& options = {});
  ~SvmClassifier();
  SvmClassifier(SvmClassifier&&) noexcept;
  SvmClassifier& operator=(SvmClassifier&&) noexcept;
  SvmClassifier(const SvmClassifier&) = delete;
  SvmClassifier& operator=(const SvmClassifier&) = delete;

  /// `features`: N x D, CV_32F or CV_64F, finite (chi2: also >= 0); `labels`: N ints, at least
  /// two distinct values. Throws InvalidArgument naming the argument otherwise.
  void train(const cv::Mat& features, const std::vector<int>& labels);

  bool trained() const;
  const SvmOptions& options() const;
  double gamma() const;       ///< the value used (resolved when options().gamma == 0)
  int feature_count() const;  ///< D
  int support_vector_count() const;
  const std::vector<int>& classes() const;  ///< sorted labels; columns of predict_probability

  /// One sample (D values): the one-against-one vote winner.
  int predict(const float* sample) const;
  std::vector<int> predict(const cv::Mat& features) const;
  /// N x classes().size() CV_64F, rows sum to 1. Throws unless trained with probability = true.
  cv::Mat predict_probability(const cv::Mat& features) const;
  /// Probabilities of one sample, in classes() order.
  std::vector<double> predict_probability(const float* sample) const;

  /// Binary file (a rigsense header, the support vectors, libsvm's model text, checksums).
  void save(const std::string& path) const;
  static SvmClassifier load(const std::string& path);
  void write(std::ostream& out) const;
  static SvmClassifier read(std::istream& in, const std::string& source_name);

 private:
  struct Model;
  std::unique_ptr<Model> model_;
  SvmOptions options_;
};

/// Accuracy of `options` under the given folds (stratified_folds / leave_one_group_out_folds).
double svm_cross_validation_accuracy(const SvmOptions& options, const cv::Mat& features,
                                     const std::vector<int>& labels, const std::vector<int>& folds);

struct SvmGridSearchResult {
  double best_C = 0, best_gamma = 0, best_accuracy = -1;
  struct Cell {
    double C, gamma, accuracy;
  };
  std::vector<Cell> cells;  ///< every (C, gamma) tried, in the order tried
};

/// Cross-validated grid search over C x gamma (gamma ignored for linear: pass {0}); ties keep the
/// first (smallest C, then smallest gamma, as listed). Probability training is switched off
/// inside the search (it does not change the votes) to save time.
SvmGridSearchResult svm_grid_search(const SvmOptions& base, const cv::Mat& features,
                                    const std::vector<int>& labels, const std::vector<int>& folds,
                                    const std::vector<double>& Cs, const std::vector<double>& gammas);

}  // namespace rigsense::face
