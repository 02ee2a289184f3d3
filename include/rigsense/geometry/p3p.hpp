#pragma once
// P3P: the camera poses that map three world points onto three bearing rays. With unit
// bearings y_i, depths lambda_i, b_ij = y_i . y_j and a_ij = |X_i - X_j|^2:
//   lambda_i^2 + lambda_j^2 - 2 b_ij lambda_i lambda_j = a_ij            (law of cosines)
//
// p3p(): Lambda Twist (Persson and Nordberg, "Lambda Twist: An Accurate Fast Robust Perspective
// Three Point (P3P) Solver", ECCV 2018, Algorithm 1). Two of the equations, made homogeneous,
// are conics Lambda^T D_1 Lambda = 0 and Lambda^T D_2 Lambda = 0 in Lambda = (lambda_1,
// lambda_2, lambda_3); a real root gamma of the cubic det(D_1 + gamma D_2) = 0 makes
// D_0 = D_1 + gamma D_2 a degenerate conic, i.e. two planes through the origin,
//   D_0 = sigma_1 e_1 e_1^T + sigma_2 e_2 e_2^T  =>  (e_1 -+ s e_2) . Lambda = 0,  s = sqrt(-sigma_2 /
//   sigma_1),
// so each plane makes one lambda linear in the other two, and one remaining conic becomes a
// quadratic in tau = lambda_3 / lambda_k. Up to four solutions, each polished by Newton on the
// three equations; R = [Y_12 Y_13 Y_12 x Y_13] [X_12 X_13 X_12 x X_13]^-1 with
// Y_1j = lambda_1 y_1 - lambda_j y_j, X_1j = X_1 - X_j. One cubic root, one quadratic per plane,
// no quartic and no eigen-solver: a few hundred flops per sample.
//
// p3p_grunert(): Grunert 1841 in the substitution of Haralick et al., IJCV 13(3) 1994, §2: a
// quartic in v = lambda_3 / lambda_1 solved through its companion matrix (slower; kept as an
// independent cross-check in the tests).
#include <Eigen/Core>
#include <array>

#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::geometry {

/// Up to four cam_from_world poses from three points and their (not necessarily unit) bearing
/// rays in the camera frame, e.g. (x/z, y/z, 1). Returns how many were written. Degenerate
/// triples (collinear, coincident, parallel rays) give 0. Lambda Twist.
template <typename Scalar>
int p3p(const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& points_world,
        const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& bearings,
        std::array<RigidTransform<Scalar>, 4>& poses);

/// The same contract, solved by Grunert's quartic (companion-matrix eigenvalues).
template <typename Scalar>
int p3p_grunert(const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& points_world,
                const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& bearings,
                std::array<RigidTransform<Scalar>, 4>& poses);

}  // namespace rigsense::geometry

#include "rigsense/geometry/detail/p3p_grunert_impl.hpp"
#include "rigsense/geometry/detail/p3p_lambda_twist_impl.hpp"

// The float and double instances: compiled once into rigsense_base (src/geometry/pose_solvers_*.cpp),
// extern for whatever links it (RIGSENSE_PREBUILT_POSE_SOLVERS), implicit for header-only users.
#define RIGSENSE_INSTANCE_P3P(S)                                    \
  template int p3p<S>(const std::array<Eigen::Matrix<S, 3, 1>, 3>&, \
                      const std::array<Eigen::Matrix<S, 3, 1>, 3>&, std::array<RigidTransform<S>, 4>&)
#define RIGSENSE_INSTANCE_P3P_GRUNERT(S)                                    \
  template int p3p_grunert<S>(const std::array<Eigen::Matrix<S, 3, 1>, 3>&, \
                              const std::array<Eigen::Matrix<S, 3, 1>, 3>&, \
                              std::array<RigidTransform<S>, 4>&)
#ifdef RIGSENSE_PREBUILT_POSE_SOLVERS
namespace rigsense::geometry {
extern RIGSENSE_INSTANCE_P3P(float);
extern RIGSENSE_INSTANCE_P3P(double);
extern RIGSENSE_INSTANCE_P3P_GRUNERT(float);
extern RIGSENSE_INSTANCE_P3P_GRUNERT(double);
}  // namespace rigsense::geometry
#endif
