#pragma once
// The face front end's two stages on one camera's frames (issue 4, report 001 §3.1):
//  - detection: FaceDetector (the best-scoring face; images wider than 640 px downscaled for
//    the cascade, max_detection_width_px) + SdmLandmarkDetector::fit in its box;
//  - tracking: the previous frame's 68 landmarks followed by pyramidal Lucas-Kanade
//    (cv::calcOpticalFlowPyrLK, Bouguet's pyramidal KLT) forward to this frame and back again,
//    then one SdmLandmarkDetector::refine started from the tracked shape: SDM's mean shape placed
//    by the similarity fitted to the tracked points (refining the tracked points themselves
//    drifts, see face_tracker.cpp).
// Tracking confidence = the fraction of the 68 points that pass the forward-backward check
// (Kalal et al. 2010): KLT found the point both ways and the backward track lands within
// max_forward_backward_px (1 px) of where it started. Only passing points place the shape.
// Detection runs on the first frame, every detect_every-th frame since the last detection, after
// a lost frame, and in the same frame when tracking confidence falls below min_confidence (the
// frame then reports the detection stage, its tracking_confidence the failed tracking's).
// No face found -> stage lost, no landmarks; the next frame detects again.
//
// Not thread-safe (FaceDetector is not); one FaceTracker per camera.
#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/face/face_detector.hpp"
#include "rigsense/face/landmark_detector.hpp"

namespace rigsense::face {

struct FaceTrackerOptions {
  int detect_every = 10;                 ///< frames between full detections (1: detect every frame)
  double min_confidence = 0.5;           ///< tracking confidence below which the frame re-detects
  double max_forward_backward_px = 1.0;  ///< forward-backward distance a tracked point may have
  int klt_window_px = 21;                ///< side of KLT's search window (per pyramid level)
  int klt_pyramid_levels = 3;            ///< pyramid levels above the full image
  /// KLT sees the previous shape's bounding box grown by this share of its larger side (plus the
  /// KLT window) on every side: how far the face may move between two frames.
  double tracking_margin = 0.75;
  FaceDetectorOptions detector = [] {
    FaceDetectorOptions d;
    d.max_detection_width_px = 640;  // 1280x960 detection in ~50 ms instead of ~124 ms
    return d;
  }();
  std::string landmark_model;  ///< SDM model file (empty: default_landmark_model_path())

  void check() const;
};

enum class FaceTrackerStage { detection, tracking, lost };
const char* to_string(FaceTrackerStage stage);

struct FaceTrackerResult {
  FaceTrackerStage stage = FaceTrackerStage::lost;
  Landmarks landmarks;  ///< (68, 2) pixels, FG-NET order; empty when lost
  cv::Rect box;         ///< the detector's box, or on tracking frames that box moved with the shape
  /// detection: the detector's confidence (FaceDetection::confidence); tracking: the fraction of
  /// points passing the forward-backward check; lost: 0.
  double confidence = 0;
  double tracking_confidence = -1;  ///< the forward-backward fraction when tracking ran this frame, else -1
  double time_ms = 0;               ///< steady_clock time of the stage(s) run this frame
  bool has_face() const { return stage != FaceTrackerStage::lost; }
};

class FaceTracker {
 public:
  /// Loads the cascade and the landmark model; FileError naming the file when one is missing.
  explicit FaceTracker(const FaceTrackerOptions& options = {});
  /// With an already loaded landmark model (shared between cameras: fit/refine keep no state).
  FaceTracker(const FaceTrackerOptions& options, std::shared_ptr<const SdmLandmarkDetector> landmarks);

  /// One frame, CV_8UC1 grey or CV_8UC3 BGR (CV_8UC4 BGRA too). Frames are expected at one size;
  /// a size change re-detects. Empty image -> InvalidArgument naming "image".
  FaceTrackerResult update(const cv::Mat& image);
  /// Forgets the face: the next update detects.
  void reset();
  /// Where the face that matters is expected in the image (pixels), e.g. the child's head from the
  /// tracked skeletons projected into this camera; nullopt: none (the detector's first face). With
  /// a point, a detection takes, of the faces whose box grown by half its size holds the point, the
  /// one whose centre is nearest it, and no face when none holds it; a tracked face that no longer
  /// holds it is detected again: a therapist beside the child is not tracked in the child's place.
  void set_expected_face_px(const std::optional<Eigen::Vector2d>& point_px) { expected_face_px_ = point_px; }

  const FaceTrackerOptions& options() const { return options_; }

 private:
  FaceTrackerResult detect(const cv::Mat& grey);
  /// The distance from the expected point to the box's centre when the box grown by half its size
  /// holds it, else infinity.
  double distance_if_holds(const cv::Rect& box) const;
  /// The tracked and refined shape, or a lost result when KLT lost the face.
  FaceTrackerResult track(const cv::Mat& grey);
  void build_pyramid(const cv::Mat& grey, std::vector<cv::Mat>& pyramid) const;
  /// Where KLT runs this frame: the previous shape's neighbourhood, clipped to the image.
  cv::Rect tracking_region(const cv::Size& image_size) const;

  FaceTrackerOptions options_;
  FaceDetector detector_;
  std::shared_ptr<const SdmLandmarkDetector> landmarks_;
  // Previous frame: its grey image (owned), its shape and box, frames since the last detection.
  cv::Mat previous_grey_;
  cv::Size previous_size_;
  Landmarks previous_shape_;
  cv::Rect previous_box_;
  int frames_since_detection_ = 0;
  std::optional<Eigen::Vector2d> expected_face_px_;
  cv::Mat grey_buffer_;  // BGR input converted (grey input is used in place)
};

}  // namespace rigsense::face
