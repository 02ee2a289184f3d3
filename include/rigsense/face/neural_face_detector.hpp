#pragma once
// Face detection by a neural network: MediaPipe's BlazeFace (Bazarevsky et al. 2019, "BlazeFace:
// Sub-millisecond Neural Face Detection on Mobile GPUs"), the short-range model (128 x 128 input,
// faces within about 2 m of a camera that frames them: photographs, a webcam) or the full-range one
// (192 x 192, faces up to about 5 m: a room camera), from the npm package @mediapipe/face_detection
// (Apache 2.0), rebuilt as ONNX by scripts/fetch-pose-model and run by OpenCV dnn
// (rigsense/core/ssd_detector.hpp: anchors, decoding, weighted non-maximum suppression).
//
// Each face comes with the network's score (a sigmoid: `confidence`), its box and six keypoints
// (the person's right eye, left eye, nose tip, mouth centre, right and left ear tragion; "right"
// is the person's, the image's left in a frontal face). The network sees the whole image
// letterboxed into its input, so a face must fill enough of it: with `tiles`, it also sees
// overlapping squares of the image (faces small in a wide frame are seen larger).
//
// `cascade_box` is the box mapped into the frame of OpenCV's alt2 Haar cascade (FaceDetector), the
// frame the SDM landmark model was trained in: a square centred `kCascadeCentreBelowEyes` of the
// eye distance below the eyes' midpoint, `kCascadeWidthOverEyeDistance` eye distances wide.
// Measured on FG-NET subjects 001-050 (the landmark model's training subjects, not the 051-066
// it is evaluated on): docs/face-frontend.md, "Neural face detector".
//
// Not thread-safe (cv::dnn::Net::forward is not): one per thread.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace rigsense::face {

enum class NeuralFaceModel { short_range, full_range };

/// "short_range" / "full_range"; throws InvalidArgument naming `argument` for anything else.
NeuralFaceModel neural_face_model_from_name(const std::string& name, const char* argument = "model");
const char* neural_face_model_name(NeuralFaceModel model);

struct NeuralFaceDetectorOptions {
  /// Folder with face_detection_short_range.onnx / face_detection_full_range.onnx; "" ->
  /// default_face_detection_model_dir().
  std::string model_dir;
  NeuralFaceModel model = NeuralFaceModel::short_range;
  double score_threshold = 0.5;  ///< MediaPipe's min_score_thresh of the short-range graph
  double nms_iou = 0.3;          ///< weighted suppression overlap (MediaPipe's value)
  int max_faces = 0;             ///< keep the best-scoring faces only (0: all)
  /// Also run the network on square tiles of side min(W, H) along the long side (overlapping by
  /// half a tile), so faces in a wide image are seen larger; one more network run per tile.
  bool tiles = false;
  /// OpenCV's (process-wide) thread count set when the detector is made; 0 leaves it as it is.
  int threads = 1;
  void check() const;
};

/// Indices into NeuralFaceDetection::keypoints.
enum NeuralFaceKeypoint { right_eye = 0, left_eye, nose_tip, mouth_centre, right_ear, left_ear };

struct NeuralFaceDetection {
  cv::Rect2d box;                            ///< the network's box, pixels
  double confidence = 0;                     ///< the network's score, in [0, 1]
  std::array<Eigen::Vector2d, 6> keypoints;  ///< NeuralFaceKeypoint order, pixels
  cv::Rect cascade_box;                      ///< the box in alt2's frame (above), for the landmark model
};

/// Width of alt2's box over the distance between the eye keypoints, and the distance of its centre
/// below their midpoint in eye distances (FG-NET 001-050 medians; see the header comment).
inline constexpr double kCascadeWidthOverEyeDistance = 2.40;
inline constexpr double kCascadeCentreBelowEyes = 0.27;

/// The square in alt2's frame of a face whose eye keypoints are `right_eye` and `left_eye`.
cv::Rect cascade_box_from_eyes(const Eigen::Vector2d& right_eye, const Eigen::Vector2d& left_eye);

/// $RIGSENSE_FACE_DETECTION_MODEL_DIR when set (it must be a folder), else face_detection/ in the
/// first of rigsense::model_search_dirs() that has it; FileError naming scripts/fetch-pose-model
/// when it is missing.
std::string default_face_detection_model_dir();

class NeuralFaceDetector {
 public:
  explicit NeuralFaceDetector(const NeuralFaceDetectorOptions& options = {});
  ~NeuralFaceDetector();
  NeuralFaceDetector(NeuralFaceDetector&&) noexcept;
  NeuralFaceDetector& operator=(NeuralFaceDetector&&) noexcept;

  const NeuralFaceDetectorOptions& options() const { return options_; }

  /// Faces in an 8-bit BGR or grey image, best confidence first. An empty image throws
  /// InvalidArgument; an image without a face gives an empty list.
  std::vector<NeuralFaceDetection> detect(const cv::Mat& image);

 private:
  NeuralFaceDetectorOptions options_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rigsense::face
