#pragma once
// The face chain of one camera's frames (or one photograph) as rows for offline analysis (issue 28,
// rigsense-extract, docs/extract.md). No kernel of its own: it runs the library's chain exactly as
// its users do:
//  - video frames: FaceTracker (detection + SDM landmarks, then KLT + SDM tracking; the runner's
//    camera_selection module's stages);
//  - photographs: CheckedFaceDetector's faces, frontalface_default's where it finds none, and
//    SdmLandmarkDetector::fit in the box (the chain of scripts/eval-eyes --protocol l); or, with
//    photo_detector = neural, BlazeFace's faces (NeuralFaceDetector, their boxes in alt2's frame),
//    the cascades' where it finds none;
// then, for every face, the head pose (face::head_pose on the 68 landmarks), each eye's centre by
// the improved IDO in the region of the landmarks' eye corners refined by PupilRefiner (the runner's
// gaze module), and the gaze angles of eq 3-4, composed with the head pose into the camera frame.
// With identity_model / expression_model: the LBP recognisers (FaceRecognizer::load) on each face's
// recognition_region of the landmarks, as the runner's face_recognition module gives them a face.
//
// Face ids: video mode with max_faces = 1 follows one face (FaceTracker's); its id is kept while
// the tracker keeps the face and a detection's box overlaps the last box with IoU >=
// same_face_min_iou, else the face gets the next id. With max_faces > 1, one FaceTracker per face:
// every detect_every-th frame (and every frame while none is followed) the detector looks for faces
// no tracker holds (box IoU < same_face_min_iou with every followed box); each new one gets a
// FaceTracker whose expected face is the box's centre (so its own re-detections stay on that face)
// and the next id. A tracker that loses its face is dropped (the face, found again, gets a new id),
// and of two trackers on one face (IoU > 0.5) the newer. Photos: the face's rank in the detector's
// order (0 the first).
//
// Not thread-safe (FaceTracker, FaceDetector are not): one FaceExtractor per thread.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/face/checked_face_detector.hpp"
#include "rigsense/face/face_detector.hpp"
#include "rigsense/face/face_recognizer.hpp"
#include "rigsense/face/face_tracker.hpp"
#include "rigsense/face/gaze_angles.hpp"
#include "rigsense/face/head_pose.hpp"
#include "rigsense/face/landmark_detector.hpp"
#include "rigsense/face/neural_face_detector.hpp"
#include "rigsense/face/pupil_refiner.hpp"
#include "rigsense/geometry/camera.hpp"

namespace rigsense::face {

enum class ExtractionMode {
  video,   ///< consecutive frames of one camera: FaceTracker
  photos,  ///< unrelated photographs: every image detected on its own
};
const char* to_string(ExtractionMode mode);

enum class PhotoFaceDetector {
  cascades,  ///< CheckedFaceDetector, then frontalface_default (the evaluations' chain)
  neural,    ///< NeuralFaceDetector (short range), then the cascades where it finds none
};
const char* to_string(PhotoFaceDetector detector);
/// "cascades" / "neural"; InvalidArgument naming `argument` otherwise.
PhotoFaceDetector photo_face_detector_from_name(const std::string& name,
                                                const char* argument = "photo_detector");

struct FaceExtractorOptions {
  ExtractionMode mode = ExtractionMode::video;
  FaceTrackerOptions tracker;  ///< video mode (FaceTracker's defaults)
  /// Photos: rows for at most this many faces, in the detector's order. Video: 1 follows one face
  /// (FaceTracker's, as the runner); more follow up to this many at once (below).
  int max_faces = 1;
  std::string landmark_model;       ///< SDM model file (empty: default_landmark_model_path())
  bool refine_pupils = true;        ///< PupilRefiner after the IDO, as the runner's gaze module
  std::string pupil_refiner_model;  ///< empty: default_pupil_refiner_path()
  GazeAngleParameters gaze;         ///< eq 3-4 (uncalibrated defaults)
  double same_face_min_iou = 0.3;   ///< video: a re-detected face keeps its id from this overlap
  PhotoFaceDetector photo_detector = PhotoFaceDetector::cascades;  ///< photos mode
  NeuralFaceDetectorOptions neural_detector;                       ///< photo_detector = neural
  /// FaceRecognizer model files (FaceRecognizer::save); empty: no identity / expression.
  std::string identity_model, expression_model;

  void check() const;  ///< InvalidArgument naming the field
};

/// One eye: 0 is the eye on the image's left (FG-NET eye A: corners 27, 29), 1 the other (32, 34).
struct ExtractedEye {
  bool success = false;         ///< the IDO found a centre (the refiner only moves it)
  cv::Point2d centre_px{0, 0};  ///< refined centre (the IDO's when the refiner is off)
  cv::Point2d ido_centre_px{0, 0};
  double radius_px = 0;                        ///< the IDO's iris radius
  double confidence = 0;                       ///< the IDO's, in [0, 1]
  cv::Point2d outer_px{0, 0}, inner_px{0, 0};  ///< the landmarks' corners
  EyeAngles angles;                            ///< eq 3-4, eye in head (valid when success)
};

struct ExtractedFace {
  int face_id = -1;      ///< -1: no face this frame
  bool success = false;  ///< landmarks found (the rest of the row depends on it)
  std::string stage;     ///< "detection", "tracking", "photo" or "lost"
  cv::Rect box;
  double confidence = 0;  ///< FaceTrackerResult::confidence, or the photo detector's
  Landmarks landmarks;    ///< (68, 2) pixels when success
  HeadPoseResult head_pose;
  ExtractedEye eyes[2];
  bool gaze_success = false;             ///< at least one eye found and the head pose succeeded
  EyeAngles gaze_in_head;                ///< the mean of the found eyes' angles
  Eigen::Vector3d gaze_in_cam{0, 0, 0};  ///< unit, camera frame (x right, y down, z forward)
  /// Of gaze_in_cam: yaw = atan2(-x, -z) (> 0 towards the image's left, 0 into the camera),
  /// pitch = asin(y) (> 0 down); the head pose's sign conventions.
  double gaze_yaw_rad = 0, gaze_pitch_rad = 0;
  /// The identity and expression models' predictions (FaceRecognizer::predict) on the face's
  /// recognition_region (the landmarks' square, twice their extent): nullopt without the model or a
  /// face; success false when the recogniser's detector found no face there (or it is < 16 px).
  std::optional<FaceRecognition> identity, expression;
  double time_ms = 0;  ///< steady_clock time of this face's chain (detection/tracking included)
};

/// OpenFace's intrinsics for an image of unknown camera: fx = fy = 500 * width / 640, the centre
/// at the image's centre ((width - 1) / 2, (height - 1) / 2).
geometry::Intrinsics<double> intrinsics_for_image_size(const cv::Size& size);

class FaceExtractor {
 public:
  /// Loads the cascades and the models; FileError naming a file that does not load (the identity
  /// and expression models: "identity_model: PATH: why"; InvalidArgument when one is not trained).
  explicit FaceExtractor(const FaceExtractorOptions& options = {});

  /// The faces of one frame (CV_8UC1 grey or CV_8UC3 BGR): one row per face (video: each followed
  /// face, by id; photos: up to max_faces in the detector's order), or one row with face_id -1 and
  /// success false when there is none. An empty image gives that failed row too (a broken frame),
  /// and resets the tracker. `intrinsics` for the head pose (intrinsics_for_image_size when
  /// nullopt).
  std::vector<ExtractedFace> process(
      const cv::Mat& image, const std::optional<geometry::Intrinsics<double>>& intrinsics = std::nullopt);
  /// Forgets the tracked face (video mode); the next frame detects and gets a new id.
  void reset();

  const FaceExtractorOptions& options() const { return options_; }

 private:
  void complete(const cv::Mat& grey, const geometry::Intrinsics<double>& intrinsics,
                ExtractedFace& face) const;

  FaceExtractorOptions options_;
  std::shared_ptr<const SdmLandmarkDetector> landmarks_;
  std::optional<PupilRefiner> refiner_;
  std::optional<FaceRecognizer> identity_, expression_;
  std::vector<ExtractedFace> process_several(const cv::Mat& grey, const geometry::Intrinsics<double>& k);

  struct Track {
    std::unique_ptr<FaceTracker> tracker;
    int id = 0;
    cv::Rect box;
  };
  std::unique_ptr<FaceTracker> tracker_;          // video, one face
  std::vector<Track> tracks_;                     // video, several faces
  std::unique_ptr<FaceDetector> spawn_detector_;  // video, several faces: finds new ones
  int frames_since_spawn_ = 0;
  std::unique_ptr<CheckedFaceDetector> photo_detector_;  // photos
  std::unique_ptr<FaceDetector> photo_fallback_;         // photos: frontalface_default
  std::unique_ptr<NeuralFaceDetector> photo_network_;    // photos, photo_detector = neural
  int next_id_ = 0;
  int current_id_ = -1;
  cv::Rect last_box_;
  cv::Mat grey_;
};

}  // namespace rigsense::face
