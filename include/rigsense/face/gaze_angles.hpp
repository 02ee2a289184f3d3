#pragma once
// Gaze angles from the pupil and the eye corners (report 001 §3.1.1, eq 3-4):
//   θ = atan(γ |p - c| cos α / L),   φ = atan(ε |p - c| cos β / H)
// c the midpoint of the two eye corners, p the pupil centre, α the angle between the corner line
// and the line c-p, β its complement, L the corner distance, H the eye's height (the report does
// not define H; it is L unless an eye height is given). γ and ε are calibrated
// (gaze_calibration.hpp). |p - c| cos α and |p - c| cos β are the signed components of p - c
// along and across the corner line, so the angles carry the side the eye turns to:
//   θ > 0: the pupil moved towards the image's +x along the corner line,
//   φ > 0: the pupil moved towards the image's +y (down) across it.
// The optional biases b_θ, b_φ (inside the atan, 0 in eq 3-4) absorb a fixed offset between the
// corners' midpoint and the straight-ahead pupil (it sits 0.09 L above the midpoint on FG-NET).
// Then the gaze is the head's rotation composed with the eye's (gaze direction in the head frame:
// z out of the face, y towards the chin, x = y × z, i.e. towards the subject's right).
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cmath>

#include "rigsense/core/errors.hpp"

namespace rigsense::face {

/// Horizontal θ and vertical φ of one eye relative to the head, radians (signs as above).
struct EyeAngles {
  double theta_rad = 0;
  double phi_rad = 0;
};

/// The calibrated parameters of eq 3-4.
struct GazeAngleParameters {
  double gamma = 2.0;                   ///< γ: horizontal gain (about L / eyeball radius; calibrate)
  double epsilon = 2.0;                 ///< ε: vertical gain
  double theta_bias = 0, phi_bias = 0;  ///< added to the tangent before the atan (0: eq 3-4 exactly)

  void check() const {
    for (auto [value, name] : {std::pair{gamma, "gamma"}, std::pair{epsilon, "epsilon"},
                               std::pair{theta_bias, "theta_bias"}, std::pair{phi_bias, "phi_bias"}}) {
      require(std::isfinite(value), name, "must be finite, got ", value);
    }
    require(gamma > 0 && epsilon > 0, "gamma", "gamma and epsilon must be positive, got ", gamma, ", ",
            epsilon);
  }
};

/// The pupil's displacement from the corners' midpoint, along the corner line / L and across it
/// / H (H = L when `eye_height_px` is 0): the arguments of eq 3-4 before γ, ε.
inline Eigen::Vector2d normalised_pupil_displacement(const cv::Point2d& pupil_px,
                                                     const cv::Point2d& corner_a_px,
                                                     const cv::Point2d& corner_b_px,
                                                     double eye_height_px = 0) {
  for (const auto& [p, name] : {std::pair{pupil_px, "pupil_xy"}, std::pair{corner_a_px, "corner_a_xy"},
                                std::pair{corner_b_px, "corner_b_xy"}}) {
    require(std::isfinite(p.x) && std::isfinite(p.y), name, "must be finite");
  }
  require(std::isfinite(eye_height_px) && eye_height_px >= 0, "eye_height_px", "must be >= 0, got ",
          eye_height_px);
  Eigen::Vector2d along(corner_b_px.x - corner_a_px.x, corner_b_px.y - corner_a_px.y);
  const double corner_distance = along.norm();
  require(corner_distance > 1e-6, "corner_b_xy", "must differ from corner_a_xy");
  along /= corner_distance;
  if (along.x() < 0) along = -along;                    // along the image's +x, whichever corner is which
  const Eigen::Vector2d across(-along.y(), along.x());  // the image's +y (down) for a level line
  const Eigen::Vector2d offset(pupil_px.x - 0.5 * (corner_a_px.x + corner_b_px.x),
                               pupil_px.y - 0.5 * (corner_a_px.y + corner_b_px.y));
  const double height = eye_height_px > 0 ? eye_height_px : corner_distance;
  return {offset.dot(along) / corner_distance, offset.dot(across) / height};
}

/// Eq 3-4 on a normalised displacement.
inline EyeAngles eye_angles_from_displacement(const Eigen::Vector2d& displacement,
                                              const GazeAngleParameters& parameters = {}) {
  parameters.check();
  return {std::atan(parameters.gamma * displacement.x() + parameters.theta_bias),
          std::atan(parameters.epsilon * displacement.y() + parameters.phi_bias)};
}

/// Eq 3-4 from the pupil and the two corners of one eye (pixels).
inline EyeAngles gaze_angles(const cv::Point2d& pupil_px, const cv::Point2d& corner_a_px,
                             const cv::Point2d& corner_b_px, const GazeAngleParameters& parameters = {},
                             double eye_height_px = 0) {
  return eye_angles_from_displacement(
      normalised_pupil_displacement(pupil_px, corner_a_px, corner_b_px, eye_height_px), parameters);
}

/// The unit gaze direction in the head frame (z out of the face, y to the chin, x = y × z):
/// θ > 0 turns it to the image's +x of a face seen from the front, which is the head's -x.
inline Eigen::Vector3d gaze_direction_in_head(const EyeAngles& angles) {
  return {-std::sin(angles.theta_rad) * std::cos(angles.phi_rad), std::sin(angles.phi_rad),
          std::cos(angles.theta_rad) * std::cos(angles.phi_rad)};
}

/// The eye angles that point along `direction_in_head` (the inverse of gaze_direction_in_head):
/// what a fixation target gives as the truth for calibration.
inline EyeAngles eye_angles_from_direction_in_head(const Eigen::Vector3d& direction_in_head) {
  require(direction_in_head.allFinite() && direction_in_head.norm() > 0, "direction_in_head",
          "must be a finite non-zero vector");
  const Eigen::Vector3d d = direction_in_head.normalized();
  return {std::atan2(-d.x(), d.z()), std::asin(std::clamp(d.y(), -1.0, 1.0))};
}

/// The gaze in the world: the head's rotation composed with the eye's (report 001: "the gaze
/// direction is finally determined by adding the angles to the head pose").
inline Eigen::Vector3d gaze_direction_in_world(const Eigen::Matrix3d& world_from_head_rotation,
                                               const EyeAngles& angles) {
  require(world_from_head_rotation.allFinite(), "world_from_head", "must be finite");
  return (world_from_head_rotation * gaze_direction_in_head(angles)).normalized();
}

}  // namespace rigsense::face
