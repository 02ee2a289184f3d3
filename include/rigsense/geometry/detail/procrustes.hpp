#pragma once
// Rotation fits shared by the pose solvers (Umeyama 1991 without scale; Horn 1987).
#include <Eigen/Dense>
#include <array>

namespace rigsense::geometry::detail {

/// The rotation R minimising sum_i ||to_i - R from_i||^2 for centred vectors (Kabsch/Umeyama):
/// H = sum_i to_i from_i^T = U S V^T, R = U diag(1, 1, det(U V^T)) V^T. Works for M = 2
/// (planar: rank 2, the determinant fixes the third axis). False when H is not finite.
template <typename Scalar, int M>
bool rotation_from_correspondences(const std::array<Eigen::Matrix<Scalar, 3, 1>, M>& from,
                                   const std::array<Eigen::Matrix<Scalar, 3, 1>, M>& to,
                                   Eigen::Matrix<Scalar, 3, 3>& R) {
  Eigen::Matrix<Scalar, 3, 3> H = Eigen::Matrix<Scalar, 3, 3>::Zero();
  for (int i = 0; i < M; ++i) H.noalias() += to[i] * from[i].transpose();
  if (!H.allFinite()) return false;
  const Eigen::JacobiSVD<Eigen::Matrix<Scalar, 3, 3>> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix<Scalar, 3, 3> D = Eigen::Matrix<Scalar, 3, 3>::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  R = svd.matrixU() * D * svd.matrixV().transpose();
  return R.allFinite();
}

/// The rotation nearest (Frobenius) to a 3x3 matrix: U diag(1, 1, det(U V^T)) V^T.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 3> nearest_rotation(const Eigen::Matrix<Scalar, 3, 3>& A) {
  const Eigen::JacobiSVD<Eigen::Matrix<Scalar, 3, 3>> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix<Scalar, 3, 3> D = Eigen::Matrix<Scalar, 3, 3>::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace rigsense::geometry::detail
