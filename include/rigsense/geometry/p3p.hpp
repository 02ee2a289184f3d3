#pragma once
// P3P: the camera poses that map three world points onto three bearing rays (Grunert 1841, in
// the substitution of Haralick et al., IJCV 13(3) 1994, §2). With unit bearings f_i, depths
// lambda_i, c_ij = f_i . f_j and d_ij = |X_i - X_j|:
//   lambda_i^2 + lambda_j^2 - 2 lambda_i lambda_j c_ij = d_ij^2          (law of cosines)
// Put lambda_2 = u lambda_1, lambda_3 = v lambda_1 and q(v) = 1 + v^2 - 2 v c_13. Dividing
// the (1,2) and (2,3) equations by the (1,3) one and eliminating u^2 between them leaves u
// linear in v,
//   u(v) = [d13^2 (1 - v^2) + (d23^2 - d12^2) q(v)] / [2 d13^2 (c12 - c23 v)],
// and substituting back gives a quartic in v,
//   d13^2 N(v)^2 - 2 d13^2 c12 N(v) D(v) + (d13^2 - d12^2 q(v)) D(v)^2 = 0  (N/D the fraction),
// whose real positive roots give lambda_1 = d13 / sqrt(q(v)) and the camera-frame points; the
// rotation then comes from the two triangles. Up to four solutions.
#include <Eigen/Core>
#include <array>

#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::geometry {

/// Up to four cam_from_world poses from three points and their (not necessarily unit) bearing
/// rays in the camera frame, e.g. (x/z, y/z, 1). Returns how many were written. Degenerate
/// triples (collinear, coincident, parallel rays) give 0.
template <typename Scalar>
int p3p(const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& points_world,
        const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& bearings,
        std::array<RigidTransform<Scalar>, 4>& poses);

}  // namespace rigsense::geometry

#include "rigsense/geometry/detail/p3p_impl.hpp"
