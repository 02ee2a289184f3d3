#pragma once
// Least-squares calibration of γ and ε of eq 3-4 from fixations on known targets: for each
// fixation the normalised pupil displacement (u, v) and the true eye angles (θ, φ) relative to
// the head. Eq 3-4 is linear in the tangents, tan θ = γ u (+ b_θ), tan φ = ε v (+ b_φ), so each
// gain (and bias, when fitted) is an ordinary least-squares line through the fixations.
//
// With fit_gains = false only the biases are fitted, at given gains: the offset ("drift")
// correction of eye trackers. It is what the fixations support when the eyes barely turn in the
// head (the child turns the head to each target): then the gains are not constrained, and the
// truth in the estimated head frame is dominated by the head pose's own error, so a fitted gain
// comes out meaningless or <= 0. What the fixations do constrain then is the fixed offset between
// the estimated and the true head frame (a generic face model on one person's face, the
// straight-ahead pupil off the corners' midpoint), and the biases absorb it.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>
#include <string>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/gaze_angles.hpp"

namespace rigsense::face {

struct GazeCalibrationOptions {
  bool fit_gains = true;            ///< fit γ, ε; false: keep fixed_gains' (needs fit_biases)
  bool fit_biases = false;          ///< also fit b_θ, b_φ (needs fixations on both sides of straight ahead)
  GazeAngleParameters fixed_gains;  ///< γ, ε used when fit_gains is false (its biases are ignored)
  double max_abs_angle_deg = 60;    ///< fixations beyond this (tangent blows up) are rejected as input errors
  void check() const {
    require(std::isfinite(max_abs_angle_deg) && max_abs_angle_deg > 0 && max_abs_angle_deg < 89,
            "max_abs_angle_deg", "must be in (0, 89), got ", max_abs_angle_deg);
    require(fit_gains || fit_biases, "fit_gains", "nothing to fit: fit_gains and fit_biases are both false");
    fixed_gains.check();
  }
};

struct GazeCalibrationResult {
  bool success = false;  ///< false when the fixations do not constrain a gain (all at u = 0, say)
  std::string message;   ///< why it failed ("" on success)
  GazeAngleParameters parameters;
  double rms_theta_rad = 0, rms_phi_rad = 0;  ///< residuals of the fit, in angle
  int n_fixations = 0;
};

inline GazeCalibrationResult calibrate_gaze(const std::vector<Eigen::Vector2d>& displacements,
                                            const std::vector<EyeAngles>& true_angles,
                                            const GazeCalibrationOptions& options = {}) {
  options.check();
  require(displacements.size() == true_angles.size(), "true_angles", "must have one entry per displacement (",
          displacements.size(), "), got ", true_angles.size());
  const double limit = options.max_abs_angle_deg * M_PI / 180;
  for (size_t i = 0; i < displacements.size(); ++i) {
    require(displacements[i].allFinite(), "displacements", "must be finite (entry ", i, ")");
    require(std::isfinite(true_angles[i].theta_rad) && std::isfinite(true_angles[i].phi_rad) &&
                std::abs(true_angles[i].theta_rad) <= limit && std::abs(true_angles[i].phi_rad) <= limit,
            "true_angles", "must be finite and within +-", options.max_abs_angle_deg, " deg (entry ", i, ")");
  }
  GazeCalibrationResult result;
  result.n_fixations = int(displacements.size());
  const int n = result.n_fixations;
  const int unknowns = int(options.fit_gains) + int(options.fit_biases);
  if (n < unknowns) {
    result.message = "needs at least " + std::to_string(unknowns) + " fixations, got " + std::to_string(n);
    return result;
  }
  // One axis: solve tan(angle) = gain * x (+ bias) in least squares (or, at a fixed gain, the
  // bias alone: the mean residual); false with a message if the fixations do not constrain it.
  auto fit_axis = [&](int axis, double& gain, double& bias) {
    Eigen::MatrixXd A(n, unknowns);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      int column = 0;
      b(i) = std::tan(axis == 0 ? true_angles[i].theta_rad : true_angles[i].phi_rad);
      if (options.fit_gains)
        A(i, column++) = displacements[i][axis];
      else
        b(i) -= gain * displacements[i][axis];
      if (options.fit_biases) A(i, column) = 1;
    }
    const char* axis_name = axis == 0 ? "gamma (along the corner line)" : "epsilon (across the corner line)";
    const Eigen::MatrixXd normal = A.transpose() * A;
    if (std::abs(normal.determinant()) < 1e-12 * std::max(1.0, normal.norm())) {
      result.message =
          std::string(axis_name) + ": the fixations do not constrain it (no spread of the pupil)";
      return false;
    }
    const Eigen::VectorXd x = normal.ldlt().solve(A.transpose() * b);
    if (options.fit_gains) gain = x(0);
    bias = options.fit_biases ? x(unknowns - 1) : 0;
    if (!(std::isfinite(gain) && gain > 0)) {
      result.message = std::string(axis_name) + ": the least-squares gain is " + std::to_string(gain) +
                       " (<= 0): the pupil does not move with the true angle in these fixations; with the" +
                       " eyes barely turning in the head, fit the biases alone (fit_gains = false)";
      return false;
    }
    return std::isfinite(bias);
  };
  GazeAngleParameters p;
  p.gamma = options.fixed_gains.gamma;
  p.epsilon = options.fixed_gains.epsilon;
  if (!fit_axis(0, p.gamma, p.theta_bias) || !fit_axis(1, p.epsilon, p.phi_bias)) return result;
  double sum_theta = 0, sum_phi = 0;
  for (int i = 0; i < n; ++i) {
    const EyeAngles fitted = eye_angles_from_displacement(displacements[i], p);
    sum_theta += std::pow(fitted.theta_rad - true_angles[i].theta_rad, 2);
    sum_phi += std::pow(fitted.phi_rad - true_angles[i].phi_rad, 2);
  }
  result.success = true;
  result.parameters = p;
  result.rms_theta_rad = std::sqrt(sum_theta / n);
  result.rms_phi_rad = std::sqrt(sum_phi / n);
  return result;
}

}  // namespace rigsense::face
