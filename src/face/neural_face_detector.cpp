// BlazeFace by OpenCV dnn (include/rigsense/face/neural_face_detector.hpp). The constants are
// MediaPipe's (mediapipe/modules/face_detection/face_detection_short_range.pbtxt and
// face_detection_full_range.pbtxt, as of @mediapipe/face_detection 0.4.1646425229).
#include "rigsense/face/neural_face_detector.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "rigsense/core/errors.hpp"
#include "rigsense/core/onnx_network.hpp"
#include "rigsense/core/ssd_detector.hpp"

namespace rigsense::face {
namespace {
namespace fs = std::filesystem;
constexpr const char* kModelHint =
    "scripts/fetch-pose-model builds it; or set RIGSENSE_FACE_DETECTION_MODEL_DIR";

SsdDetectorOptions ssd_options(const NeuralFaceDetectorOptions& o) {
  SsdDetectorOptions s;
  if (o.model == NeuralFaceModel::short_range) {
    // SsdAnchorsCalculator: num_layers 4, strides 8 16 16 16, interpolated_scale_aspect_ratio 1
    // (two anchors per layer): 16^2 * 2 + 8^2 * 6 = 896.
    s.input_size = 128;
    s.strides = {8, 16, 16, 16};
    s.anchors_per_layer = 2;
    s.box_output = "regressors";
    s.score_output = "classificators";
  } else {
    // num_layers 1, stride 4, interpolated_scale_aspect_ratio 0 (one anchor): 48^2 = 2304.
    s.input_size = 192;
    s.strides = {4};
    s.anchors_per_layer = 1;
    s.box_output = "reshaped_regressor_face_4";
    s.score_output = "reshaped_classifier_face_4";
  }
  s.keypoints = 6;
  s.score_threshold = o.score_threshold;
  s.nms_iou = o.nms_iou;
  return s;
}

}  // namespace

NeuralFaceModel neural_face_model_from_name(const std::string& name, const char* argument) {
  if (name == "short_range") return NeuralFaceModel::short_range;
  if (name == "full_range") return NeuralFaceModel::full_range;
  throw InvalidArgument(std::string(argument) + ": must be 'short_range' or 'full_range', got '" + name +
                        "'");
}

const char* neural_face_model_name(NeuralFaceModel model) {
  return model == NeuralFaceModel::short_range ? "short_range" : "full_range";
}

void NeuralFaceDetectorOptions::check() const {
  require(model == NeuralFaceModel::short_range || model == NeuralFaceModel::full_range, "model",
          "must be short_range or full_range, got ", int(model));
  require(score_threshold >= 0 && score_threshold <= 1, "score_threshold", "must be in [0, 1], got ",
          score_threshold);
  require(nms_iou > 0 && nms_iou <= 1, "nms_iou", "must be in (0, 1], got ", nms_iou);
  require(max_faces >= 0, "max_faces", "must be 0 (all) or positive, got ", max_faces);
  require(threads >= 0, "threads", "must be >= 0 (0: leave OpenCV's setting), got ", threads);
}

cv::Rect cascade_box_from_eyes(const Eigen::Vector2d& right_eye, const Eigen::Vector2d& left_eye) {
  const double eye_distance = (left_eye - right_eye).norm();
  const Eigen::Vector2d mid = (left_eye + right_eye) / 2;
  // "Below" along the face's own vertical: the eye line turned by +90 degrees (y down).
  Eigen::Vector2d across = left_eye - right_eye;
  if (across.x() < 0) across = -across;
  const Eigen::Vector2d down = Eigen::Vector2d(-across.y(), across.x()).normalized();
  const Eigen::Vector2d centre = mid + kCascadeCentreBelowEyes * eye_distance * down;
  const double side = kCascadeWidthOverEyeDistance * eye_distance;
  return cv::Rect(int(std::lround(centre.x() - side / 2)), int(std::lround(centre.y() - side / 2)),
                  int(std::lround(side)), int(std::lround(side)));
}

std::string default_face_detection_model_dir() {
  return fetched_model_dir("RIGSENSE_FACE_DETECTION_MODEL_DIR", "face_detection", "face detection models",
                           kModelHint);
}

struct NeuralFaceDetector::Impl {
  std::unique_ptr<SsdDetector> network;
};

NeuralFaceDetector::NeuralFaceDetector(const NeuralFaceDetectorOptions& options)
    : options_((options.check(), options)), impl_(std::make_unique<Impl>()) {
  const fs::path dir = options_.model_dir.empty() ? fs::path(default_face_detection_model_dir())
                                                  : fs::path(options_.model_dir);
  if (options_.threads > 0) cv::setNumThreads(options_.threads);
  const std::string file = std::string("face_detection_") + neural_face_model_name(options_.model) + ".onnx";
  impl_->network = std::make_unique<SsdDetector>((dir / file).string(), ssd_options(options_),
                                                 "face detection model", kModelHint);
}

NeuralFaceDetector::~NeuralFaceDetector() = default;
NeuralFaceDetector::NeuralFaceDetector(NeuralFaceDetector&&) noexcept = default;
NeuralFaceDetector& NeuralFaceDetector::operator=(NeuralFaceDetector&&) noexcept = default;

std::vector<NeuralFaceDetection> NeuralFaceDetector::detect(const cv::Mat& image) {
  require(!image.empty(), "image", "is empty");
  require(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3), "image",
          "must be 8-bit BGR (CV_8UC3) or grey (CV_8UC1), got type ", image.type());
  cv::Mat bgr = image;
  if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  std::vector<SsdDetection> found = impl_->network->detect(bgr);
  if (options_.tiles && bgr.cols != bgr.rows) {
    for (const cv::Rect& tile : square_tiles(bgr.size()))
      for (auto& d : impl_->network->detect(bgr, tile)) found.push_back(std::move(d));
    found = best_scored_distinct(
        std::move(found), [](const SsdDetection& d) { return d.box; }, options_.nms_iou);
  }
  std::vector<NeuralFaceDetection> faces;
  for (const SsdDetection& d : found) {
    if (options_.max_faces > 0 && int(faces.size()) >= options_.max_faces) break;
    NeuralFaceDetection f;
    f.box = d.box;
    f.confidence = d.score;
    for (std::size_t k = 0; k < f.keypoints.size(); ++k) f.keypoints[k] = d.keypoints[k];
    f.cascade_box = cascade_box_from_eyes(f.keypoints[right_eye], f.keypoints[left_eye]);
    faces.push_back(f);
  }
  return faces;
}

}  // namespace rigsense::face
