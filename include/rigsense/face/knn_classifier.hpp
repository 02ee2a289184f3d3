#pragma once
// k-nearest-neighbour classifier on FLANN (Muja & Lowe 2009) over the same descriptors as the
// SVM: chi-square distance (the LBPH recogniser's, Ahonen et al. 2004) or squared Euclidean.
// Exact linear search by default; randomised kd-trees (trees > 0) trade exactness for speed on
// large galleries. Prediction: the majority label of the k nearest, ties broken by the smaller
// summed distance; probability = vote fraction.
#include <opencv2/core.hpp>

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::face {

enum class KnnDistance { chi2, l2 };
KnnDistance knn_distance_from_name(const std::string& name, const char* argument = "distance");

struct KnnOptions {
  int k = 1;
  KnnDistance distance = KnnDistance::chi2;
  int trees = 0;    ///< 0: exact linear search; > 0: FLANN randomised kd-trees
  int checks = 64;  ///< leaves visited per query with trees
  uint32_t seed = 0;

  void check(const char* argument = "knn options") const {
    require(k >= 1, argument, "k must be >= 1, got ", k);
    require(trees >= 0 && trees <= 64, argument, "trees must be in [0, 64], got ", trees);
    require(checks >= 1, argument, "checks must be >= 1, got ", checks);
  }
};

class KnnClassifier {
 public:
  explicit KnnClassifier(const KnnOptions& options = {});
  ~KnnClassifier();
  KnnClassifier(KnnClassifier&&) noexcept;
  KnnClassifier& operator=(KnnClassifier&&) noexcept;

  /// `features` N x D (CV_32F/CV_64F, finite; chi2: >= 0), `labels` N ints; k <= N. Unlike the
  /// SVM, one class is accepted (a gallery of one person is a valid kNN model).
  void train(const cv::Mat& features, const std::vector<int>& labels);
  bool trained() const;
  const KnnOptions& options() const { return options_; }
  const std::vector<int>& classes() const;
  int feature_count() const;

  std::vector<int> predict(const cv::Mat& features) const;
  cv::Mat predict_probability(const cv::Mat& features) const;  ///< N x classes CV_64F
  /// Indices (into the training rows) and distances of the k nearest of each row.
  void neighbours(const cv::Mat& features, cv::Mat& indices /*CV_32S*/, cv::Mat& distances /*CV_32F*/) const;

  void save(const std::string& path) const;
  static KnnClassifier load(const std::string& path);
  void write(std::ostream& out) const;
  static KnnClassifier read(std::istream& in, const std::string& source_name);

 private:
  struct Index;
  KnnOptions options_;
  std::unique_ptr<Index> index_;
};

}  // namespace rigsense::face
