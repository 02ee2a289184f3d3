#pragma once
// MediaPipe's single-shot detectors (the BlazeFace face detectors and the BlazePose person
// detector: Bazarevsky et al. 2019, "BlazeFace: Sub-millisecond Neural Face Detection on Mobile
// GPUs"), rebuilt as ONNX and run by OpenCV dnn. One network pass over a letterboxed square
// input, then MediaPipe's post-processing:
//  - SSD anchors (SsdAnchorsCalculator with fixed_anchor_size): per layer of stride s, a grid of
//    ceil(input / s)^2 cells, anchors_per_layer anchors per cell (2 when
//    interpolated_scale_aspect_ratio is 1, else 1), layers of the same stride sharing their cells;
//  - per anchor a score logit and num_coords values (TensorsToDetectionsCalculator,
//    reverse_output_order): box centre x, y and size w, h, then keypoints x, y, all in input
//    pixels relative to the anchor's centre; score = sigmoid(clip(logit, +-100));
//  - weighted non-maximum suppression (NonMaxSuppressionCalculator, WEIGHTED): the best-scored
//    candidate and every candidate overlapping it by more than nms_iou are averaged, weighted by
//    score, into one detection with the best one's score.
// Boxes and keypoints are returned in the pixels of the image given, the letterbox removed.
// Not thread-safe (cv::dnn::Net::forward is not): one per thread.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace rigsense {

struct SsdDetectorOptions {
  int input_size = 128;               ///< the network's square input side, pixels
  std::vector<int> strides;           ///< one per anchor layer
  int anchors_per_layer = 2;          ///< 2: aspect ratio 1 and the interpolated scale; 1: ratio 1 only
  int keypoints = 0;                  ///< keypoints per detection (num_coords = 4 + 2 keypoints)
  double score_threshold = 0.5;       ///< candidates under it are dropped before the suppression
  double nms_iou = 0.3;               ///< weighted suppression overlap
  int max_detections = 0;             ///< 0: all
  float input_scale = 1.0f / 127.5f;  ///< RGB -> (RGB - input_mean) * input_scale: [-1, 1]
  float input_mean = 127.5f;
  std::string box_output;    ///< the ONNX output with (1, anchors, num_coords)
  std::string score_output;  ///< the ONNX output with (1, anchors, 1) logits
  void check() const;
};

struct SsdDetection {
  double score = 0;                        ///< in [0, 1]
  cv::Rect2d box;                          ///< pixels of the image given
  std::vector<Eigen::Vector2d> keypoints;  ///< pixels of the image given
};

/// Anchor centres, normalised to [0, 1] of the input, in the network's output order.
std::vector<Eigen::Vector2d> ssd_anchor_centres(int input_size, const std::vector<int>& strides,
                                                int anchors_per_layer);

/// Square tiles of side min(W, H) along the long side of an image of `size`, the first at one end
/// and the last at the other, overlapping by at least half a tile; none for a square image. A
/// detector that letterboxes the whole image sees a small person or face larger in a tile.
std::vector<cv::Rect> square_tiles(const cv::Size& size);

/// Intersection over union of two boxes (0 when both are empty).
double box_iou(const cv::Rect2d& a, const cv::Rect2d& b);

/// `items` (each with a `score`) best first, without those whose box_of overlaps a better one's by
/// an IoU above `max_iou`: one thing seen in the whole image and in a tile, or in two tiles, once.
template <typename T, typename BoxOf>
std::vector<T> best_scored_distinct(std::vector<T> items, BoxOf box_of, double max_iou) {
  std::stable_sort(items.begin(), items.end(), [](const T& a, const T& b) { return a.score > b.score; });
  std::vector<T> kept;
  for (T& item : items) {
    const bool seen = std::any_of(kept.begin(), kept.end(),
                                  [&](const T& k) { return box_iou(box_of(item), box_of(k)) > max_iou; });
    if (!seen) kept.push_back(std::move(item));
  }
  return kept;
}

class SsdDetector {
 public:
  /// Loads the ONNX network at `model_path`; throws FileError naming `what`, the path and `hint`
  /// (how to get the file) when it is missing or OpenCV dnn cannot read it.
  SsdDetector(const std::string& model_path, const SsdDetectorOptions& options, const std::string& what,
              const std::string& hint);
  ~SsdDetector();
  SsdDetector(SsdDetector&&) noexcept;
  SsdDetector& operator=(SsdDetector&&) noexcept;

  const SsdDetectorOptions& options() const { return options_; }

  /// Detections in `region` of an 8-bit BGR image, best score first, in the whole image's pixels.
  std::vector<SsdDetection> detect(const cv::Mat& bgr, const cv::Rect& region) const;
  std::vector<SsdDetection> detect(const cv::Mat& bgr) const {
    return detect(bgr, cv::Rect(0, 0, bgr.cols, bgr.rows));
  }

 private:
  SsdDetectorOptions options_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rigsense
