#pragma once
// Levenberg-Marquardt pose refinement (declared in rigsense/geometry/pnp_refine.hpp).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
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

  // One pass over the pairs at (Rc, tc): the cost and, with kSystem, the normal equations
  // H = J^T W J and g = J^T W r there; +inf when a pair is not in front of the camera. A trial
  // step's cost and the system for the step after it come from the same pass, so an accepted
  // step costs one pass, not two. The pass writes sqrt(W) J (pair i's u and v in rows 2i and
  // 2i + 1) and sqrt(W) r a block of kBlock pairs at a time, and adds the block's normal
  // equations as 21 + 6 dot products of its columns, which vectorise (summed pair by pair they
  // do not); a block stays in L1 cache whatever n.
  constexpr int kBlock = 64;
  Eigen::Matrix<Scalar, 2 * kBlock, 6> J_block;
  Eigen::Matrix<Scalar, 2 * kBlock, 1> r_block;
  auto linearise = [&](auto system, const Matrix3& Rc, const Vector3& tc, Matrix6& H, Vector6& g) {
    constexpr bool kSystem = decltype(system)::value;
    if constexpr (kSystem) H.setZero(), g.setZero();
    Scalar cost = 0;
    for (int begin = 0; begin < n; begin += kBlock) {
      const int size = std::min(kBlock, n - begin);
      for (int k = 0; k < size; ++k) {
        const int i = begin + k;
        const Vector3 p = Rc * Eigen::Map<const Vector3>(&points[3 * i]) + tc;
        if (!(p.z() > 0)) return inf;
        const Scalar inv_z = 1 / p.z(), x = p.x() * inv_z, y = p.y() * inv_z;
        const Scalar du = K.fx * x + K.skew * y + K.cx - pixels[2 * i],
                     dv = K.fy * y + K.cy - pixels[2 * i + 1];
        const Scalar r2 = du * du + dv * dv;
        Scalar sw = 1;  // the square root of the pair's weight
        if (squared) {
          cost += r2 / 2;
        } else {
          const Scalar r = std::sqrt(r2);
          cost += robust_cost(r, options.loss, scale);
          if constexpr (kSystem) sw = std::sqrt(robust_weight(r, options.loss, scale));
        }
        if constexpr (kSystem) {
          // d(u, v)/d p (2x3) times d p / d(omega, v) = [-[p]x, I] (3x6), multiplied out: with
          // (x, y) = (X/Z, Y/Z), d x = [-x y, 1 + x^2, -y, 1/Z, 0, -x/Z],
          // d y = [-(1 + y^2), x y, x, 0, 1/Z, -y/Z], u = fx x + s y + cx, v = fy y + cy.
          const Scalar xy = x * y;
          Vector6 jx, jy;
          jx << -xy, 1 + x * x, -y, inv_z, 0, -x * inv_z;
          jy << -(1 + y * y), xy, x, 0, inv_z, -y * inv_z;
          J_block.row(2 * k) = (sw * K.fx) * jx + (sw * K.skew) * jy;
          J_block.row(2 * k + 1) = (sw * K.fy) * jy;
          r_block(2 * k) = sw * du;
          r_block(2 * k + 1) = sw * dv;
        }
      }
      if constexpr (kSystem) {
        const auto J = J_block.topRows(2 * size);
        // The lower triangle only (21 of 36 entries); mirrored once after the last block.
        for (int r = 0; r < 6; ++r) {
          for (int c = 0; c <= r; ++c) H(r, c) += J.col(r).dot(J.col(c));
        }
        g.noalias() += J.transpose() * r_block.head(2 * size);
      }
    }
    if constexpr (kSystem) H.template triangularView<Eigen::StrictlyUpper>() = H.transpose();
    return cost;
  };
  const std::true_type with_system;
  const std::false_type cost_only;

  Matrix6 H, H_trial;
  Vector6 g, g_trial;
  steps = 0;
  Scalar cost =
      options.max_iterations > 0 ? linearise(with_system, R, t, H, g) : linearise(cost_only, R, t, H, g);
  if (!std::isfinite(cost)) return cost;
  Scalar lambda = Scalar(options.initial_damping);
  while (steps < options.max_iterations) {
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
    // The last step allowed needs no system at its trial point.
    const Scalar cost_new = steps < options.max_iterations
                                ? linearise(with_system, R_new, t_new, H_trial, g_trial)
                                : linearise(cost_only, R_new, t_new, H_trial, g_trial);
    if (cost_new < cost) {
      const Scalar decrease = (cost - cost_new) / std::max(cost, std::numeric_limits<Scalar>::min());
      R = R_new;
      t = t_new;
      cost = cost_new;
      lambda = std::max(lambda / 10, Scalar(1e-12));
      if (step.norm() < Scalar(options.step_tolerance) || decrease < Scalar(options.cost_tolerance)) {
        return cost;
      }
      H = H_trial;
      g = g_trial;
    } else {
      lambda *= 10;
      if (lambda > Scalar(1e12) || step.norm() < Scalar(options.step_tolerance)) return cost;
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
