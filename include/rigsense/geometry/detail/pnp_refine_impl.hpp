#pragma once
// Levenberg-Marquardt pose refinement (declared in rigsense/geometry/pnp_refine.hpp).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace rigsense::geometry {
namespace detail {

template <typename Scalar>
Scalar robust_weight(Scalar residual_px, RobustLoss loss, Scalar scale) {
  switch (loss) {
    case RobustLoss::huber:
      return residual_px <= scale ? Scalar(1) : scale / residual_px;
    case RobustLoss::cauchy:
      return 1 / (1 + (residual_px / scale) * (residual_px / scale));
    default:
      return 1;
  }
}

template <typename Scalar>
Scalar robust_cost(Scalar residual_px, RobustLoss loss, Scalar scale) {
  const Scalar r2 = residual_px * residual_px;
  switch (loss) {
    case RobustLoss::huber:
      return residual_px <= scale ? r2 / 2 : scale * (residual_px - scale / 2);
    case RobustLoss::cauchy:
      return scale * scale / 2 * std::log1p(r2 / (scale * scale));
    default:
      return r2 / 2;
  }
}

/// The LM loop over a gathered set of pairs (contiguous, row-major); returns the final cost
/// (+inf when a used point is behind the camera) and the number of steps tried.
template <typename Scalar>
Scalar refine_gathered(const std::vector<Scalar>& points, const std::vector<Scalar>& pixels,
                       const Intrinsics<Scalar>& K, const PoseRefinementOptions& options,
                       Eigen::Matrix<Scalar, 3, 3>& R, Eigen::Matrix<Scalar, 3, 1>& t, int& steps) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
  using Matrix6 = Eigen::Matrix<Scalar, 6, 6>;
  const int n = int(points.size() / 3);
  const Scalar scale = Scalar(options.loss_scale_px);
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  const bool squared = options.loss == RobustLoss::squared;  // weight 1, no square roots

  auto cost_of = [&](const Matrix3& Rc, const Vector3& tc) {
    Scalar cost = 0;
    for (int i = 0; i < n; ++i) {
      const Vector3 p = Rc * Eigen::Map<const Vector3>(&points[3 * i]) + tc;
      if (!(p.z() > 0)) return inf;
      const Scalar x = p.x() / p.z(), y = p.y() / p.z();
      const Scalar du = K.fx * x + K.skew * y + K.cx - pixels[2 * i],
                   dv = K.fy * y + K.cy - pixels[2 * i + 1];
      const Scalar r2 = du * du + dv * dv;
      cost += squared ? r2 / 2 : robust_cost(std::sqrt(r2), options.loss, scale);
    }
    return cost;
  };

  Scalar cost = cost_of(R, t);
  steps = 0;
  if (!std::isfinite(cost)) return cost;
  Scalar lambda = Scalar(options.initial_damping);
  while (steps < options.max_iterations) {
    Matrix6 H = Matrix6::Zero();
    Vector6 g = Vector6::Zero();
    for (int i = 0; i < n; ++i) {
      const Vector3 p = R * Eigen::Map<const Vector3>(&points[3 * i]) + t;
      const Scalar inv_z = 1 / p.z(), x = p.x() * inv_z, y = p.y() * inv_z;
      const Scalar du = K.fx * x + K.skew * y + K.cx - pixels[2 * i],
                   dv = K.fy * y + K.cy - pixels[2 * i + 1];
      const Scalar w = squared ? Scalar(1) : robust_weight(std::sqrt(du * du + dv * dv), options.loss, scale);
      // d(u, v)/d p (2x3) times d p / d(omega, v) = [-[p]x, I] (3x6), multiplied out: with
      // (x, y) = (X/Z, Y/Z), d x = [-x y, 1 + x^2, -y, 1/Z, 0, -x/Z],
      // d y = [-(1 + y^2), x y, x, 0, 1/Z, -y/Z], u = fx x + s y + cx, v = fy y + cy.
      const Scalar xy = x * y;
      Eigen::Matrix<Scalar, 6, 1> jx, jy;
      jx << -xy, 1 + x * x, -y, inv_z, 0, -x * inv_z;
      jy << -(1 + y * y), xy, x, 0, inv_z, -y * inv_z;
      const Eigen::Matrix<Scalar, 6, 1> ju = K.fx * jx + K.skew * jy, jv = K.fy * jy;
      // The lower triangle only (21 of 36 entries); mirrored once after the loop.
      for (int r = 0; r < 6; ++r) {
        for (int c = 0; c <= r; ++c) H(r, c) += w * (ju(r) * ju(c) + jv(r) * jv(c));
      }
      g.noalias() += w * (du * ju + dv * jv);
    }
    H.template triangularView<Eigen::StrictlyUpper>() = H.transpose();
    bool accepted = false;
    while (steps < options.max_iterations && !accepted) {
      ++steps;
      Matrix6 damped = H;
      damped.diagonal() += lambda * (H.diagonal().array() + Scalar(1e-12)).matrix();
      const Vector6 step = damped.ldlt().solve(-g);
      if (!step.allFinite()) return cost;
      if (squared) {
        // The decrease the quadratic model predicts for this step (Madsen, Nielsen and Tingleff,
        // "Methods for non-linear least squares problems", 2004, §3.2): at the cost tolerance the
        // minimum is reached, and further steps would only be rejected while lambda grows.
        const Scalar predicted = -(g.dot(step) + step.dot(H * step) / 2);
        if (!(predicted > Scalar(options.cost_tolerance) * cost)) return cost;
      }
      const Vector3 omega = step.template head<3>();
      const Scalar angle = omega.norm();
      const Matrix3 dR =
          angle > 0 ? Matrix3(Eigen::AngleAxis<Scalar>(angle, omega / angle)) : Matrix3::Identity();
      const Matrix3 R_new = dR * R;
      const Vector3 t_new = dR * t + step.template tail<3>();
      const Scalar cost_new = cost_of(R_new, t_new);
      if (cost_new < cost) {
        const Scalar decrease = (cost - cost_new) / std::max(cost, std::numeric_limits<Scalar>::min());
        R = R_new;
        t = t_new;
        cost = cost_new;
        lambda = std::max(lambda / 10, Scalar(1e-12));
        accepted = true;
        if (step.norm() < Scalar(options.step_tolerance) || decrease < Scalar(options.cost_tolerance)) {
          return cost;
        }
      } else {
        lambda *= 10;
        if (lambda > Scalar(1e12) || step.norm() < Scalar(options.step_tolerance)) return cost;
      }
    }
  }
  return cost;
}

}  // namespace detail

template <typename Scalar>
PoseResult<Scalar> refine_pose(const Pose<Scalar>& initial, const PointsRef<Scalar>& points_world,
                               const PixelsRef<Scalar>& pixels, const Intrinsics<Scalar>& intrinsics,
                               const PoseRefinementOptions& options, const PnPMask& use) {
  options.check();
  check_pnp_input<Scalar>(points_world, pixels, intrinsics, 3);
  const Eigen::Index n = points_world.rows();
  require(use.size() == 0 || use.size() == n, "use", "must be empty or have one flag per pair (", n,
          "), got ", use.size());
  std::vector<Scalar> points, image;
  points.reserve(3 * n);
  image.reserve(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (use.size() != 0 && !use(i)) continue;
    for (int c = 0; c < 3; ++c) points.push_back(points_world(i, c));
    image.push_back(pixels(i, 0));
    image.push_back(pixels(i, 1));
  }
  PoseResult<Scalar> result;
  result.pose = initial;
  const int used = int(image.size() / 2);
  if (used < 3) {
    result.message = "refinement needs at least 3 pairs, got " + std::to_string(used);
    return result;
  }
  Eigen::Matrix<Scalar, 3, 3> R = initial.R();
  Eigen::Matrix<Scalar, 3, 1> t = initial.t();
  const Scalar cost = detail::refine_gathered(points, image, intrinsics, options, R, t, result.iterations);
  result.pose.cam_from_world = RigidTransform<Scalar>(detail::nearest_rotation<Scalar>(R), t);
  score_pose<Scalar>(result, points_world, pixels, intrinsics, Scalar(options.inlier_threshold_px), use);
  if (!std::isfinite(cost)) {
    result.message = "a used point lies on or behind the camera plane";
    return result;
  }
  result.success = true;
  return result;
}

}  // namespace rigsense::geometry
