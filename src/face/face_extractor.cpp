// FaceExtractor (include/rigsense/face/face_extractor.hpp): the library's face chain, one frame at
// a time, as rows.
#include "rigsense/face/face_extractor.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/eye_centre.hpp"
#include "rigsense/face/eye_region.hpp"
#include "rigsense/face/landmarks.hpp"

namespace rigsense::face {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The face model's frame (face_model_3d.hpp: y down, z into the head) from the gaze's head frame
// (gaze_angles.hpp: y to the chin, z out of the face): 180 degrees about y, as the runner's
// camera_selection module composes them.
const Eigen::Matrix3d kModelFromGazeHead = Eigen::Vector3d(-1, 1, -1).asDiagonal();

/// A FaceRecognizer model file; FileError "field: PATH: why" when it does not load.
std::optional<FaceRecognizer> load_recognizer(const std::string& path, const char* field) {
  if (path.empty()) return std::nullopt;
  std::optional<FaceRecognizer> recognizer;
  try {
    recognizer.emplace(FaceRecognizer::load(path));
  } catch (const std::exception& e) {
    const std::string why = e.what();
    // FaceRecognizer::load's messages start with the path already
    throw FileError(std::string(field) + ": " + (why.rfind(path, 0) == 0 ? why : path + ": " + why));
  }
  require(recognizer->trained(), field, path, ": the model is not trained");
  return recognizer;
}

// The smallest region the recognisers are given (the runner's face_recognition module's limit).
constexpr int kMinRecognitionSidePx = 16;

}  // namespace

const char* to_string(ExtractionMode mode) { return mode == ExtractionMode::photos ? "photos" : "video"; }

const char* to_string(PhotoFaceDetector detector) {
  return detector == PhotoFaceDetector::neural ? "neural" : "cascades";
}

PhotoFaceDetector photo_face_detector_from_name(const std::string& name, const char* argument) {
  if (name == "cascades") return PhotoFaceDetector::cascades;
  if (name == "neural") return PhotoFaceDetector::neural;
  throw InvalidArgument(std::string(argument) + ": must be 'cascades' or 'neural', got '" + name + "'");
}

void FaceExtractorOptions::check() const {
  tracker.check();
  gaze.check();
  neural_detector.check();
  require(max_faces >= 1, "max_faces", "must be at least 1, got ", max_faces);
  require(std::isfinite(same_face_min_iou) && same_face_min_iou >= 0 && same_face_min_iou <= 1,
          "same_face_min_iou", "must be in [0, 1], got ", same_face_min_iou);
}

geometry::Intrinsics<double> intrinsics_for_image_size(const cv::Size& size) {
  require(size.width > 0 && size.height > 0, "size", "must be positive, got ", size.width, "x", size.height);
  geometry::Intrinsics<double> k;
  k.fx = k.fy = 500.0 * size.width / 640.0;
  k.cx = (size.width - 1) / 2.0;
  k.cy = (size.height - 1) / 2.0;
  k.width = size.width;
  k.height = size.height;
  return k;
}

FaceExtractor::FaceExtractor(const FaceExtractorOptions& options) : options_(options) {
  options_.check();
  landmarks_ = std::make_shared<const SdmLandmarkDetector>(
      SdmLandmarkDetector::load(landmark_model_path(options_.landmark_model)));
  if (options_.refine_pupils) {
    refiner_.emplace(PupilRefiner::load(options_.pupil_refiner_model.empty() ? default_pupil_refiner_path()
                                                                             : options_.pupil_refiner_model));
  }
  identity_ = load_recognizer(options_.identity_model, "identity_model");
  expression_ = load_recognizer(options_.expression_model, "expression_model");
  if (options_.mode == ExtractionMode::video) {
    if (options_.max_faces == 1) {
      tracker_ = std::make_unique<FaceTracker>(options_.tracker, landmarks_);
    } else {
      spawn_detector_ = std::make_unique<FaceDetector>(options_.tracker.detector);
    }
  } else {
    // scripts/eval-eyes --protocol l: CheckedFaceDetector (its defaults), then frontalface_default.
    photo_detector_ = std::make_unique<CheckedFaceDetector>();
    FaceDetectorOptions fallback;
    fallback.cascade = "haarcascade_frontalface_default.xml";
    photo_fallback_ = std::make_unique<FaceDetector>(fallback);
    if (options_.photo_detector == PhotoFaceDetector::neural)
      photo_network_ = std::make_unique<NeuralFaceDetector>(options_.neural_detector);
  }
}

void FaceExtractor::reset() {
  if (tracker_) tracker_->reset();
  tracks_.clear();
  frames_since_spawn_ = 0;
  current_id_ = -1;
}

std::vector<ExtractedFace> FaceExtractor::process(
    const cv::Mat& image, const std::optional<geometry::Intrinsics<double>>& intrinsics) {
  const auto start = Clock::now();
  std::vector<ExtractedFace> faces;
  const bool usable = !image.empty() && image.depth() == CV_8U &&
                      (image.channels() == 1 || image.channels() == 3 || image.channels() == 4);
  if (!usable) {  // a broken frame: a failed row, and the next frame detects
    reset();
    ExtractedFace lost;
    lost.stage = "lost";
    faces.push_back(lost);
    return faces;
  }
  cv::Mat grey = image;
  if (image.channels() != 1) {
    cv::cvtColor(image, grey_, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    grey = grey_;
  }
  const geometry::Intrinsics<double> k = intrinsics ? *intrinsics : intrinsics_for_image_size(grey.size());

  if (options_.mode == ExtractionMode::video && options_.max_faces > 1) {
    faces = process_several(grey, k);
    for (auto& face : faces) face.time_ms = ms_since(start) / double(faces.size());
    return faces;
  }
  if (options_.mode == ExtractionMode::video) {
    const FaceTrackerResult tracked = tracker_->update(grey);
    ExtractedFace face;
    face.stage = to_string(tracked.stage);
    face.confidence = tracked.confidence;
    face.box = tracked.box;
    if (tracked.has_face()) {
      const bool same =
          current_id_ >= 0 && (tracked.stage == FaceTrackerStage::tracking ||
                               intersection_over_union(tracked.box, last_box_) >= options_.same_face_min_iou);
      if (!same) current_id_ = next_id_++;
      last_box_ = tracked.box;
      face.face_id = current_id_;
      face.success = true;
      face.landmarks = tracked.landmarks;
      complete(grey, k, face);
    } else {
      current_id_ = -1;
    }
    face.time_ms = ms_since(start);
    faces.push_back(std::move(face));
    return faces;
  }

  // Photos: the network's faces, best first, in alt2's frame; else (or without the network) the
  // checked detector's faces in its order, else the fallback's, the largest first.
  std::vector<std::pair<cv::Rect, double>> boxes;
  if (photo_network_)
    for (const auto& f : photo_network_->detect(grey)) boxes.emplace_back(f.cascade_box, f.confidence);
  if (boxes.empty())
    for (const auto& f : photo_detector_->detect(grey)) boxes.emplace_back(f.box, f.confidence);
  if (boxes.empty()) {
    std::vector<FaceDetection> found = photo_fallback_->detect(grey);
    std::stable_sort(found.begin(), found.end(), [](const FaceDetection& a, const FaceDetection& b) {
      return a.box.area() > b.box.area();
    });
    for (const auto& f : found) boxes.emplace_back(f.box, f.confidence);
  }
  if (int(boxes.size()) > options_.max_faces) boxes.resize(std::size_t(options_.max_faces));
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    ExtractedFace face;
    face.face_id = int(i);
    face.stage = "photo";
    face.box = boxes[i].first;
    face.confidence = boxes[i].second;
    face.landmarks = landmarks_->fit(grey, face.box);
    face.success = face.landmarks.rows() == fgnet::num_points && face.landmarks.allFinite();
    if (face.success) complete(grey, k, face);
    faces.push_back(std::move(face));
  }
  if (faces.empty()) {
    ExtractedFace lost;
    lost.stage = "lost";
    faces.push_back(lost);
  }
  for (auto& face : faces) face.time_ms = ms_since(start) / double(faces.size());
  return faces;
}

std::vector<ExtractedFace> FaceExtractor::process_several(const cv::Mat& grey,
                                                          const geometry::Intrinsics<double>& k) {
  const auto centre = [](const cv::Rect& box) {
    return Eigen::Vector2d(box.x + box.width / 2.0, box.y + box.height / 2.0);
  };
  std::vector<ExtractedFace> faces;
  const auto row = [&](const Track& track, const FaceTrackerResult& result) {
    ExtractedFace face;
    face.face_id = track.id;
    face.success = true;
    face.stage = to_string(result.stage);
    face.confidence = result.confidence;
    face.box = result.box;
    face.landmarks = result.landmarks;
    complete(grey, k, face);
    faces.push_back(std::move(face));
  };
  // The followed faces, each tracker kept on its own face by the expected point.
  std::vector<Track> kept;
  std::vector<FaceTrackerResult> results;
  for (Track& track : tracks_) {
    track.tracker->set_expected_face_px(centre(track.box));
    FaceTrackerResult result = track.tracker->update(grey);
    if (!result.has_face()) continue;
    bool duplicate = false;
    for (const Track& other : kept) duplicate |= intersection_over_union(other.box, result.box) > 0.5;
    if (duplicate) continue;  // the older tracker (lower id) keeps the face
    track.box = result.box;
    kept.push_back(std::move(track));
    results.push_back(std::move(result));
  }
  tracks_ = std::move(kept);
  for (std::size_t i = 0; i < tracks_.size(); ++i) row(tracks_[i], results[i]);
  // New faces: every detect_every-th frame, and every frame while none is followed.
  const bool due = tracks_.empty() || ++frames_since_spawn_ >= options_.tracker.detect_every;
  if (due && int(tracks_.size()) < options_.max_faces) {
    frames_since_spawn_ = 0;
    for (const FaceDetection& found : spawn_detector_->detect(grey)) {
      if (int(tracks_.size()) >= options_.max_faces) break;
      bool held = false;
      for (const Track& track : tracks_) {
        held |= intersection_over_union(track.box, found.box) >= options_.same_face_min_iou;
      }
      if (held) continue;
      Track track{std::make_unique<FaceTracker>(options_.tracker, landmarks_), 0, found.box};
      track.tracker->set_expected_face_px(centre(found.box));
      const FaceTrackerResult result = track.tracker->update(grey);
      if (!result.has_face()) continue;
      bool duplicate = false;
      for (const Track& other : tracks_) duplicate |= intersection_over_union(other.box, result.box) > 0.5;
      if (duplicate) continue;
      track.id = next_id_++;
      track.box = result.box;
      row(track, result);
      tracks_.push_back(std::move(track));
    }
  }
  std::sort(faces.begin(), faces.end(),
            [](const ExtractedFace& a, const ExtractedFace& b) { return a.face_id < b.face_id; });
  if (faces.empty()) {
    ExtractedFace lost;
    lost.stage = "lost";
    faces.push_back(lost);
  }
  return faces;
}

void FaceExtractor::complete(const cv::Mat& grey, const geometry::Intrinsics<double>& intrinsics,
                             ExtractedFace& face) const {
  if (identity_ || expression_) {
    std::vector<Eigen::Vector2d> points;
    for (int i = 0; i < face.landmarks.rows(); ++i)
      points.emplace_back(face.landmarks(i, 0), face.landmarks(i, 1));
    const cv::Rect region = recognition_region(points, grey.size());
    const bool usable = region.width >= kMinRecognitionSidePx && region.height >= kMinRecognitionSidePx;
    const auto recognise = [&](const std::optional<FaceRecognizer>& model,
                               std::optional<FaceRecognition>& out) {
      if (!model) return;
      out = usable ? model->predict(grey(region)) : FaceRecognition{};
    };
    recognise(identity_, face.identity);
    recognise(expression_, face.expression);
  }
  try {
    face.head_pose = head_pose(face.landmarks, intrinsics);
  } catch (const InvalidArgument& e) {
    face.head_pose = {};
    face.head_pose.message = e.what();
  }
  const auto point = [&](int i) { return cv::Point2d(face.landmarks(i, 0), face.landmarks(i, 1)); };
  const int corners[2][2] = {{fgnet::outer_corner_a, fgnet::inner_corner_a},
                             {fgnet::outer_corner_b, fgnet::inner_corner_b}};
  int found = 0;
  EyeAngles mean;
  for (int e = 0; e < 2; ++e) {
    ExtractedEye& eye = face.eyes[e];
    eye.outer_px = point(corners[e][0]);
    eye.inner_px = point(corners[e][1]);
    cv::Rect region;
    try {
      region = eye_region_from_corners(eye.outer_px, eye.inner_px);
    } catch (const InvalidArgument&) {
      continue;  // corners within 2 px: a face too small (or too turned) for its eyes
    }
    const EyeCentreResult centre = locate_eye_centre(grey, region);
    if (!centre.success) continue;
    eye.success = true;
    eye.ido_centre_px = eye.centre_px = centre.centre_px;
    eye.radius_px = centre.radius_px;
    eye.confidence = centre.confidence;
    if (refiner_) {
      try {
        eye.centre_px = refiner_->refine(grey, eye.outer_px, eye.inner_px, centre.centre_px);
      } catch (const InvalidArgument&) {
        // The region's own checks come first, so this is not expected; the IDO's centre stands.
      }
    }
    eye.angles = gaze_angles(eye.centre_px, eye.outer_px, eye.inner_px, options_.gaze);
    mean.theta_rad += eye.angles.theta_rad;
    mean.phi_rad += eye.angles.phi_rad;
    ++found;
  }
  if (found == 0 || !face.head_pose.success) return;
  face.gaze_in_head = {mean.theta_rad / found, mean.phi_rad / found};
  const Eigen::Matrix3d cam_from_gaze_head = face.head_pose.pose.R() * kModelFromGazeHead;
  face.gaze_in_cam = (cam_from_gaze_head * gaze_direction_in_head(face.gaze_in_head)).normalized();
  if (!face.gaze_in_cam.allFinite()) return;
  face.gaze_success = true;
  face.gaze_yaw_rad = std::atan2(-face.gaze_in_cam.x(), -face.gaze_in_cam.z());
  face.gaze_pitch_rad = std::asin(std::clamp(face.gaze_in_cam.y(), -1.0, 1.0));
}

}  // namespace rigsense::face
