// BlazePose person detector + landmark network by OpenCV dnn (include/rigsense/body/pose_estimator.hpp).
// The constants are MediaPipe's (mediapipe/modules/pose_detection/pose_detection_cpu.pbtxt,
// pose_detection_to_roi.pbtxt, pose_landmark/pose_landmarks_to_roi.pbtxt, as of @mediapipe/pose
// 0.5.1675469404), cited where they are used.
#include "rigsense/body/pose_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>

#include <opencv2/core/utility.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "rigsense/core/errors.hpp"
#include "rigsense/core/onnx_network.hpp"
#include "rigsense/core/ssd_detector.hpp"

namespace rigsense::body {
namespace {
namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// pose_detection_cpu.pbtxt: SsdAnchorsCalculator (num_layers 5, strides 8 16 32 32 32,
// interpolated_scale_aspect_ratio 1.0: 2254 anchors) and TensorsToDetectionsCalculator options
// (num_coords 12: box and 4 keypoints).
constexpr int kDetectorSize = 224;
constexpr int kDetectorKeypoints = 4;
constexpr int kLandmarkSize = 256;
constexpr int kLandmarks = 39;  // 33 body + 6 auxiliary (33, 34: the next frame's ROI)
constexpr int kBodyKeypoints = 33;

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

double normalize_radians(double a) { return a - 2 * kPi * std::floor((a + kPi) / (2 * kPi)); }

/// The axis-aligned square of a region of interest, ignoring its rotation.
cv::Rect2d square_of(const PoseRoi& r) {
  return {r.centre_px.x() - r.size_px / 2, r.centre_px.y() - r.size_px / 2, r.size_px, r.size_px};
}

constexpr const char* kModelHint = "scripts/fetch-pose-model builds it; or set RIGSENSE_POSE_MODEL_DIR";

/// Rotation and centre of an "alignment points" rect (MediaPipe's AlignmentPointsRectsCalculator):
/// centred on `start`, side 2 |end - start|, turned so start -> end points up (target 90 deg).
PoseRoi alignment_roi(const Eigen::Vector2d& start, const Eigen::Vector2d& end, double scale) {
  PoseRoi roi;
  roi.centre_px = start;
  roi.size_px = 2.0 * (end - start).norm() * scale;
  roi.rotation_rad = normalize_radians(kPi / 2 - std::atan2(-(end.y() - start.y()), end.x() - start.x()));
  return roi;
}

/// MediaPipe's RefineLandmarksFromHeatmapCalculator (kernel 7, min_confidence_to_refine 0.5): each
/// landmark moves to the sigmoid-weighted centroid of the 7 x 7 heatmap cells around it when the
/// largest of them is at least 0.5. `heatmap` is (1, 64, 64, 39) logits; `lm` crop pixels.
void refine_from_heatmap(const cv::Mat& heatmap, std::array<float, kLandmarks * 5>& lm) {
  RIGSENSE_ASSERT(heatmap.dims == 4 && heatmap.size[3] == kLandmarks);
  const int rows = heatmap.size[1], cols = heatmap.size[2];
  const float* hm = heatmap.ptr<float>();
  constexpr int offset = 3;
  for (int i = 0; i < kLandmarks; ++i) {
    const int centre_col = int(lm[std::size_t(i * 5)] / kLandmarkSize * cols);
    const int centre_row = int(lm[std::size_t(i * 5 + 1)] / kLandmarkSize * rows);
    if (centre_col < 0 || centre_col >= cols || centre_row < 0 || centre_row >= rows) continue;
    double sum = 0, weighted_col = 0, weighted_row = 0, max_value = 0;
    for (int r = std::max(0, centre_row - offset); r < std::min(rows, centre_row + offset + 1); ++r)
      for (int c = std::max(0, centre_col - offset); c < std::min(cols, centre_col + offset + 1); ++c) {
        const double confidence = sigmoid(hm[(r * cols + c) * kLandmarks + i]);
        sum += confidence;
        max_value = std::max(max_value, confidence);
        weighted_col += c * confidence;
        weighted_row += r * confidence;
      }
    if (max_value >= 0.5 && sum > 0) {
      lm[std::size_t(i * 5)] = float(weighted_col / cols / sum * kLandmarkSize);
      lm[std::size_t(i * 5 + 1)] = float(weighted_row / rows / sum * kLandmarkSize);
    }
  }
}

cv::Mat as_bgr(const cv::Mat& image) {
  require(!image.empty(), "image", "must not be empty");
  require(image.depth() == CV_8U && (image.channels() == 3 || image.channels() == 1), "image",
          "must be 8-bit BGR (CV_8UC3) or grey (CV_8UC1), got type ", image.type(), " with ",
          image.channels(), " channels");
  if (image.channels() == 3) return image;
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace

PoseModelVariant pose_model_variant_from_name(const std::string& name, const char* argument) {
  if (name == "lite") return PoseModelVariant::lite;
  if (name == "full") return PoseModelVariant::full;
  if (name == "heavy") return PoseModelVariant::heavy;
  throw InvalidArgument(std::string(argument) + ": must be 'lite', 'full' or 'heavy', got '" + name + "'");
}

const char* pose_model_variant_name(PoseModelVariant variant) {
  switch (variant) {
    case PoseModelVariant::lite:
      return "lite";
    case PoseModelVariant::full:
      return "full";
    case PoseModelVariant::heavy:
      return "heavy";
  }
  return "?";
}

void PoseEstimatorOptions::check() const {
  require(variant == PoseModelVariant::lite || variant == PoseModelVariant::full ||
              variant == PoseModelVariant::heavy,
          "variant", "must be lite, full or heavy, got ", int(variant));
  require(detection_threshold >= 0 && detection_threshold <= 1, "detection_threshold",
          "must be in [0, 1], got ", detection_threshold);
  require(presence_threshold >= 0 && presence_threshold <= 1, "presence_threshold", "must be in [0, 1], got ",
          presence_threshold);
  require(nms_iou > 0 && nms_iou <= 1, "nms_iou", "must be in (0, 1], got ", nms_iou);
  require(std::isfinite(roi_scale) && roi_scale > 0, "roi_scale", "must be positive, got ", roi_scale);
  require(max_people >= 1, "max_people", "must be at least 1, got ", max_people);
  require(detection_passes >= 1, "detection_passes", "must be at least 1, got ", detection_passes);
  require(redetect_interval >= 1, "redetect_interval", "must be at least 1, got ", redetect_interval);
  require(empty_redetect_interval >= 1, "empty_redetect_interval", "must be at least 1, got ",
          empty_redetect_interval);
  require(threads >= 0, "threads", "must be >= 0 (0: leave OpenCV's setting), got ", threads);
}

const std::vector<std::string>& pose_keypoint_names() {
  static const std::vector<std::string> names = {
      "nose",        "left_eye_inner",  "left_eye",        "left_eye_outer", "right_eye_inner",
      "right_eye",   "right_eye_outer", "left_ear",        "right_ear",      "mouth_left",
      "mouth_right", "left_shoulder",   "right_shoulder",  "left_elbow",     "right_elbow",
      "left_wrist",  "right_wrist",     "left_pinky",      "right_pinky",    "left_index",
      "right_index", "left_thumb",      "right_thumb",     "left_hip",       "right_hip",
      "left_knee",   "right_knee",      "left_ankle",      "right_ankle",    "left_heel",
      "right_heel",  "left_foot_index", "right_foot_index"};
  return names;
}

int pose_keypoint_index(const std::string& name) {
  const auto& names = pose_keypoint_names();
  const auto it = std::find(names.begin(), names.end(), name);
  require(it != names.end(), "name", "is not a pose keypoint: '", name, "'");
  return int(it - names.begin());
}

const std::vector<std::string>& DetectedPerson::names() const { return pose_keypoint_names(); }

PoseRoi roi_from_box(const cv::Rect2d& box, double scale) {
  PoseRoi roi;
  roi.centre_px = {box.x + box.width / 2, box.y + box.height / 2};
  roi.size_px = std::max(box.width, box.height) * scale;
  return roi;
}

std::string default_pose_model_dir() {
  return fetched_model_dir("RIGSENSE_POSE_MODEL_DIR", "pose", "pose models",
                           "run scripts/fetch-pose-model, or set RIGSENSE_POSE_MODEL_DIR");
}

std::string default_pose_model_path(PoseModelVariant variant) {
  const fs::path path = fs::path(default_pose_model_dir()) /
                        (std::string("pose_landmark_") + pose_model_variant_name(variant) + ".onnx");
  if (!fs::is_regular_file(path)) {
    throw FileError("pose landmark model " + path.string() + ": not found (run scripts/fetch-pose-model)");
  }
  return path.string();
}

struct PoseEstimator::Impl {
  std::unique_ptr<SsdDetector> detector;
  cv::dnn::Net landmarks;
  std::vector<cv::String> landmark_outputs{"Identity", "Identity_1"};
  bool has_heatmap = false;      // the landmark ONNX has Identity_3 (1, 64, 64, 39)
  std::vector<PoseRoi> tracked;  // track(): the people's next_roi
  int frames_since_detection = 0;
  std::int64_t detector_runs = 0;
};

PoseEstimator::PoseEstimator(const PoseEstimatorOptions& options)
    : options_((options.check(), options)), impl_(std::make_unique<Impl>()) {
  const fs::path dir =
      options_.model_dir.empty() ? fs::path(default_pose_model_dir()) : fs::path(options_.model_dir);
  if (options_.threads > 0) cv::setNumThreads(options_.threads);
  SsdDetectorOptions detector;
  detector.input_size = kDetectorSize;
  detector.strides = {8, 16, 32, 32, 32};
  detector.anchors_per_layer = 2;
  detector.keypoints = kDetectorKeypoints;
  detector.score_threshold = options_.detection_threshold;
  detector.nms_iou = options_.nms_iou;
  detector.max_detections = options_.max_people;
  detector.box_output = "Identity";
  detector.score_output = "Identity_1";
  impl_->detector = std::make_unique<SsdDetector>((dir / "pose_detection.onnx").string(), detector,
                                                  "pose detector", kModelHint);
  impl_->landmarks = load_onnx_network(
      (dir / (std::string("pose_landmark_") + pose_model_variant_name(options_.variant) + ".onnx")).string(),
      "pose landmark model", kModelHint);
  const std::vector<cv::String> names = impl_->landmarks.getUnconnectedOutLayersNames();
  impl_->has_heatmap = std::find(names.begin(), names.end(), "Identity_3") != names.end();
  if (impl_->has_heatmap && options_.refine_from_heatmap) impl_->landmark_outputs.push_back("Identity_3");
}

PoseEstimator::~PoseEstimator() = default;
PoseEstimator::PoseEstimator(PoseEstimator&&) noexcept = default;
PoseEstimator& PoseEstimator::operator=(PoseEstimator&&) noexcept = default;

std::vector<PersonDetection> PoseEstimator::detect_people(const cv::Mat& image) {
  const cv::Mat bgr = as_bgr(image);
  std::vector<PersonDetection> people = detect_in(bgr, cv::Rect(0, 0, bgr.cols, bgr.rows));
  if (options_.detector_tiles && bgr.cols != bgr.rows) {
    for (const cv::Rect& tile : square_tiles(bgr.size()))
      for (auto& d : detect_in(bgr, tile)) people.push_back(std::move(d));
    // One person seen in several tiles: keep the best-scored region of interest.
    people = best_scored_distinct(
        std::move(people), [](const PersonDetection& d) { return square_of(d.roi); }, 0.5);
  }
  if (int(people.size()) > options_.max_people) people.resize(std::size_t(options_.max_people));
  return people;
}

std::vector<PersonDetection> PoseEstimator::detect_in(const cv::Mat& whole, const cv::Rect& region) {
  ++impl_->detector_runs;
  std::vector<PersonDetection> people;
  for (const SsdDetection& d : impl_->detector->detect(whole, region)) {
    PersonDetection p;
    p.score = d.score;
    p.face_box = d.box;  // BlazePose's box is the face
    for (int k = 0; k < kDetectorKeypoints; ++k) p.keypoints[std::size_t(k)] = d.keypoints[std::size_t(k)];
    // pose_detection_to_roi: hip centre -> full-body circle point, x 1.25, square.
    p.roi = alignment_roi(p.keypoints[0], p.keypoints[1], options_.roi_scale);
    people.push_back(p);
  }
  return people;
}

DetectedPerson PoseEstimator::landmarks_in(const cv::Mat& image, const PoseRoi& roi) {
  const cv::Mat bgr = as_bgr(image);
  require(std::isfinite(roi.size_px) && roi.size_px > 0 && roi.centre_px.allFinite() &&
              std::isfinite(roi.rotation_rad),
          "roi", "must have a finite centre and rotation and a positive size, got size ", roi.size_px);
  // Crop pixel (u, v) samples the image at centre + R (s ((u + 0.5) / 256 - 0.5), s ((v + 0.5) / 256 - 0.5)).
  const double c = std::cos(roi.rotation_rad), s = std::sin(roi.rotation_rad),
               k = roi.size_px / kLandmarkSize;
  const double o = roi.size_px * (0.5 / kLandmarkSize - 0.5);
  cv::Mat m = (cv::Mat_<double>(2, 3) << k * c, -k * s, roi.centre_px.x() + c * o - s * o, k * s, k * c,
               roi.centre_px.y() + s * o + c * o);
  cv::Mat crop;
  cv::warpAffine(bgr, crop, m, cv::Size(kLandmarkSize, kLandmarkSize),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  impl_->landmarks.setInput(cv::dnn::blobFromImage(crop, 1.0 / 255, cv::Size(), cv::Scalar(), true, false),
                            "input");
  std::vector<cv::Mat> out;
  impl_->landmarks.forward(out, impl_->landmark_outputs);
  // 39 x (x, y, z, visibility logit, presence logit), crop pixels
  std::array<float, kLandmarks * 5> lm;
  std::copy(out[0].ptr<float>(), out[0].ptr<float>() + lm.size(), lm.begin());
  if (out.size() > 2) refine_from_heatmap(out[2], lm);
  DetectedPerson person;
  person.roi = roi;
  person.detection_score = 1;
  person.score =
      std::clamp(double(out[1].ptr<float>()[0]), 0.0, 1.0);  // the graph's LOGISTIC already applied
  auto to_image = [&](int i) {
    const double x = lm[i * 5] / kLandmarkSize - 0.5, y = lm[i * 5 + 1] / kLandmarkSize - 0.5;
    return Eigen::Vector2d(roi.centre_px.x() + roi.size_px * (c * x - s * y),
                           roi.centre_px.y() + roi.size_px * (s * x + c * y));
  };
  person.keypoints.resize(kBodyKeypoints, 3);
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  double ax0 = 1e300, ay0 = 1e300, ax1 = -1e300, ay1 = -1e300;
  for (int i = 0; i < kBodyKeypoints; ++i) {
    const Eigen::Vector2d p = to_image(i);
    const double confidence = sigmoid(lm[i * 5 + 3]);
    person.keypoints.row(i) << p.x(), p.y(), confidence;
    ax0 = std::min(ax0, p.x()), ay0 = std::min(ay0, p.y()), ax1 = std::max(ax1, p.x()),
    ay1 = std::max(ay1, p.y());
    if (confidence >= 0.5) {
      x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
    }
  }
  person.box = x1 >= x0 ? cv::Rect2d(x0, y0, x1 - x0, y1 - y0) : cv::Rect2d(ax0, ay0, ax1 - ax0, ay1 - ay0);
  static_assert(kLandmarks == 39);
  // pose_landmarks_to_roi: auxiliary landmarks 33 (hip centre) -> 34, x 1.25.
  person.next_roi = alignment_roi(to_image(33), to_image(34), options_.roi_scale);
  return person;
}

std::vector<DetectedPerson> PoseEstimator::detect(const cv::Mat& image) {
  const cv::Mat bgr = as_bgr(image);
  std::vector<DetectedPerson> people;
  cv::Mat masked = bgr;
  for (int pass = 0; pass < options_.detection_passes && int(people.size()) < options_.max_people; ++pass) {
    std::size_t found = 0;
    for (const PersonDetection& d : detect_people(masked)) {
      if (int(people.size()) >= options_.max_people) break;
      DetectedPerson p = landmarks_in(bgr, d.roi);
      if (p.score < options_.presence_threshold) continue;
      p.detection_score = d.score;
      // Two detections of one person give one skeleton twice: keep the first (higher detector score).
      const bool duplicate = std::any_of(
          people.begin(), people.end(), [&](const DetectedPerson& q) { return box_iou(p.box, q.box) > 0.7; });
      if (duplicate) continue;
      people.push_back(std::move(p));
      ++found;
    }
    if (found == 0 || pass + 1 == options_.detection_passes) break;
    if (masked.data == bgr.data) masked = bgr.clone();
    for (const DetectedPerson& p : people) {  // the keypoints' box, 10 % larger, mid grey (0 for the network)
      const cv::Rect2d b = p.box;
      const cv::Rect grown(cv::Point(int(b.x - 0.05 * b.width), int(b.y - 0.05 * b.height)),
                           cv::Size(int(1.1 * b.width) + 1, int(1.1 * b.height) + 1));
      masked(grown & cv::Rect(0, 0, masked.cols, masked.rows)).setTo(cv::Scalar::all(128));
    }
  }
  return people;
}

std::vector<DetectedPerson> PoseEstimator::track(const cv::Mat& image) {
  const cv::Mat bgr = as_bgr(image);
  Impl& st = *impl_;
  std::vector<DetectedPerson> people;
  if (!st.tracked.empty() && st.frames_since_detection < options_.redetect_interval) {
    for (const PoseRoi& roi : st.tracked) {
      DetectedPerson p = landmarks_in(bgr, roi);
      if (p.score < options_.presence_threshold) continue;
      const bool duplicate = std::any_of(
          people.begin(), people.end(), [&](const DetectedPerson& q) { return box_iou(p.box, q.box) > 0.7; });
      if (!duplicate) people.push_back(std::move(p));
    }
    ++st.frames_since_detection;
  }
  // Nobody tracked since the last detection: an empty view is looked at again only every
  // empty_redetect_interval frames.
  const bool empty_view_wait = st.tracked.empty() && st.frames_since_detection > 0 &&
                               st.frames_since_detection < options_.empty_redetect_interval;
  if (people.empty() && empty_view_wait) {
    ++st.frames_since_detection;
    return people;
  }
  if (people.empty()) {
    people = detect(bgr);
    st.frames_since_detection = 1;
  }
  st.tracked.clear();
  for (const DetectedPerson& p : people) st.tracked.push_back(p.next_roi);
  return people;
}

std::int64_t PoseEstimator::detector_runs() const { return impl_->detector_runs; }

void PoseEstimator::reset_tracking() {
  impl_->tracked.clear();
  impl_->frames_since_detection = 0;
}

}  // namespace rigsense::body
