#pragma once
// 2-D body keypoints of every person in a colour image: MediaPipe's BlazePose (Bazarevsky et al.
// 2020, "BlazePose: On-device Real-time Body Pose tracking"), its person detector and its landmark
// network, rebuilt as ONNX by scripts/fetch-pose-model and run by OpenCV dnn (docs/body-pose.md).
//
//  1. Person detector (224 x 224, letterboxed, RGB in [-1, 1]): 2254 SSD anchors, each with a
//     score, a face box and 4 body keypoints (hip centre, a point on the full-body circle, shoulder
//     centre, a point on the upper-body circle); weighted non-maximum suppression (IoU 0.3).
//  2. Region of interest per person: centred on the hip centre, side 2 |kp1 - kp0| x 1.25, turned
//     so the hip -> circle point vector is upright (MediaPipe's pose_detection_to_roi).
//  3. Landmark network (256 x 256 crop of that rotated square, RGB in [0, 1]): 33 keypoints (x, y
//     in the crop, visibility logit) + a pose-present score; mapped back to image pixels.
//
// The library never sets threads behind the caller's back except through `threads` below.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace rigsense::body {

enum class PoseModelVariant { lite, full, heavy };

/// "lite" / "full" / "heavy"; throws InvalidArgument naming `argument` for anything else.
PoseModelVariant pose_model_variant_from_name(const std::string& name, const char* argument = "variant");
const char* pose_model_variant_name(PoseModelVariant variant);

struct PoseEstimatorOptions {
  /// Folder with pose_detection.onnx and pose_landmark_<variant>.onnx; "" -> default_pose_model_dir().
  std::string model_dir;
  PoseModelVariant variant = PoseModelVariant::full;
  double detection_threshold = 0.5;  ///< detector score (MediaPipe's min_detection_confidence)
  double presence_threshold = 0.5;   ///< landmark network's pose-present score to keep a person
  double nms_iou = 0.3;              ///< weighted NMS overlap (MediaPipe's value)
  double roi_scale = 1.25;           ///< side of the region of interest over the detector's circle
  int max_people = 4;                ///< most people kept, highest detector score first
  /// Also run the detector on square tiles of side min(W, H) along the long side (stride half a
  /// tile): people small in a wide image are seen larger (the detector sees 224 pixels). One more
  /// detector run per tile (29 ms each on one core); off for the rig, where people are large.
  bool detector_tiles = false;
  /// detect(): each further pass greys out the people found so far and runs the detector again
  /// (BlazePose's detector is made for the one main person of an image: in a crowd it scores the
  /// others low). Stops early when a pass finds nobody new or max_people are found.
  int detection_passes = 1;
  /// MediaPipe's heatmap refinement of the landmarks (7 x 7 cells of the network's 64 x 64
  /// heatmap around each), when the landmark ONNX has the heatmap output (Identity_3).
  bool refine_from_heatmap = true;
  /// track(): the detector runs again every this many frames (and whenever nobody is tracked).
  int redetect_interval = 15;
  /// track(), while nobody is tracked: the detector runs on every this many frames (1: every
  /// frame). An empty view then costs a detector run (about 30 ms on one core) a few times a
  /// second instead of on every frame; someone who comes in is found within this many frames.
  int empty_redetect_interval = 1;
  /// OpenCV's (process-wide) thread count set when the estimator is made; 0 leaves it as it is.
  /// 1 by default so the timings are one core's (docs/body-pose.md).
  int threads = 1;
  void check() const;
};

/// A square region of interest turned by `rotation_rad` (the crop's x axis is (cos, sin) in the
/// image, y down), centre and side in pixels.
struct PoseRoi {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double size_px = 0;
  double rotation_rad = 0;
};

/// One person found by the detector (before the landmark network).
struct PersonDetection {
  double score = 0;
  cv::Rect2d face_box;  ///< the detector's box (BlazePose's box is the face)
  std::array<Eigen::Vector2d, 4>
      keypoints;  ///< hip centre, full-body circle, shoulder centre, upper-body circle
  PoseRoi roi;    ///< step 2 above
};

using Keypoints2d =
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  ///< K x (x_px, y_px, confidence)

struct DetectedPerson {
  cv::Rect2d box;              ///< bounds of the keypoints with confidence >= 0.5 (all of them if none)
  double score = 0;            ///< the landmark network's pose-present score, in [0, 1]
  double detection_score = 0;  ///< the detector's (1 when the ROI was given)
  PoseRoi roi;                 ///< where the landmark network looked
  PoseRoi next_roi;       ///< the ROI these keypoints give for the next frame (tracking without the detector)
  Keypoints2d keypoints;  ///< 33 x (x, y, confidence): confidence = sigmoid(visibility logit)
  const std::vector<std::string>& names() const;  ///< pose_keypoint_names()
};

/// The 33 BlazePose keypoint names, COCO's where COCO has the joint ("nose", "left_eye",
/// "left_ear", "left_shoulder", "left_elbow", "left_wrist", "left_hip", "left_knee", "left_ankle",
/// and the right ones), MediaPipe's for the others ("left_eye_inner", "mouth_left", "left_pinky",
/// "left_index", "left_thumb", "left_heel", "left_foot_index", ...). Left is the person's left.
const std::vector<std::string>& pose_keypoint_names();
/// Index of a name in pose_keypoint_names(); throws InvalidArgument for an unknown one.
int pose_keypoint_index(const std::string& name);

/// Not thread-safe (the networks' buffers and track()'s state): one estimator per camera or thread.
class PoseEstimator {
 public:
  /// Loads both networks; throws FileError naming the file when one is missing or unreadable.
  explicit PoseEstimator(const PoseEstimatorOptions& options = {});
  ~PoseEstimator();
  PoseEstimator(PoseEstimator&&) noexcept;
  PoseEstimator& operator=(PoseEstimator&&) noexcept;

  /// Every person in a BGR image (CV_8UC3; CV_8UC1 is taken as grey), best first.
  /// Throws InvalidArgument("image: ...") for an empty image or another type.
  std::vector<DetectedPerson> detect(const cv::Mat& bgr);
  /// The detector alone (steps 1-2).
  std::vector<PersonDetection> detect_people(const cv::Mat& bgr);
  /// The landmark network on a given region (e.g. the previous frame's next_roi, or a box made
  /// square): the person there, or a DetectedPerson whose score is below the presence threshold.
  DetectedPerson landmarks_in(const cv::Mat& bgr, const PoseRoi& roi);
  /// Video: the landmark network on the previous frame's next_roi of each person (no detector),
  /// the detector (detect()) on the first frame, every redetect_interval frames, and when
  /// everyone is lost (then on every empty_redetect_interval-th frame until someone is found). People come
  /// back best first; a new person is found at the next detection.
  std::vector<DetectedPerson> track(const cv::Mat& bgr);
  /// Forgets the tracked people (the next track() runs the detector).
  void reset_tracking();
  /// How many times the person detector has run (detect(), track()); what an empty view costs.
  std::int64_t detector_runs() const;

  const PoseEstimatorOptions& options() const { return options_; }

 private:
  /// The detector on `region` of the image, results in the image's pixels.
  std::vector<PersonDetection> detect_in(const cv::Mat& bgr, const cv::Rect& region);
  struct Impl;
  PoseEstimatorOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// An upright square ROI around an axis-aligned box: side = scale x the longer side.
PoseRoi roi_from_box(const cv::Rect2d& box, double scale = 1.25);

/// The folder of the fetched models: $RIGSENSE_POSE_MODEL_DIR when set (it must be a folder),
/// else pose/ in the first of rigsense::model_search_dirs() that has it (scripts/fetch-pose-model
/// writes the source tree's; cmake --install copies it). Throws FileError naming what was tried
/// and how to fetch it.
std::string default_pose_model_dir();
/// default_pose_model_dir()/pose_landmark_<variant>.onnx, checked to exist (FileError if not).
std::string default_pose_model_path(PoseModelVariant variant = PoseModelVariant::full);

}  // namespace rigsense::body
