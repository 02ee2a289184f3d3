#pragma once
// Grunert's P3P (declared in rigsense/geometry/p3p.hpp as p3p_grunert): the previous solver, kept
// as an independent cross-check of Lambda Twist in the tests.
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>

namespace rigsense::geometry {
namespace detail {

/// Real roots of a4 v^4 + ... + a0 (a4 != 0) from the companion matrix,
/// each polished by two Newton steps. Returns the count written to `roots`.
template <typename Scalar>
int real_quartic_roots(const std::array<Scalar, 5>& coefficients, std::array<Scalar, 4>& roots) {
  // Companion matrix eigenvalues: slower than closed forms by a few microseconds but never
  // loses a root to cancellation; the sizes are fixed, so there is no allocation.
  const Scalar a4 = coefficients[4];
  if (!(std::abs(a4) > 0) || !std::isfinite(a4)) return 0;
  Eigen::Matrix<Scalar, 4, 4> companion = Eigen::Matrix<Scalar, 4, 4>::Zero();
  for (int i = 0; i < 4; ++i) companion(0, i) = -coefficients[3 - i] / a4;
  companion(1, 0) = companion(2, 1) = companion(3, 2) = 1;
  if (!companion.allFinite()) return 0;
  const Eigen::EigenSolver<Eigen::Matrix<Scalar, 4, 4>> solver(companion, false);
  if (solver.info() != Eigen::Success) return 0;
  int count = 0;
  for (int i = 0; i < 4; ++i) {
    const auto z = solver.eigenvalues()(i);
    if (std::abs(z.imag()) > Scalar(1e-6) * (1 + std::abs(z.real()))) continue;
    Scalar v = z.real();
    for (int step = 0; step < 2; ++step) {
      const Scalar f =
          (((a4 * v + coefficients[3]) * v + coefficients[2]) * v + coefficients[1]) * v + coefficients[0];
      const Scalar df = ((4 * a4 * v + 3 * coefficients[3]) * v + 2 * coefficients[2]) * v + coefficients[1];
      if (df != 0) v -= f / df;
    }
    roots[count++] = v;
  }
  return count;
}

/// Coefficients of a product of polynomials (index = power).
template <typename Scalar, size_t A, size_t B>
std::array<Scalar, A + B - 1> poly_multiply(const std::array<Scalar, A>& a, const std::array<Scalar, B>& b) {
  std::array<Scalar, A + B - 1> out{};
  for (size_t i = 0; i < A; ++i)
    for (size_t j = 0; j < B; ++j) out[i + j] += a[i] * b[j];
  return out;
}

/// An orthonormal frame of a triangle: e1 along p1 - p0, e3 normal to the plane.
template <typename Scalar>
bool triangle_frame(const Eigen::Matrix<Scalar, 3, 1>& p0, const Eigen::Matrix<Scalar, 3, 1>& p1,
                    const Eigen::Matrix<Scalar, 3, 1>& p2, Eigen::Matrix<Scalar, 3, 3>& frame) {
  const Eigen::Matrix<Scalar, 3, 1> e1 = p1 - p0;
  const Eigen::Matrix<Scalar, 3, 1> normal = e1.cross(p2 - p0);
  const Scalar n1 = e1.norm(), n3 = normal.norm();
  if (!(n1 > 0) || !(n3 > 0)) return false;
  frame.col(0) = e1 / n1;
  frame.col(2) = normal / n3;
  frame.col(1) = frame.col(2).cross(frame.col(0));
  return true;
}

}  // namespace detail

template <typename Scalar>
int p3p_grunert(const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& points_world,
                const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& bearings,
                std::array<RigidTransform<Scalar>, 4>& poses) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  std::array<Vector3, 3> f;
  for (int i = 0; i < 3; ++i) {
    const Scalar norm = bearings[i].norm();
    if (!(norm > 0)) return 0;
    f[i] = bearings[i] / norm;
  }
  const Scalar c12 = f[0].dot(f[1]), c13 = f[0].dot(f[2]), c23 = f[1].dot(f[2]);
  const Scalar d12 = (points_world[0] - points_world[1]).squaredNorm();
  const Scalar d13 = (points_world[0] - points_world[2]).squaredNorm();
  const Scalar d23 = (points_world[1] - points_world[2]).squaredNorm();
  if (!(d12 > 0 && d13 > 0 && d23 > 0)) return 0;
  Matrix3 world_frame;
  if (!detail::triangle_frame<Scalar>(points_world[0], points_world[1], points_world[2], world_frame))
    return 0;

  // q(v) = 1 - 2 c13 v + v^2;  N(v) = d13 (1 - v^2) + (d23 - d12) q(v);  D(v) = 2 d13 (c12 - c23 v).
  const std::array<Scalar, 3> q{1, -2 * c13, 1};
  const Scalar g = d23 - d12;
  const std::array<Scalar, 3> N{d13 + g * q[0], g * q[1], -d13 + g * q[2]};
  const std::array<Scalar, 2> D{2 * d13 * c12, -2 * d13 * c23};
  const auto N2 = detail::poly_multiply(N, N);
  const auto ND = detail::poly_multiply(N, D);
  const auto D2 = detail::poly_multiply(D, D);
  const std::array<Scalar, 3> r{d13 - d12 * q[0], -d12 * q[1], -d12 * q[2]};
  const auto rD2 = detail::poly_multiply(r, D2);
  std::array<Scalar, 5> quartic{};
  for (int i = 0; i < 5; ++i) {
    quartic[i] = d13 * N2[i] + rD2[i];
    if (i < 4) quartic[i] -= 2 * d13 * c12 * ND[i];
  }
  std::array<Scalar, 4> roots;
  const int num_roots = detail::real_quartic_roots(quartic, roots);
  int count = 0;
  for (int k = 0; k < num_roots; ++k) {
    const Scalar v = roots[k];
    if (!(v > 0)) continue;
    const Scalar denominator = D[0] + D[1] * v;
    if (std::abs(denominator) < std::numeric_limits<Scalar>::epsilon() * d13) continue;
    const Scalar u = (N[0] + (N[1] + N[2] * v) * v) / denominator;
    if (!(u > 0)) continue;
    const Scalar qv = q[0] + (q[1] + q[2] * v) * v;
    if (!(qv > 0)) continue;
    const Scalar lambda1 = std::sqrt(d13 / qv);
    const Vector3 p0 = lambda1 * f[0], p1 = u * lambda1 * f[1], p2 = v * lambda1 * f[2];
    Matrix3 cam_frame;
    if (!detail::triangle_frame<Scalar>(p0, p1, p2, cam_frame)) continue;
    const Matrix3 R = cam_frame * world_frame.transpose();
    const Vector3 t = p0 - R * points_world[0];
    if (!R.allFinite() || !t.allFinite()) continue;
    poses[count++] = RigidTransform<Scalar>(R, t, Scalar(1e-3));
  }
  return count;
}

}  // namespace rigsense::geometry
