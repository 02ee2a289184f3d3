#pragma once
// Identity and expression recognition (report 001 §3.4): face -> aligned crop -> spatially
// enhanced LBP histogram -> SVM (or kNN). The same class serves both tasks; only the options
// differ (identity_recognizer_options(), expression_recognizer_options()).
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/face/face_alignment.hpp"
#include "rigsense/face/knn_classifier.hpp"
#include "rigsense/face/lbp_histogram.hpp"
#include "rigsense/face/svm_classifier.hpp"

namespace rigsense::face {

enum class FaceInput {
  detect,   ///< run the detector (and eye alignment) on each image
  cropped,  ///< images are already face crops (e.g. AT&T/ORL); resized to the crop size if one is set
};

enum class ClassifierKind { svm, knn };

struct FaceRecognizerOptions {
  FaceInput input = FaceInput::detect;
  FaceAlignmentOptions alignment;
  /// With input = cropped: false keeps each crop's own size (the grid adapts), true resizes it
  /// to alignment.crop_width_px x crop_height_px first.
  bool resize_cropped = true;
  LbpHistogramOptions histogram;
  ClassifierKind classifier = ClassifierKind::svm;
  SvmOptions svm;
  KnnOptions knn;

  void check(const char* argument = "recognizer options") const {
    alignment.check(argument);
    histogram.check(argument);
    svm.check(argument);
    knn.check(argument);
  }
};

/// Identity: u2 (8, 1), 8x8 cells, linear SVM, C = 1 (99 % on AT&T/ORL, docs/face-lbp.md).
FaceRecognizerOptions identity_recognizer_options();
/// Expression: u2 (8, 2), 8x8 cells of the detector box, linear SVM, C = 10 (docs/face-lbp.md).
FaceRecognizerOptions expression_recognizer_options();

/// The region of an image a recogniser is given for a face found by landmarks (the runner's
/// face_recognition module, rigsense-extract): the square centred on the points' bounds, of side
/// `side_per_extent` times their larger side, clipped to the image. The recogniser's own detector
/// runs again inside it, so the crop is made as in training (FaceRecognizer::train crops by that
/// detector). Empty when `points_px` is.
cv::Rect recognition_region(const std::vector<Eigen::Vector2d>& points_px, const cv::Size& image_px,
                            double side_per_extent = 2.0);

struct FaceRecognition {
  bool success = false;  ///< false: no face found in the image
  int label = 0;
  double probability = 0;  ///< of `label` (SVM: Platt; kNN: vote fraction); NaN if not trained for it
  cv::Rect face_box_px;    ///< empty with input = cropped
  bool eyes_aligned = false;
};

struct FaceTrainingReport {
  int used = 0;
  std::vector<int> skipped;  ///< indices of images without a detected face
};

class FaceRecognizer {
 public:
  explicit FaceRecognizer(const FaceRecognizerOptions& options = identity_recognizer_options());
  ~FaceRecognizer();
  FaceRecognizer(FaceRecognizer&&) noexcept;
  FaceRecognizer& operator=(FaceRecognizer&&) noexcept;

  const FaceRecognizerOptions& options() const { return options_; }
  bool trained() const;
  const std::vector<int>& classes() const;

  /// The face crop of `image` (nullopt: no face), and, when `face` is given, the detection.
  std::optional<cv::Mat> crop(const cv::Mat& image, AlignedFace* face = nullptr) const;
  /// The 1 x L CV_32F descriptor of `image` (nullopt: no face).
  std::optional<cv::Mat> descriptor(const cv::Mat& image, AlignedFace* face = nullptr) const;

  /// Trains on the images with a face; throws InvalidArgument if fewer than two classes remain.
  FaceTrainingReport train(const std::vector<cv::Mat>& images, const std::vector<int>& labels);
  /// Trains on descriptors already computed with descriptor() (N x L).
  void train_descriptors(const cv::Mat& descriptors, const std::vector<int>& labels);

  FaceRecognition predict(const cv::Mat& image) const;
  /// Label and probability of one descriptor row.
  FaceRecognition predict_descriptor(const cv::Mat& descriptor) const;

  void save(const std::string& path) const;
  static FaceRecognizer load(const std::string& path);

 private:
  FaceRecognizerOptions options_;
  std::unique_ptr<FaceAligner> aligner_;  // null with input = cropped
  std::unique_ptr<SvmClassifier> svm_;
  std::unique_ptr<KnnClassifier> knn_;
};

}  // namespace rigsense::face
