#pragma once
// Least-squares calibration of γ and ε of eq 3-4 from fixations on known targets: for each
// fixation the normalised pupil displacement (u, v) and the true eye angles (θ, φ) relative to
// the head. Eq 3-4 is linear in the tangents, tan θ = γ u (+ b_θ), tan φ = ε v (+ b_φ), so each
// gain (and bias, when fitted) is an ordinary least-squares line through the fixations.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/gaze_angles.hpp"

namespace rigsense::face {

struct GazeCalibrationOptions {
  bool fit_biases = false;        ///< also fit b_θ, b_φ (needs fixations on both sides of straight ahead)
  double max_abs_angle_deg = 60;  ///< fixations beyond this (tangent blows up) are rejected as input errors
  void check() const {
    require(std::isfinite(max_abs_angle_deg) && max_abs_angle_deg > 0 && max_abs_angle_deg < 89,
            "max_abs_angle_deg", "must be in (0, 89), got ", max_abs_angle_deg);
  }
};

struct GazeCalibrationResult {
  bool success = false;  ///< false when the fixations do not constrain a gain (all at u = 0, say)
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
  const int unknowns = options.fit_biases ? 2 : 1;
  if (n < unknowns) return result;
  // One axis: solve tan(angle) = gain * x (+ bias) in least squares; false if degenerate.
  auto fit_axis = [&](int axis, double& gain, double& bias) {
    Eigen::MatrixXd A(n, unknowns);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      A(i, 0) = displacements[i][axis];
      if (options.fit_biases) A(i, 1) = 1;
      b(i) = std::tan(axis == 0 ? true_angles[i].theta_rad : true_angles[i].phi_rad);
    }
    const Eigen::MatrixXd normal = A.transpose() * A;
    if (std::abs(normal.determinant()) < 1e-12 * std::max(1.0, normal.norm())) return false;
    const Eigen::VectorXd x = normal.ldlt().solve(A.transpose() * b);
    gain = x(0);
    bias = options.fit_biases ? x(1) : 0;
    return std::isfinite(gain) && gain > 0;
  };
  GazeAngleParameters p;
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
