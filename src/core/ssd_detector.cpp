// MediaPipe's single-shot detector post-processing (include/rigsense/core/ssd_detector.hpp). The
// constants are the calculators' (mediapipe/calculators/tflite/ssd_anchors_calculator.cc,
// tensors_to_detections_calculator.cc, util/non_max_suppression_calculator.cc).
#include "rigsense/core/ssd_detector.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "rigsense/core/errors.hpp"
#include "rigsense/core/onnx_network.hpp"

namespace rigsense {

void SsdDetectorOptions::check() const {
  require(input_size >= 8, "input_size", "must be at least 8 pixels, got ", input_size);
  require(!strides.empty(), "strides", "must name at least one anchor layer");
  for (int s : strides) require(s >= 1, "strides", "must be positive, got ", s);
  require(anchors_per_layer == 1 || anchors_per_layer == 2, "anchors_per_layer", "must be 1 or 2, got ",
          anchors_per_layer);
  require(keypoints >= 0, "keypoints", "must not be negative, got ", keypoints);
  require(score_threshold >= 0 && score_threshold <= 1, "score_threshold", "must be in [0, 1], got ",
          score_threshold);
  require(nms_iou > 0 && nms_iou <= 1, "nms_iou", "must be in (0, 1], got ", nms_iou);
  require(max_detections >= 0, "max_detections", "must be 0 (all) or positive, got ", max_detections);
  require(!box_output.empty() && !score_output.empty(), "box_output",
          "and score_output must name the network's outputs");
}

std::vector<Eigen::Vector2d> ssd_anchor_centres(int input_size, const std::vector<int>& strides,
                                                int anchors_per_layer) {
  std::vector<Eigen::Vector2d> anchors;
  std::size_t layer = 0;
  while (layer < strides.size()) {
    std::size_t last = layer;
    int per_cell = 0;
    while (last < strides.size() && strides[last] == strides[layer]) {
      per_cell += anchors_per_layer;
      ++last;
    }
    const int cells = int(std::ceil(double(input_size) / strides[layer]));
    for (int y = 0; y < cells; ++y)
      for (int x = 0; x < cells; ++x)
        for (int a = 0; a < per_cell; ++a) anchors.emplace_back((x + 0.5) / cells, (y + 0.5) / cells);
    layer = last;
  }
  return anchors;
}

std::vector<cv::Rect> square_tiles(const cv::Size& size) {
  std::vector<cv::Rect> tiles;
  if (size.width == size.height || size.empty()) return tiles;
  const int side = std::min(size.width, size.height), length = std::max(size.width, size.height);
  const int count = std::max(2, int(std::ceil(2.0 * length / side)) - 1);
  for (int t = 0; t < count; ++t) {
    const int offset = int(std::lround(double(length - side) * t / (count - 1)));
    tiles.push_back(size.width > size.height ? cv::Rect(offset, 0, side, side)
                                             : cv::Rect(0, offset, side, side));
  }
  return tiles;
}

double box_iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

struct SsdDetector::Impl {
  cv::dnn::Net net;
  std::vector<Eigen::Vector2d> anchors;
  std::vector<cv::String> outputs;
};

SsdDetector::SsdDetector(const std::string& model_path, const SsdDetectorOptions& options,
                         const std::string& what, const std::string& hint)
    : options_((options.check(), options)), impl_(std::make_unique<Impl>()) {
  impl_->net = load_onnx_network(model_path, what, hint);
  impl_->anchors = ssd_anchor_centres(options_.input_size, options_.strides, options_.anchors_per_layer);
  impl_->outputs = {options_.box_output, options_.score_output};
}

SsdDetector::~SsdDetector() = default;
SsdDetector::SsdDetector(SsdDetector&&) noexcept = default;
SsdDetector& SsdDetector::operator=(SsdDetector&&) noexcept = default;

std::vector<SsdDetection> SsdDetector::detect(const cv::Mat& whole, const cv::Rect& region) const {
  require(!whole.empty() && whole.type() == CV_8UC3, "image", "must be 8-bit BGR (CV_8UC3), got type ",
          whole.type());
  require((region & cv::Rect(0, 0, whole.cols, whole.rows)) == region && !region.empty(), "region",
          "must be a non-empty part of the image");
  const int size = options_.input_size;
  const cv::Mat bgr = whole(region);
  // Letterbox into size x size (keep_aspect_ratio, BORDER_ZERO: MediaPipe's ImageToTensorCalculator
  // pads the 8-bit image with black, -1 after normalisation).
  const double scale = double(size) / std::max(bgr.cols, bgr.rows);
  const int rw = std::clamp(int(std::lround(bgr.cols * scale)), 1, size);
  const int rh = std::clamp(int(std::lround(bgr.rows * scale)), 1, size);
  const int left = (size - rw) / 2, top = (size - rh) / 2;
  const double sx = double(rw) / bgr.cols, sy = double(rh) / bgr.rows;
  cv::Mat resized, input;
  cv::resize(bgr, resized, cv::Size(rw, rh), 0, 0, cv::INTER_AREA);
  cv::copyMakeBorder(resized, input, top, size - rh - top, left, size - rw - left, cv::BORDER_CONSTANT,
                     cv::Scalar::all(0));
  impl_->net.setInput(cv::dnn::blobFromImage(input, options_.input_scale, cv::Size(),
                                             cv::Scalar::all(options_.input_mean), true, false),
                      "input");
  std::vector<cv::Mat> out;
  impl_->net.forward(out, impl_->outputs);
  const int coords = 4 + 2 * options_.keypoints;
  const int anchors = int(impl_->anchors.size());
  require(int(out[0].total()) == anchors * coords && int(out[1].total()) == anchors, "model",
          "outputs do not match the anchors: ", out[0].total(), " box values and ", out[1].total(),
          " scores for ", anchors, " anchors of ", coords, " values");
  const float* raw = out[0].ptr<float>();
  const float* logits = out[1].ptr<float>();
  struct Candidate {
    double score;
    std::vector<double> v;  // x_c, y_c, w, h, kp0x, kp0y, ... normalised to the input
  };
  std::vector<Candidate> candidates;
  for (int i = 0; i < anchors; ++i) {
    const double score = 1.0 / (1.0 + std::exp(-std::clamp(double(logits[i]), -100.0, 100.0)));
    if (score < options_.score_threshold) continue;
    const float* r = raw + std::size_t(i) * std::size_t(coords);
    const Eigen::Vector2d& a = impl_->anchors[std::size_t(i)];
    Candidate c{score, std::vector<double>(std::size_t(coords))};
    c.v[0] = r[0] / size + a.x();
    c.v[1] = r[1] / size + a.y();
    c.v[2] = r[2] / size;
    c.v[3] = r[3] / size;
    for (int k = 0; k < options_.keypoints; ++k) {
      c.v[std::size_t(4 + 2 * k)] = r[4 + 2 * k] / size + a.x();
      c.v[std::size_t(5 + 2 * k)] = r[5 + 2 * k] / size + a.y();
    }
    candidates.push_back(std::move(c));
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.score > b.score; });
  auto box_of = [](const Candidate& c) {
    return cv::Rect2d(c.v[0] - c.v[2] / 2, c.v[1] - c.v[3] / 2, c.v[2], c.v[3]);
  };
  auto to_image = [&](double u, double w) {
    return Eigen::Vector2d((u * size - left) / sx + region.x, (w * size - top) / sy + region.y);
  };
  std::vector<SsdDetection> detections;
  std::vector<bool> used(candidates.size(), false);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (options_.max_detections > 0 && int(detections.size()) >= options_.max_detections) break;
    if (used[i]) continue;
    const cv::Rect2d best = box_of(candidates[i]);
    std::vector<double> sum(std::size_t(coords), 0.0);
    double weight = 0;
    for (std::size_t j = i; j < candidates.size(); ++j) {
      if (used[j] || box_iou(best, box_of(candidates[j])) <= options_.nms_iou) continue;
      used[j] = true;
      for (int k = 0; k < coords; ++k)
        sum[std::size_t(k)] += candidates[j].score * candidates[j].v[std::size_t(k)];
      weight += candidates[j].score;
    }
    for (double& value : sum) value /= weight;
    SsdDetection d;
    d.score = candidates[i].score;
    const Eigen::Vector2d corner = to_image(sum[0] - sum[2] / 2, sum[1] - sum[3] / 2);
    d.box = cv::Rect2d(corner.x(), corner.y(), sum[2] * size / sx, sum[3] * size / sy);
    for (int k = 0; k < options_.keypoints; ++k)
      d.keypoints.push_back(to_image(sum[std::size_t(4 + 2 * k)], sum[std::size_t(5 + 2 * k)]));
    detections.push_back(std::move(d));
  }
  return detections;
}

}  // namespace rigsense
