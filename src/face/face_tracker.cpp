// FaceTracker (include/rigsense/face/face_tracker.hpp): detection and KLT + SDM tracking stages.
#include "rigsense/face/face_tracker.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <chrono>
#include <cmath>
#include <limits>

namespace rigsense::face {
namespace {

using Clock = std::chrono::steady_clock;

double ms_elapsed_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// The grey image: `image` itself when grey (no copy), else converted into `buffer`. The result
/// must not be kept in a member: a header over the caller's pixels, into which a later
/// conversion would write (cv::Mat::create keeps a same-sized foreign buffer).
cv::Mat grey_of(const cv::Mat& image, cv::Mat& buffer) {
  require(!image.empty(), "image", "is empty");
  require(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3 || image.channels() == 4),
          "image", "must be 8-bit grey, BGR or BGRA, got type ", image.type());
  if (image.channels() == 1) return image;
  cv::cvtColor(image, buffer, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  return buffer;
}

/// Least-squares similarity (scale, rotation, shift) taking a[i] to b[i] over the used points:
/// b ~ [c -s; s c] a + t, solved in closed form about the centroids.
struct Similarity2d {
  double c = 1, s = 0, tx = 0, ty = 0;
  cv::Point2f apply(const cv::Point2f& p) const {
    return {float(c * p.x - s * p.y + tx), float(s * p.x + c * p.y + ty)};
  }
  double scale() const { return std::hypot(c, s); }
};
Similarity2d fit_similarity(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b,
                            const std::vector<bool>& used) {
  double ax = 0, ay = 0, bx = 0, by = 0;
  int n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!used[i]) continue;
    ax += a[i].x, ay += a[i].y, bx += b[i].x, by += b[i].y, ++n;
  }
  Similarity2d sim;
  if (n == 0) return sim;
  ax /= n, ay /= n, bx /= n, by /= n;
  double dot = 0, cross = 0, norm = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!used[i]) continue;
    const double px = a[i].x - ax, py = a[i].y - ay, qx = b[i].x - bx, qy = b[i].y - by;
    dot += px * qx + py * qy;
    cross += px * qy - py * qx;
    norm += px * px + py * py;
  }
  if (norm > 0) sim.c = dot / norm, sim.s = cross / norm;
  sim.tx = bx - (sim.c * ax - sim.s * ay);
  sim.ty = by - (sim.s * ax + sim.c * ay);
  return sim;
}

}  // namespace

const char* to_string(FaceTrackerStage stage) {
  switch (stage) {
    case FaceTrackerStage::detection:
      return "detection";
    case FaceTrackerStage::tracking:
      return "tracking";
    case FaceTrackerStage::lost:
      return "lost";
  }
  return "lost";
}

void FaceTrackerOptions::check() const {
  require(detect_every >= 1, "detect_every", "must be at least 1, got ", detect_every);
  require(std::isfinite(min_confidence) && min_confidence >= 0 && min_confidence <= 1, "min_confidence",
          "must be in [0, 1], got ", min_confidence);
  require(std::isfinite(max_forward_backward_px) && max_forward_backward_px > 0, "max_forward_backward_px",
          "must be positive, got ", max_forward_backward_px);
  require(klt_window_px >= 5 && klt_window_px % 2 == 1, "klt_window_px", "must be odd and >= 5, got ",
          klt_window_px);
  require(klt_pyramid_levels >= 0 && klt_pyramid_levels <= 8, "klt_pyramid_levels", "must be in [0, 8], got ",
          klt_pyramid_levels);
  require(std::isfinite(tracking_margin) && tracking_margin > 0, "tracking_margin", "must be positive, got ",
          tracking_margin);
  detector.check();
}

FaceTracker::FaceTracker(const FaceTrackerOptions& options)
    : FaceTracker(options, std::make_shared<const SdmLandmarkDetector>(SdmLandmarkDetector::load(
                               options.landmark_model.empty() ? default_landmark_model_path()
                                                              : options.landmark_model))) {}

FaceTracker::FaceTracker(const FaceTrackerOptions& options,
                         std::shared_ptr<const SdmLandmarkDetector> landmarks)
    : options_(options), detector_((options.check(), options.detector)), landmarks_(std::move(landmarks)) {
  require(bool(landmarks_), "landmarks", "must be a landmark model, got null");
}

void FaceTracker::reset() {
  previous_shape_.resize(0, 2);
  previous_grey_.release();
  frames_since_detection_ = 0;
}

FaceTrackerResult FaceTracker::update(const cv::Mat& image) {
  const cv::Mat grey = grey_of(image, grey_buffer_);
  const bool can_track = previous_shape_.rows() == fgnet::num_points && !previous_grey_.empty() &&
                         previous_size_ == grey.size() && frames_since_detection_ < options_.detect_every;
  FaceTrackerResult result;
  if (can_track) {
    result = track(grey);
    // A tracked face that has drifted off the expected point (it follows someone else now) is
    // detected again.
    const bool where_expected = !expected_face_px_ || std::isfinite(distance_if_holds(result.box));
    if (result.has_face() && result.confidence >= options_.min_confidence && where_expected) {
      ++frames_since_detection_;
      previous_shape_ = result.landmarks;
      previous_box_ = result.box;
      grey.copyTo(previous_grey_);  // owned: `grey` may view the caller's pixels
      return result;
    }
  }
  const double tracking_ms = result.time_ms, tracking_confidence = result.tracking_confidence;
  result = detect(grey);
  result.time_ms += tracking_ms;
  result.tracking_confidence = tracking_confidence;
  frames_since_detection_ = 1;
  previous_size_ = grey.size();
  if (result.has_face()) {
    previous_shape_ = result.landmarks;
    previous_box_ = result.box;
  } else {
    reset();
  }
  return result;
}

cv::Rect FaceTracker::tracking_region(const cv::Size& image_size) const {
  double x0 = previous_shape_.col(0).minCoeff(), x1 = previous_shape_.col(0).maxCoeff();
  double y0 = previous_shape_.col(1).minCoeff(), y1 = previous_shape_.col(1).maxCoeff();
  const double margin = options_.tracking_margin * std::max(x1 - x0, y1 - y0) + options_.klt_window_px;
  const cv::Rect grown(int(std::floor(x0 - margin)), int(std::floor(y0 - margin)),
                       int(std::ceil(x1 - x0 + 2 * margin)), int(std::ceil(y1 - y0 + 2 * margin)));
  const cv::Rect region = grown & cv::Rect(cv::Point(0, 0), image_size);
  return region.area() > 0 ? region : cv::Rect(cv::Point(0, 0), image_size);
}

void FaceTracker::build_pyramid(const cv::Mat& grey, std::vector<cv::Mat>& pyramid) const {
  // tryReuseInputImage: level 0 views `grey` (a crop of a frame that outlives the pyramid, which
  // lives for one track() call), with the frame's own pixels around the crop as its border.
  cv::buildOpticalFlowPyramid(grey, pyramid, cv::Size(options_.klt_window_px, options_.klt_window_px),
                              options_.klt_pyramid_levels, /*withDerivatives=*/true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, /*tryReuseInputImage=*/true);
}

double FaceTracker::distance_if_holds(const cv::Rect& box) const {
  const Eigen::Vector2d centre(box.x + box.width / 2.0, box.y + box.height / 2.0);
  const Eigen::Vector2d offset = (*expected_face_px_ - centre).cwiseAbs();
  // the box grown by half its size on every side
  const bool holds = offset.x() <= box.width && offset.y() <= box.height;
  return holds ? offset.norm() : std::numeric_limits<double>::infinity();
}

FaceTrackerResult FaceTracker::detect(const cv::Mat& grey) {
  const auto start = Clock::now();
  FaceTrackerResult result;
  const auto faces = detector_.detect(grey);
  // With an expected point only a face there will do (another person's face is no face for the
  // caller); without one, the detector's first.
  std::optional<std::size_t> chosen;
  if (!expected_face_px_ && !faces.empty()) chosen = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; expected_face_px_ && i < faces.size(); ++i) {
    const double d = distance_if_holds(faces[i].box);
    if (d < best) best = d, chosen = i;
  }
  if (chosen) {
    const std::size_t c = *chosen;
    result.stage = FaceTrackerStage::detection;
    result.box = faces[c].box;
    result.confidence = faces[c].confidence;
    result.landmarks = landmarks_->fit(grey, result.box);
    grey.copyTo(previous_grey_);  // the next frame tracks from this one
  }
  result.time_ms = ms_elapsed_since(start);
  return result;
}

FaceTrackerResult FaceTracker::track(const cv::Mat& grey) {
  const auto start = Clock::now();
  FaceTrackerResult result;
  const int n = fgnet::num_points;
  const cv::Size window(options_.klt_window_px, options_.klt_window_px);
  // KLT runs on the face's neighbourhood only: both frames cropped to the previous shape's bounding
  // box grown by tracking_margin (and the KLT window), so the two pyramids cover a few times the
  // face instead of the whole frame (tracking cost at 640x480 with an 80 px face: about half).
  // A face that moves further than the margin in one frame is lost and detected again.
  const cv::Rect roi = tracking_region(grey.size());
  std::vector<cv::Mat> previous_pyramid, pyramid;
  build_pyramid(previous_grey_(roi), previous_pyramid);
  build_pyramid(grey(roi), pyramid);
  const cv::Point2f offset(float(roi.x), float(roi.y));
  std::vector<cv::Point2f> before(n), after, back;
  for (int i = 0; i < n; ++i)
    before[i] = cv::Point2f(float(previous_shape_(i, 0)), float(previous_shape_(i, 1))) - offset;
  std::vector<uchar> forward_ok, backward_ok;
  std::vector<float> errors;
  const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
  cv::calcOpticalFlowPyrLK(previous_pyramid, pyramid, before, after, forward_ok, errors, window,
                           options_.klt_pyramid_levels, stop);
  back = before;  // initial guess for the backward pass
  cv::calcOpticalFlowPyrLK(pyramid, previous_pyramid, after, back, backward_ok, errors, window,
                           options_.klt_pyramid_levels, stop, cv::OPTFLOW_USE_INITIAL_FLOW);
  for (int i = 0; i < n; ++i) before[i] += offset, after[i] += offset, back[i] += offset;
  std::vector<bool> passed(n);
  int passing = 0;
  const double limit_sq = options_.max_forward_backward_px * options_.max_forward_backward_px;
  for (int i = 0; i < n; ++i) {
    const cv::Point2f d = back[i] - before[i];
    passed[i] = forward_ok[i] && backward_ok[i] && double(d.x) * d.x + double(d.y) * d.y < limit_sq;
    passing += passed[i];
  }
  result.tracking_confidence = result.confidence = double(passing) / n;
  // Too few points to place a shape (a similarity needs 2; 3 for some redundancy): lost.
  if (passing < 3) {
    result.time_ms = ms_elapsed_since(start);
    return result;
  }
  const Similarity2d motion = fit_similarity(before, after, passed);
  // SDM restarts from its mean shape placed by the similarity that fits it to the tracked points,
  // not from the tracked points themselves: the cascade was trained on similarity-jittered mean
  // shapes, and refining its own output is not a fixed point (each refine moves a converged shape
  // by ~0.03 NME, so chaining refines drifted to 0.09-0.15 NME in 18 frames; the aligned restart
  // stays at the detection frames' error). Failed points are left out of the fit.
  const Landmarks& mean = landmarks_->model().mean_shape_ref;
  std::vector<cv::Point2f> mean_points(n);
  for (int i = 0; i < n; ++i) mean_points[i] = cv::Point2f(float(mean(i, 0)), float(mean(i, 1)));
  const Similarity2d placement = fit_similarity(mean_points, after, passed);
  Landmarks tracked(n, 2);
  for (int i = 0; i < n; ++i) {
    const cv::Point2f p = placement.apply(mean_points[i]);
    tracked(i, 0) = p.x, tracked(i, 1) = p.y;
  }
  result.landmarks = landmarks_->refine(grey, tracked);
  if (!result.landmarks.allFinite()) {
    result.landmarks.resize(0, 2);
    result.time_ms = ms_elapsed_since(start);
    return result;
  }
  result.stage = FaceTrackerStage::tracking;
  // The detector's box carried along by the frame-to-frame motion of the face.
  const cv::Point2f centre = motion.apply(cv::Point2f(previous_box_.x + 0.5f * previous_box_.width,
                                                      previous_box_.y + 0.5f * previous_box_.height));
  const double w = previous_box_.width * motion.scale(), h = previous_box_.height * motion.scale();
  result.box = cv::Rect(int(std::lround(centre.x - w / 2)), int(std::lround(centre.y - h / 2)),
                        int(std::lround(w)), int(std::lround(h)));
  result.time_ms = ms_elapsed_since(start);
  return result;
}

}  // namespace rigsense::face
