// FaceRecognizer (face_recognizer.hpp): aligner + LBP histogram + SVM / kNN, and its model file.
#include "rigsense/face/face_recognizer.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "model_file.hpp"

namespace rigsense::face {

FaceRecognizerOptions identity_recognizer_options() {
  FaceRecognizerOptions options;
  options.histogram.lbp.method = LbpMethod::uniform;
  options.histogram.lbp.radius_px = 1;
  options.svm.kernel = SvmKernel::linear;
  options.svm.C = 1;
  return options;
}

FaceRecognizerOptions expression_recognizer_options() {
  FaceRecognizerOptions options;
  options.alignment.crop = FaceCrop::box;  // Haar eyes were found in too few Yale faces to help
  options.histogram.lbp.method = LbpMethod::uniform;
  options.histogram.lbp.radius_px = 2;
  options.svm.kernel = SvmKernel::linear;
  options.svm.C = 10;
  return options;
}

cv::Rect recognition_region(const std::vector<Eigen::Vector2d>& points_px, const cv::Size& image_px,
                            double side_per_extent) {
  if (points_px.empty()) return {};
  Eigen::Vector2d lo = points_px.front(), hi = points_px.front();
  for (const auto& p : points_px) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  const double side = side_per_extent * (hi - lo).maxCoeff();
  const cv::Rect region(int(std::floor(centre.x() - side / 2)), int(std::floor(centre.y() - side / 2)),
                        int(std::ceil(side)), int(std::ceil(side)));
  return region & cv::Rect(cv::Point(0, 0), image_px);
}

FaceRecognizer::FaceRecognizer(const FaceRecognizerOptions& options) : options_(options) {
  options_.check();
  if (options_.input == FaceInput::detect) aligner_ = std::make_unique<FaceAligner>(options_.alignment);
}
FaceRecognizer::~FaceRecognizer() = default;
FaceRecognizer::FaceRecognizer(FaceRecognizer&&) noexcept = default;
FaceRecognizer& FaceRecognizer::operator=(FaceRecognizer&&) noexcept = default;

bool FaceRecognizer::trained() const { return svm_ || knn_; }
const std::vector<int>& FaceRecognizer::classes() const {
  static const std::vector<int> none;
  if (svm_) return svm_->classes();
  if (knn_) return knn_->classes();
  return none;
}

std::optional<cv::Mat> FaceRecognizer::crop(const cv::Mat& image, AlignedFace* face) const {
  if (options_.input == FaceInput::cropped) {
    const cv::Mat grey = grey_u8(image);
    if (!options_.resize_cropped) return grey;
    cv::Mat resized;
    cv::resize(grey, resized, cv::Size(options_.alignment.crop_width_px, options_.alignment.crop_height_px),
               0, 0, cv::INTER_AREA);
    return resized;
  }
  AlignedFace aligned = aligner_->align(image);
  if (face) *face = aligned;
  if (!aligned.success) return std::nullopt;
  return aligned.crop;
}

std::optional<cv::Mat> FaceRecognizer::descriptor(const cv::Mat& image, AlignedFace* face) const {
  const std::optional<cv::Mat> face_crop = crop(image, face);
  if (!face_crop) return std::nullopt;
  return lbp_histogram(*face_crop, options_.histogram);
}

void FaceRecognizer::train_descriptors(const cv::Mat& descriptors, const std::vector<int>& labels) {
  if (options_.classifier == ClassifierKind::svm) {
    auto svm = std::make_unique<SvmClassifier>(options_.svm);
    svm->train(descriptors, labels);
    svm_ = std::move(svm);
    knn_.reset();
  } else {
    auto knn = std::make_unique<KnnClassifier>(options_.knn);
    knn->train(descriptors, labels);
    knn_ = std::move(knn);
    svm_.reset();
  }
}

FaceTrainingReport FaceRecognizer::train(const std::vector<cv::Mat>& images, const std::vector<int>& labels) {
  require(images.size() == labels.size(), "labels", "has ", labels.size(), " entries for ", images.size(),
          " images");
  require(!images.empty(), "images", "is empty");
  FaceTrainingReport report;
  cv::Mat descriptors;
  std::vector<int> used_labels;
  for (size_t i = 0; i < images.size(); ++i) {
    const std::optional<cv::Mat> d = descriptor(images[i]);
    if (!d) {
      report.skipped.push_back(int(i));
      continue;
    }
    descriptors.push_back(*d);
    used_labels.push_back(labels[i]);
  }
  report.used = int(used_labels.size());
  require(report.used > 0, "images", "no face was found in any of the ", images.size(), " images");
  train_descriptors(descriptors, used_labels);
  return report;
}

FaceRecognition FaceRecognizer::predict_descriptor(const cv::Mat& descriptor) const {
  require(trained(), "recognizer", "is not trained");
  FaceRecognition out;
  out.success = true;
  const std::vector<int>& labels = classes();
  if (svm_) {
    out.label = svm_->predict(descriptor)[0];
    if (options_.svm.probability) {
      const cv::Mat p = svm_->predict_probability(descriptor);
      const size_t column =
          size_t(std::lower_bound(labels.begin(), labels.end(), out.label) - labels.begin());
      out.probability = p.at<double>(0, int(column));
    } else {
      out.probability = std::numeric_limits<double>::quiet_NaN();
    }
  } else {
    out.label = knn_->predict(descriptor)[0];
    const cv::Mat p = knn_->predict_probability(descriptor);
    const size_t column = size_t(std::lower_bound(labels.begin(), labels.end(), out.label) - labels.begin());
    out.probability = p.at<double>(0, int(column));
  }
  return out;
}

FaceRecognition FaceRecognizer::predict(const cv::Mat& image) const {
  require(trained(), "recognizer", "is not trained");
  AlignedFace face;
  const std::optional<cv::Mat> d = descriptor(image, &face);
  if (!d) return FaceRecognition{};
  FaceRecognition out = predict_descriptor(*d);
  out.face_box_px = face.face_box_px;
  out.eyes_aligned = face.eyes_aligned;
  return out;
}

// --- model file: a header of options, then the classifier's own sections -------------------

void FaceRecognizer::save(const std::string& path) const {
  require(trained(), "recognizer", "is not trained; nothing to save");
  const auto& a = options_.alignment;
  const auto& h = options_.histogram;
  std::ostringstream header;
  header << "input " << (options_.input == FaceInput::detect ? "detect" : "cropped") << "\n"
         << "resize_cropped " << int(options_.resize_cropped) << "\n"
         << "face_cascade_path " << a.face_cascade_path << "\n"
         << "eye_cascade_path " << a.eye_cascade_path << "\n"
         << "crop " << (a.crop == FaceCrop::eyes ? "eyes" : "box") << "\n"
         << "crop_width_px " << a.crop_width_px << "\n"
         << "crop_height_px " << a.crop_height_px << "\n"
         << "eye_distance_fraction " << serial::exact(a.eye_distance_fraction) << "\n"
         << "eye_row_fraction " << serial::exact(a.eye_row_fraction) << "\n"
         << "scale_factor " << serial::exact(a.scale_factor) << "\n"
         << "min_neighbours " << a.min_neighbours << "\n"
         << "min_face_fraction " << serial::exact(a.min_face_fraction) << "\n"
         << "lbp_method " << lbp_method_name(h.lbp.method) << "\n"
         << "lbp_neighbours " << h.lbp.neighbours << "\n"
         << "lbp_radius_px " << serial::exact(h.lbp.radius_px) << "\n"
         << "lbp_bit_on_tie " << int(h.lbp.bit_on_tie) << "\n"
         << "grid_rows " << h.grid_rows << "\n"
         << "grid_cols " << h.grid_cols << "\n"
         << "normalisation "
         << (h.normalisation == CellNormalisation::none ? "none"
             : h.normalisation == CellNormalisation::l1 ? "l1"
                                                        : "sqrt")
         << "\n"
         << "cell_weights ";  // space-separated, possibly none
  for (float w : h.cell_weights) header << serial::exact(w) << ' ';
  header << "\nclassifier " << (svm_ ? "svm" : "knn") << "\n";
  std::ofstream out(path, std::ios::binary);
  if (!out) throw FileError(path + ": cannot open for writing");
  serial::write_section(out, "rigsense-face-recognizer 1", header.str());
  if (svm_) {
    svm_->write(out);
  } else {
    knn_->write(out);
  }
  if (!out) throw FileError(path + ": write failed");
}

FaceRecognizer FaceRecognizer::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open");
  serial::Reader reader(in, path);
  const serial::KeyValues header = reader.key_values("rigsense-face-recognizer 1");
  FaceRecognizerOptions options;
  bool is_svm = true;
  try {
    auto& a = options.alignment;
    auto& h = options.histogram;
    options.input = header.text("input") == "detect" ? FaceInput::detect : FaceInput::cropped;
    options.resize_cropped = header.integer("resize_cropped") != 0;
    a.face_cascade_path = header.text("face_cascade_path");
    a.eye_cascade_path = header.text("eye_cascade_path");
    a.crop = header.text("crop") == "eyes" ? FaceCrop::eyes : FaceCrop::box;
    a.crop_width_px = int(header.integer("crop_width_px"));
    a.crop_height_px = int(header.integer("crop_height_px"));
    a.eye_distance_fraction = header.number("eye_distance_fraction");
    a.eye_row_fraction = header.number("eye_row_fraction");
    a.scale_factor = header.number("scale_factor");
    a.min_neighbours = int(header.integer("min_neighbours"));
    a.min_face_fraction = header.number("min_face_fraction");
    h.lbp.method = lbp_method_from_name(header.text("lbp_method"));
    h.lbp.neighbours = int(header.integer("lbp_neighbours"));
    h.lbp.radius_px = header.number("lbp_radius_px");
    h.lbp.bit_on_tie = header.integer("lbp_bit_on_tie") != 0;
    h.grid_rows = int(header.integer("grid_rows"));
    h.grid_cols = int(header.integer("grid_cols"));
    h.normalisation = cell_normalisation_from_name(header.text("normalisation"));
    std::istringstream weights(header.text("cell_weights"));
    for (float w; weights >> w;) h.cell_weights.push_back(w);
    is_svm = header.text("classifier") == "svm";
    options.check();
  } catch (const InvalidArgument& e) {
    throw FileError(path + ": bad recognizer header: " + e.what());
  }
  FaceRecognizer out(options);
  if (is_svm) {
    out.svm_ = std::make_unique<SvmClassifier>(SvmClassifier::read(in, path));
    out.options_.svm = out.svm_->options();
  } else {
    out.knn_ = std::make_unique<KnnClassifier>(KnnClassifier::read(in, path));
    out.options_.knn = out.knn_->options();
  }
  const int expected = out.options_.histogram.length();
  const int stored = out.svm_ ? out.svm_->feature_count() : out.knn_->feature_count();
  if (stored != expected) {
    throw FileError(path + ": the classifier expects " + std::to_string(stored) +
                    " features, the LBP options give " + std::to_string(expected));
  }
  return out;
}

}  // namespace rigsense::face
