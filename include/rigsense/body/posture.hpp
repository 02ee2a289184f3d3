#pragma once
// Sitting / standing (thesis §6.7: "based on the height of the head joint", with a hard-coded
// threshold; here a score with hysteresis). Each frame gets a standing score, the mean of the cues
// it has (each (value - mid) / scale, > 0 means standing):
//  - head height above the floor divided by the body's stature (the sum of the bone lengths
//    head - shoulder centre - spine - hip centre plus the mean leg hip - knee - ankle), when the legs
//    are tracked; the absolute head height in metres when they are not (upper-body sets);
//  - the knee angle (hip - knee - ankle) and the hip angle (shoulder centre - hip - knee), averaged
//    over both sides, when the legs are tracked.
// The posture changes to sitting when the score falls below `sitting_below` and to standing when it
// rises above `standing_above`; in between it keeps the previous posture (unknown at the start).
// The floor is a plane: given (from the rig, or floor_y), fitted to the foot joints of a sequence
// (fit_floor), or, in a live stream without either, the lower foot of each frame.
#include <Eigen/Dense>
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/body/features.hpp"

namespace rigsense::body {

enum class Posture : int { unknown = 0, sitting = 1, standing = 2 };

inline const char* posture_name(Posture p) {
  switch (p) {
    case Posture::sitting:
      return "sitting";
    case Posture::standing:
      return "standing";
    default:
      return "unknown";
  }
}

/// height(p) = normal · p - offset_m, with a unit normal pointing up.
struct FloorPlane {
  Eigen::Vector3d normal = default_up();
  double offset_m = 0;
  double height_of(const Eigen::Vector3d& p) const { return normal.dot(p) - offset_m; }
  /// The horizontal floor y = floor_y of a y-up frame.
  static FloorPlane at_height(double floor_m, const Eigen::Vector3d& up = default_up()) {
    require(std::isfinite(floor_m), "floor_y", "must be finite, got ", floor_m);
    require(up.allFinite() && up.norm() > 1e-9, "up", "must be a finite non-zero vector");
    return FloorPlane{up.normalized(), floor_m * up.normalized().dot(up.normalized())};
  }
};

struct FloorFitOptions {
  Eigen::Vector3d up = default_up();
  double inlier_m = 0.05;  ///< foot joints this close to the plane refine it
  double ridge_m2 = 0.01;  ///< pulls the tilt toward horizontal when the feet lie along a line
  int iterations = 5;
  int min_points = 10;
  void check() const {
    require(up.allFinite() && up.norm() > 1e-9, "up", "must be a finite non-zero vector");
    require(inlier_m > 0, "inlier_m", "must be > 0, got ", inlier_m);
    require(ridge_m2 >= 0, "ridge_m2", "must be >= 0, got ", ridge_m2);
    require(iterations >= 1 && min_points >= 3, "iterations", "need iterations >= 1 and min_points >= 3");
  }
};

struct FloorFit {
  bool success = false;
  FloorPlane plane;
  int points = 0;   ///< foot joints used
  int inliers = 0;  ///< within inlier_m of the final plane
  double rms_m = 0;
};

/// Fits the floor to the feet (ankles where the set has no feet): h = a u + b v + c in a basis
/// whose third axis is `up`, by ridge-regularised least squares refit on the inliers.
inline FloorFit fit_floor(const std::vector<Skeleton>& frames, const FloorFitOptions& options = {}) {
  options.check();
  const Eigen::Vector3d up = options.up.normalized();
  const Eigen::Vector3d e1 =
      (std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(up).normalized();
  const Eigen::Vector3d e2 = up.cross(e1);
  std::vector<Eigen::Vector3d> uvh;
  for (const Skeleton& s : frames) {
    for (Joint joint : {Joint::foot_left, Joint::foot_right, Joint::ankle_left, Joint::ankle_right}) {
      const bool is_ankle = joint == Joint::ankle_left || joint == Joint::ankle_right;
      if (is_ankle && joint_index(s.joint_set, Joint::foot_left) >= 0) continue;
      if (s.usable(joint)) {
        const Eigen::Vector3d p = s.position(joint);
        uvh.emplace_back(e1.dot(p), e2.dot(p), up.dot(p));
      }
    }
  }
  FloorFit fit;
  fit.points = int(uvh.size());
  if (fit.points < options.min_points) return fit;
  Eigen::Vector3d coefficients(0, 0, 0);  // a, b, c
  std::vector<std::uint8_t> use(uvh.size(), 1);
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    int used = 0;
    for (std::size_t i = 0; i < uvh.size(); ++i) {
      if (!use[i]) continue;
      const Eigen::Vector3d row(uvh[i].x(), uvh[i].y(), 1.0);
      normal += row * row.transpose();
      rhs += row * uvh[i].z();
      ++used;
    }
    if (used < options.min_points) break;
    normal(0, 0) += options.ridge_m2 * used;
    normal(1, 1) += options.ridge_m2 * used;
    coefficients = normal.ldlt().solve(rhs);
    for (std::size_t i = 0; i < uvh.size(); ++i) {
      const double residual =
          uvh[i].z() - (coefficients.x() * uvh[i].x() + coefficients.y() * uvh[i].y() + coefficients.z());
      use[i] = std::abs(residual) < options.inlier_m ? 1 : 0;
    }
  }
  // h = a u + b v + c  <=>  (up - a e1 - b e2) · p = c, normalised.
  const Eigen::Vector3d normal = up - coefficients.x() * e1 - coefficients.y() * e2;
  const double norm = normal.norm();
  fit.plane = FloorPlane{normal / norm, coefficients.z() / norm};
  double squares = 0;
  for (std::size_t i = 0; i < uvh.size(); ++i) {
    if (!use[i]) continue;
    const double r =
        uvh[i].z() - (coefficients.x() * uvh[i].x() + coefficients.y() * uvh[i].y() + coefficients.z());
    squares += r * r;
    ++fit.inliers;
  }
  fit.rms_m = fit.inliers > 0 ? std::sqrt(squares / fit.inliers) : 0;
  fit.success = fit.inliers >= options.min_points;
  return fit;
}

struct PostureOptions {
  double sitting_below = -0.5;                            ///< score under which the posture becomes sitting
  double standing_above = 0.5;                            ///< score over which it becomes standing
  double head_ratio_mid = 0.95, head_ratio_scale = 0.05;  ///< head height / stature
  double knee_mid_deg = 145, knee_scale_deg = 15;         ///< hip - knee - ankle
  double hip_mid_deg = 148, hip_scale_deg = 10;           ///< shoulder centre - hip - knee
  double head_height_mid_m = 1.40, head_height_scale_m = 0.05;  ///< without legs
  Eigen::Vector3d up = default_up();
  std::optional<FloorPlane> floor;  ///< none: fitted (sequence) or the lower foot (stream)

  void check() const {
    require(std::isfinite(sitting_below) && std::isfinite(standing_above) && sitting_below <= standing_above,
            "sitting_below", "must be finite and <= standing_above, got ", sitting_below, " > ",
            standing_above);
    for (double scale : {head_ratio_scale, knee_scale_deg, hip_scale_deg, head_height_scale_m}) {
      require(std::isfinite(scale) && scale > 0, "scale", "every *_scale must be > 0, got ", scale);
    }
    require(up.allFinite() && up.norm() > 1e-9, "up", "must be a finite non-zero vector");
  }
};

namespace detail {
inline std::optional<double> length(const Skeleton& s, Joint a, Joint b) {
  if (!s.usable(a) || !s.usable(b)) return std::nullopt;
  return (s.position(a) - s.position(b)).norm();
}
}  // namespace detail

/// Stature from bone lengths (posture-invariant), or nullopt without the spine and a leg.
inline std::optional<double> stature_m(const Skeleton& s) {
  using J = Joint;
  const auto head = detail::length(s, J::head, J::spine_shoulder);
  const auto upper = detail::length(s, J::spine_shoulder, J::spine_mid);
  const auto lower = detail::length(s, J::spine_mid, J::spine_base);
  if (!head || !upper || !lower) return std::nullopt;
  double legs = 0;
  int n = 0;
  for (bool left : {true, false}) {
    const auto thigh =
        detail::length(s, left ? J::hip_left : J::hip_right, left ? J::knee_left : J::knee_right);
    const auto shin =
        detail::length(s, left ? J::knee_left : J::knee_right, left ? J::ankle_left : J::ankle_right);
    if (thigh && shin) legs += *thigh + *shin, ++n;
  }
  if (n == 0) return std::nullopt;
  return *head + *upper + *lower + legs / n;
}

/// Scores one frame (> 0 standing). `floor` may be null: then the lower foot is the floor.
/// `stature` is the body's stature estimate (nullopt: absolute head height is used).
inline std::optional<double> posture_score(const Skeleton& s, const PostureOptions& o,
                                           const FloorPlane* floor, std::optional<double> stature) {
  constexpr double kDeg = 180.0 / M_PI;
  using J = Joint;
  double sum = 0;
  int cues = 0;
  // The head cue.
  if (s.usable(J::head)) {
    std::optional<double> height;
    if (floor) {
      height = floor->height_of(s.position(J::head));
    } else {
      const Eigen::Vector3d up = o.up.normalized();
      std::optional<double> lowest;
      for (J foot : {J::foot_left, J::foot_right, J::ankle_left, J::ankle_right}) {
        if (s.usable(foot)) lowest = std::min(lowest.value_or(1e300), up.dot(s.position(foot)));
      }
      if (lowest) height = up.dot(s.position(J::head)) - *lowest;
    }
    if (height) {
      sum += stature && *stature > 0 ? (*height / *stature - o.head_ratio_mid) / o.head_ratio_scale
                                     : (*height - o.head_height_mid_m) / o.head_height_scale_m;
      ++cues;
    }
  }
  // The leg cues, averaged over the sides that have them.
  double knee = 0, hip = 0;
  int knees = 0, hips = 0;
  for (bool left : {true, false}) {
    const J h = left ? J::hip_left : J::hip_right, k = left ? J::knee_left : J::knee_right;
    const J a = left ? J::ankle_left : J::ankle_right;
    if (const auto angle = joint_angle(s, h, k, a)) knee += *angle * kDeg, ++knees;
    if (const auto angle = joint_angle(s, J::spine_shoulder, h, k)) hip += *angle * kDeg, ++hips;
  }
  if (knees > 0) sum += (knee / knees - o.knee_mid_deg) / o.knee_scale_deg, ++cues;
  if (hips > 0) sum += (hip / hips - o.hip_mid_deg) / o.hip_scale_deg, ++cues;
  if (cues == 0) return std::nullopt;
  return sum / cues;
}

/// Streaming classifier for one body (the stature is the running mean of the frames' estimates).
class PostureClassifier {
 public:
  explicit PostureClassifier(const PostureOptions& options = {}) : options_((options.check(), options)) {}

  /// Feeds the next skeleton; returns the posture after it. A frame whose timestamp goes backwards
  /// is skipped (counted) and returns the current posture; a frame without cues returns unknown
  /// but leaves the hysteresis state as it was.
  Posture push(const Skeleton& s) {
    if (!std::isfinite(s.timestamp_s) || s.timestamp_s < last_time_s_) {
      ++out_of_order_frames_;
      return state_;
    }
    last_time_s_ = s.timestamp_s;
    if (const auto stature = stature_m(s)) stature_sum_ += *stature, ++stature_frames_;
    const std::optional<double> stature =
        stature_frames_ > 0 ? std::optional<double>(stature_sum_ / stature_frames_) : std::nullopt;
    const auto score = posture_score(s, options_, options_.floor ? &*options_.floor : nullptr,
                                     has_legs(s.joint_set) ? stature : std::nullopt);
    last_score_ = score;
    if (!score) return Posture::unknown;
    if (*score < options_.sitting_below) state_ = Posture::sitting;
    if (*score > options_.standing_above) state_ = Posture::standing;
    return state_;
  }
  Posture posture() const { return state_; }
  std::optional<double> last_score() const { return last_score_; }
  int out_of_order_frames() const { return out_of_order_frames_; }

 private:
  PostureOptions options_;
  Posture state_ = Posture::unknown;
  std::optional<double> last_score_;
  double stature_sum_ = 0;
  int stature_frames_ = 0;
  double last_time_s_ = -std::numeric_limits<double>::infinity();
  int out_of_order_frames_ = 0;
};

struct PostureResult {
  std::vector<Posture> postures;
  std::vector<double> scores;       ///< NaN where the frame had no cue
  std::optional<FloorPlane> floor;  ///< the floor used (given or fitted)
  std::optional<double> stature_m;  ///< median stature over the sequence
  int frames_without_cues = 0;
  int out_of_order_frames = 0;
};

/// Classifies a whole sequence: fits the floor when none is given (falls back to the lower foot
/// when the fit fails), uses the median stature of the sequence, then the hysteresis in time order.
inline PostureResult classify_postures(const std::vector<Skeleton>& frames,
                                       const PostureOptions& options = {}) {
  options.check();
  PostureResult result;
  result.floor = options.floor;
  if (!result.floor) {
    FloorFitOptions fit_options;
    fit_options.up = options.up;
    const FloorFit fit = fit_floor(frames, fit_options);
    if (fit.success) result.floor = fit.plane;
  }
  std::vector<double> statures;
  for (const Skeleton& s : frames) {
    if (const auto stature = stature_m(s)) statures.push_back(*stature);
  }
  if (!statures.empty()) {
    std::nth_element(statures.begin(), statures.begin() + long(statures.size() / 2), statures.end());
    result.stature_m = statures[statures.size() / 2];
  }
  Posture state = Posture::unknown;
  double last_time = -std::numeric_limits<double>::infinity();
  for (const Skeleton& s : frames) {
    if (!std::isfinite(s.timestamp_s) || s.timestamp_s < last_time) {
      ++result.out_of_order_frames;
      result.postures.push_back(Posture::unknown);
      result.scores.push_back(std::nan(""));
      continue;
    }
    last_time = s.timestamp_s;
    const auto score = posture_score(s, options, result.floor ? &*result.floor : nullptr,
                                     has_legs(s.joint_set) ? result.stature_m : std::nullopt);
    result.scores.push_back(score.value_or(std::nan("")));
    if (!score) {
      ++result.frames_without_cues;
      result.postures.push_back(Posture::unknown);
      continue;
    }
    if (*score < options.sitting_below) state = Posture::sitting;
    if (*score > options.standing_above) state = Posture::standing;
    result.postures.push_back(state);
  }
  return result;
}

}  // namespace rigsense::body
