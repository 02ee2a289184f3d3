#pragma once
// POSIT definitions (declared in rigsense/geometry/posit.hpp).
#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "rigsense/geometry/detail/procrustes.hpp"

namespace rigsense::geometry {

template <typename Scalar>
PoseResult<Scalar> posit(const PointsRef<Scalar>& points_model, const PixelsRef<Scalar>& pixels,
                         const Intrinsics<Scalar>& intrinsics, const PositOptions& options) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  options.check();
  check_pnp_input<Scalar>(points_model, pixels, intrinsics, 4, "points_model");
  const Eigen::Index n = points_model.rows();
  require(options.reference_index < n, "reference_index", "must be below the number of points ", n, ", got ",
          options.reference_index);
  PoseResult<Scalar> result;

  // Others: every point but the reference, as rows M_i - M_0, with their normalised pixels.
  const Eigen::Index ref = options.reference_index;
  const Vector3 M0 = points_model.row(ref).transpose();
  const auto xy0 = normalised_from_pixel(intrinsics, pixels(ref, 0), pixels(ref, 1));
  Eigen::Matrix<Scalar, Eigen::Dynamic, 3> A(n - 1, 3);
  VectorX x(n - 1), y(n - 1);
  for (Eigen::Index i = 0, row = 0; i < n; ++i) {
    if (i == ref) continue;
    A.row(row) = points_model.row(i) - M0.transpose();
    const auto xy = normalised_from_pixel(intrinsics, pixels(i, 0), pixels(i, 1));
    x(row) = xy.x();
    y(row) = xy.y();
    ++row;
  }
  const Matrix3 AtA = A.transpose() * A;
  const Eigen::SelfAdjointEigenSolver<Matrix3> spread(AtA);
  const Scalar floor =
      std::max(Scalar(options.coplanar_eigenvalue_ratio), 100 * std::numeric_limits<Scalar>::epsilon());
  if (!(spread.eigenvalues()(2) > 0) || spread.eigenvalues()(0) <= floor * spread.eigenvalues()(2)) {
    result.message = "the model points are coplanar (or coincide); POSIT needs a non-coplanar model";
    return result;
  }
  const Eigen::Matrix<Scalar, 3, Eigen::Dynamic> B = AtA.ldlt().solve(A.transpose());  // object matrix

  VectorX eps = VectorX::Zero(n - 1);
  Vector3 i_row = Vector3::Zero(), j_row = Vector3::Zero(), k_row = Vector3::Zero();
  Scalar Z0 = 0;
  bool converged = false;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    result.iterations = iteration;
    const VectorX xs = x.array() * (1 + eps.array()) - xy0.x();
    const VectorX ys = y.array() * (1 + eps.array()) - xy0.y();
    const Vector3 I = B * xs, J = B * ys;
    const Scalar norm_i = I.norm(), norm_j = J.norm();
    if (!(norm_i > 0) || !(norm_j > 0) || !std::isfinite(norm_i * norm_j)) break;
    i_row = I / norm_i;
    j_row = J / norm_j;
    k_row = i_row.cross(j_row);
    const Scalar norm_k = k_row.norm();
    if (!(norm_k > 0)) break;
    k_row /= norm_k;
    Z0 = 1 / std::sqrt(norm_i * norm_j);
    const VectorX eps_new = (A * k_row) / Z0;
    const Scalar change = (eps_new - eps).cwiseAbs().maxCoeff();
    eps = eps_new;
    if (change < Scalar(options.epsilon_tolerance)) {
      converged = true;
      break;
    }
  }
  if (!(Z0 > 0) || !i_row.allFinite() || !k_row.allFinite()) {
    result.message = "POSIT broke down (degenerate image points)";
    return result;
  }
  Matrix3 rows;
  rows.row(0) = i_row.transpose();
  rows.row(1) = j_row.transpose();
  rows.row(2) = k_row.transpose();
  const Matrix3 R = detail::nearest_rotation<Scalar>(rows);
  const Vector3 reference_in_cam(xy0.x() * Z0, xy0.y() * Z0, Z0);
  result.pose.cam_from_world = RigidTransform<Scalar>(R, reference_in_cam - R * M0, Scalar(1e-3));
  score_pose<Scalar>(result, points_model, pixels, intrinsics, std::numeric_limits<Scalar>::infinity());
  if (!converged) {
    result.message = "POSIT did not converge in " + std::to_string(options.max_iterations) + " iterations";
  } else if (result.num_inliers < n) {
    result.message = "the POSIT pose puts model points behind the camera";
  } else {
    result.success = true;
  }
  return result;
}

}  // namespace rigsense::geometry
