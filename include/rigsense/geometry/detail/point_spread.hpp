#pragma once
// The principal axes of a 3-D point set and the one test of whether it can fix a pose: EPnP
// places its control points on these axes, robust PnP only needs the test.
#include <Eigen/Dense>
#include <algorithm>
#include <limits>

namespace rigsense::geometry::detail {

template <typename Scalar>
struct PointSpread {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  Vector3 centroid;
  Vector3 eigenvalues;   ///< of the scatter matrix sum (X - c)(X - c)^T, ascending
  Matrix3 eigenvectors;  ///< the matching columns (only with `axes`)
  int n = 0;

  /// nullptr when the points span a plane or more; else why they cannot fix a pose. Collinear:
  /// the middle spread at most `collinear_ratio` (never below 100 eps) of the largest.
  const char* degeneracy(Scalar collinear_ratio = 0) const {
    const Scalar epsilon = std::numeric_limits<Scalar>::epsilon();
    if (!(eigenvalues(2) > epsilon * epsilon * (centroid.squaredNorm() + 1) * Scalar(n)))
      return "the 3-D points coincide";
    if (eigenvalues(1) <= std::max(collinear_ratio, 100 * epsilon) * eigenvalues(2))
      return "the 3-D points are collinear";
    return nullptr;
  }
};

/// `points`: n x 3, row-major. `axes`: also compute the eigenvectors.
template <typename Scalar>
PointSpread<Scalar> point_spread(const Scalar* points, int n, bool axes) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  PointSpread<Scalar> out;
  out.n = n;
  out.centroid.setZero();
  for (int i = 0; i < n; ++i) out.centroid += Eigen::Map<const Vector3>(points + 3 * i);
  out.centroid /= Scalar(n);
  Eigen::Matrix<Scalar, 3, 3> scatter = Eigen::Matrix<Scalar, 3, 3>::Zero();
  for (int i = 0; i < n; ++i) {
    const Vector3 d = Eigen::Map<const Vector3>(points + 3 * i) - out.centroid;
    scatter.noalias() += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, 3, 3>> pca(
      scatter, axes ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
  out.eigenvalues = pca.eigenvalues();
  if (axes) out.eigenvectors = pca.eigenvectors();
  return out;
}

}  // namespace rigsense::geometry::detail
