#pragma once
// Rotation fits shared by the pose solvers (Umeyama 1991 without scale; Horn 1987).
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>

namespace rigsense::geometry::detail {

/// The orthogonal factor of the polar decomposition H = R P (P symmetric positive definite) by
/// Newton's iteration with Frobenius-norm scaling, X <- (zeta X + X^-T / zeta) / 2,
/// zeta = sqrt(|X^-1| / |X|) (Higham, "Computing the polar decomposition - with applications",
/// SIAM J. Sci. Stat. Comput. 7(4), 1986): quadratic convergence, 5-8 steps of a 3x3 cofactor
/// inverse, several times cheaper than a 3x3 SVD. For det H > 0 it is the Procrustes rotation
/// U V^T. False (R untouched) when H is singular, has det <= 0 or is too ill-conditioned to
/// converge quickly: the caller then takes the SVD.
template <typename Scalar>
bool polar_rotation(const Eigen::Matrix<Scalar, 3, 3>& H, Eigen::Matrix<Scalar, 3, 3>& R) {
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  const Scalar epsilon = std::numeric_limits<Scalar>::epsilon();
  const Scalar size = H.norm();
  // det H / |H|^3 is at most 3^-1.5 (a multiple of a rotation); far below, H is near singular.
  if (!(H.determinant() > Scalar(1e-6) * size * size * size)) return false;
  Matrix3 X = H / size;
  for (int step = 0; step < 12; ++step) {
    Matrix3 inverse_transpose;  // columns: cross products of the columns, over the determinant
    inverse_transpose.col(0) = X.col(1).cross(X.col(2));
    inverse_transpose.col(1) = X.col(2).cross(X.col(0));
    inverse_transpose.col(2) = X.col(0).cross(X.col(1));
    const Scalar det = X.col(0).dot(inverse_transpose.col(0));
    if (!(det > 0)) return false;
    inverse_transpose /= det;
    const Scalar zeta = std::sqrt(std::sqrt(inverse_transpose.squaredNorm() / X.squaredNorm()));
    const Matrix3 next = (zeta * X + inverse_transpose / zeta) / 2;
    const Scalar change = (next - X).squaredNorm();
    X = next;
    if (change <= 64 * epsilon * epsilon) {
      R = X;
      return R.allFinite();
    }
  }
  return false;
}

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
  if (polar_rotation<Scalar>(H, R)) return true;  // the common, well-conditioned case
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
