#pragma once
// Mutual gaze (F1 checkMutualGaze, report 001 §3.1.2): the child looks at the robot when the
// angle between the gaze ray and the line from the eye to the robot's head is within a
// tolerance. Over frames a hysteresis keeps the state from flickering at the boundary: it turns
// on below enter_tolerance_deg, off only above exit_tolerance_deg, and a change needs
// frames_to_switch consecutive frames that agree.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/gaze_ray.hpp"

namespace rigsense::face {

/// Angle (radians) between the ray's direction and the direction from its origin to `target`;
/// NaN when the target sits at the origin.
inline double angle_to_target_rad(const Ray& ray, const Eigen::Vector3d& target_in_world) {
  require(target_in_world.allFinite(), "target", "must be finite");
  const Eigen::Vector3d to_target = target_in_world - ray.origin_in_world;
  if (to_target.norm() == 0 || ray.direction_in_world.norm() == 0) return std::nan("");
  const double c = to_target.normalized().dot(ray.direction_in_world.normalized());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

/// One frame, no memory: true when the angle to the robot's head is within `tolerance_deg`.
inline bool is_mutual_gaze(const Ray& gaze, const Eigen::Vector3d& robot_head_in_world,
                           double tolerance_deg = 10) {
  require(std::isfinite(tolerance_deg) && tolerance_deg > 0 && tolerance_deg < 180, "tolerance_deg",
          "must be in (0, 180), got ", tolerance_deg);
  const double angle = angle_to_target_rad(gaze, robot_head_in_world);
  return std::isfinite(angle) && angle <= tolerance_deg * M_PI / 180;
}

struct MutualGazeOptions {
  double enter_tolerance_deg = 10;  ///< turns on at or below this angle
  double exit_tolerance_deg = 14;   ///< turns off only above this angle (>= enter)
  int frames_to_switch = 2;         ///< consecutive agreeing frames before the state changes

  void check() const {
    require(std::isfinite(enter_tolerance_deg) && enter_tolerance_deg > 0 && enter_tolerance_deg < 180,
            "enter_tolerance_deg", "must be in (0, 180), got ", enter_tolerance_deg);
    require(std::isfinite(exit_tolerance_deg) && exit_tolerance_deg >= enter_tolerance_deg &&
                exit_tolerance_deg < 180,
            "exit_tolerance_deg", "must be in [enter_tolerance_deg, 180), got ", exit_tolerance_deg);
    require(frames_to_switch >= 1, "frames_to_switch", "must be >= 1, got ", frames_to_switch);
  }
};

/// F1 over a stream of frames (one per child and robot; not thread-safe).
class MutualGazeTracker {
 public:
  explicit MutualGazeTracker(const MutualGazeOptions& options = {}) : options_(options) { options_.check(); }

  /// Feeds one frame; a frame without a gaze (no face) counts as looking away. Returns the state.
  bool update(const std::optional<Ray>& gaze, const Eigen::Vector3d& robot_head_in_world) {
    double angle_deg = 180;
    if (gaze) {
      const double angle = angle_to_target_rad(*gaze, robot_head_in_world);
      if (std::isfinite(angle)) angle_deg = angle * 180 / M_PI;
    }
    last_angle_deg_ = angle_deg;
    const bool wants =
        state_ ? angle_deg <= options_.exit_tolerance_deg : angle_deg <= options_.enter_tolerance_deg;
    if (wants == state_) {
      pending_ = 0;
    } else if (++pending_ >= options_.frames_to_switch) {
      state_ = wants;
      pending_ = 0;
    }
    return state_;
  }

  bool state() const { return state_; }
  double last_angle_deg() const { return last_angle_deg_; }
  void reset() { state_ = false, pending_ = 0; }

 private:
  MutualGazeOptions options_;
  bool state_ = false;
  int pending_ = 0;
  double last_angle_deg_ = 180;
};

}  // namespace rigsense::face
