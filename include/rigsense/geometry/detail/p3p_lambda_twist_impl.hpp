#pragma once
// Lambda Twist P3P (declared in rigsense/geometry/p3p.hpp as p3p). Persson and Nordberg,
// ECCV 2018, Algorithm 1; the symbols follow the paper: a_ij squared world distances, b_ij
// cosines between the unit bearings, D_1 and D_2 the two homogeneous conics.
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "rigsense/geometry/detail/p3p_grunert_impl.hpp"  // triangle_frame

namespace rigsense::geometry {
namespace detail {

/// One real root of x^3 + p x^2 + q x + r (Cardano / Viete; with three real roots the largest),
/// polished by two Newton steps on the cubic itself.
template <typename Scalar>
Scalar real_cubic_root(Scalar p, Scalar q, Scalar r) {
  // x = z - p/3 gives the depressed cubic z^3 + A z + B = 0.
  const Scalar A = q - p * p / 3;
  const Scalar B = (2 * p * p - 9 * q) * p / 27 + r;
  const Scalar discriminant = B * B / 4 + A * A * A / 27;
  Scalar z;
  if (discriminant > 0) {
    // z = w - A / (3 w), w^3 = -B/2 - sign(B) sqrt(disc): one cube root, no cancellation.
    const Scalar w = std::cbrt(-B / 2 - std::copysign(std::sqrt(discriminant), B));
    z = w != 0 ? w - A / (3 * w) : Scalar(0);
  } else if (A < 0) {
    const Scalar c = std::clamp(3 * B / (2 * A) * std::sqrt(-3 / A), Scalar(-1), Scalar(1));
    z = 2 * std::sqrt(-A / 3) * std::cos(std::acos(c) / 3);
  } else {
    z = 0;  // A = B = 0: a triple root
  }
  Scalar x = z - p / 3;
  for (int step = 0; step < 2; ++step) {
    const Scalar f = ((x + p) * x + q) * x + r;
    const Scalar df = (3 * x + 2 * p) * x + q;
    if (!(std::abs(df) > 0)) break;
    x -= f / df;
  }
  return x;
}

/// Eigenvector of the symmetric 3x3 M for its eigenvalue sigma: the longest cross product of
/// two rows of M - sigma I (the rows span the orthogonal complement). False when M - sigma I
/// has rank < 2 (a repeated eigenvalue).
template <typename Scalar>
bool eigenvector_for(const Eigen::Matrix<Scalar, 3, 3>& M, Scalar sigma, Eigen::Matrix<Scalar, 3, 1>& e) {
  Eigen::Matrix<Scalar, 3, 3> S = M;
  S.diagonal().array() -= sigma;
  const Eigen::Matrix<Scalar, 3, 1> r0 = S.row(0), r1 = S.row(1), r2 = S.row(2);
  const Eigen::Matrix<Scalar, 3, 1> c01 = r0.cross(r1), c02 = r0.cross(r2), c12 = r1.cross(r2);
  const Scalar n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  const Scalar best = std::max({n01, n02, n12});
  if (!(best > 0) || !std::isfinite(best)) return false;
  e = (best == n01 ? c01 : best == n02 ? c02 : c12) / std::sqrt(best);
  return true;
}

/// Newton on the three law-of-cosines equations (the paper's step 10); stops when the
/// residuals are at rounding level.
template <typename Scalar>
void refine_depths(Eigen::Matrix<Scalar, 3, 1>& L, Scalar a12, Scalar a13, Scalar a23, Scalar b12, Scalar b13,
                   Scalar b23) {
  // The closed form is already close: one or two steps reach 1e-12 (double) of the distances.
  const Scalar tolerance =
      std::max(Scalar(1e-12), 64 * std::numeric_limits<Scalar>::epsilon()) * (a12 + a13 + a23);
  for (int step = 0; step < 5; ++step) {
    const Eigen::Matrix<Scalar, 3, 1> r(L(0) * L(0) + L(1) * L(1) - 2 * b12 * L(0) * L(1) - a12,
                                        L(0) * L(0) + L(2) * L(2) - 2 * b13 * L(0) * L(2) - a13,
                                        L(1) * L(1) + L(2) * L(2) - 2 * b23 * L(1) * L(2) - a23);
    if (r.cwiseAbs().sum() <= tolerance) return;
    // J is half the Jacobian; its zero pattern makes Cramer's rule short.
    const Scalar j00 = L(0) - b12 * L(1), j01 = L(1) - b12 * L(0);
    const Scalar j10 = L(0) - b13 * L(2), j12 = L(2) - b13 * L(0);
    const Scalar j21 = L(1) - b23 * L(2), j22 = L(2) - b23 * L(1);
    const Scalar det = j00 * (-j12 * j21) - j01 * (j10 * j22);
    if (!(std::abs(det) > 0)) return;
    // inverse of [[j00, j01, 0], [j10, 0, j12], [0, j21, j22]] times r, over det.
    const Scalar inv = Scalar(-0.5) / det;
    const Eigen::Matrix<Scalar, 3, 1> step_L(inv * (-j12 * j21 * r(0) - j01 * j22 * r(1) + j01 * j12 * r(2)),
                                             inv * (-j10 * j22 * r(0) + j00 * j22 * r(1) - j00 * j12 * r(2)),
                                             inv * (j10 * j21 * r(0) - j00 * j21 * r(1) - j01 * j10 * r(2)));
    if (!step_L.allFinite()) return;
    L += step_L;
  }
}

/// Roots tau > 0 of a tau^2 + b tau + c (a near 0: the linear root); returns the count.
template <typename Scalar>
int positive_quadratic_roots(Scalar a, Scalar b, Scalar c, std::array<Scalar, 2>& roots) {
  const Scalar scale = std::abs(a) + std::abs(b) + std::abs(c);
  if (!(scale > 0) || !std::isfinite(scale)) return 0;
  int count = 0;
  if (std::abs(a) <= std::numeric_limits<Scalar>::epsilon() * scale) {
    if (std::abs(b) > 0 && -c / b > 0) roots[count++] = -c / b;
    return count;
  }
  Scalar discriminant = b * b - 4 * a * c;
  // A double root may come out slightly negative through rounding.
  if (discriminant < -64 * std::numeric_limits<Scalar>::epsilon() * (b * b + std::abs(4 * a * c))) return 0;
  discriminant = std::max(discriminant, Scalar(0));
  // q = -(b + sign(b) sqrt(disc)) / 2 avoids cancellation: tau = q / a and c / q.
  const Scalar q = -(b + std::copysign(std::sqrt(discriminant), b)) / 2;
  const Scalar t1 = q / a;
  if (t1 > 0) roots[count++] = t1;
  if (q != 0 && discriminant > 0) {
    const Scalar t2 = c / q;
    if (t2 > 0) roots[count++] = t2;
  }
  return count;
}

/// Lambda Twist on unit bearings `y`; writes (R, t) pairs, returns how many.
template <typename Scalar>
int lambda_twist(const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& X,
                 const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& y,
                 std::array<Eigen::Matrix<Scalar, 3, 3>, 4>& rotations,
                 std::array<Eigen::Matrix<Scalar, 3, 1>, 4>& translations) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  const Scalar epsilon = std::numeric_limits<Scalar>::epsilon();
  const Scalar a12 = (X[0] - X[1]).squaredNorm(), a13 = (X[0] - X[2]).squaredNorm(),
               a23 = (X[1] - X[2]).squaredNorm();
  if (!(a12 > 0 && a13 > 0 && a23 > 0)) return 0;
  // Collinear world points fix no pose (the triangle has no normal).
  if (!((X[1] - X[0]).cross(X[2] - X[0]).squaredNorm() > 1e4 * epsilon * epsilon * a12 * a13)) return 0;
  Matrix3 world_frame;
  if (!triangle_frame<Scalar>(X[0], X[1], X[2], world_frame)) return 0;
  const Scalar b12 = y[0].dot(y[1]), b13 = y[0].dot(y[2]), b23 = y[1].dot(y[2]);

  // a23 * eq(1,2) - a12 * eq(2,3) and a23 * eq(1,3) - a13 * eq(2,3), each zero on the solution.
  Matrix3 D1, D2;
  D1 << a23, -a23 * b12, 0, -a23 * b12, a23 - a12, a12 * b23, 0, a12 * b23, -a12;
  D2 << a23, 0, -a23 * b13, 0, -a13, a13 * b23, -a23 * b13, a13 * b23, a23 - a13;
  // det(D1 + g D2) = c3 g^3 + c2 g^2 + c1 g + c0 with c2 = <D1, cof D2>, c1 = <D2, cof D1>.
  const auto cofactors = [](const Matrix3& D) {
    Matrix3 C;
    C.col(0) = D.col(1).cross(D.col(2));
    C.col(1) = D.col(2).cross(D.col(0));
    C.col(2) = D.col(0).cross(D.col(1));
    return C;
  };
  const Matrix3 C1 = cofactors(D1), C2 = cofactors(D2);
  const Scalar c3 = D2.col(0).dot(C2.col(0)), c2 = D1.cwiseProduct(C2).sum(), c1 = D2.cwiseProduct(C1).sum(),
               c0 = D1.col(0).dot(C1.col(0));
  // Solve for whichever of D1 + g D2 or D2 + h D1 has the larger leading coefficient: either
  // degenerate combination is the same pair of planes, and this never divides by a tiny c3.
  // When D1 (or D2) is itself singular, as for symmetric triples where the cubic collapses,
  // it is the degenerate conic.
  const Scalar size = std::abs(c0) + std::abs(c1) + std::abs(c2) + std::abs(c3);
  if (!(size > 0) || !std::isfinite(size)) return 0;
  const Scalar negligible = 64 * epsilon * size;
  Matrix3 D0;
  if (std::abs(c0) <= negligible) {
    D0 = D1;
  } else if (std::abs(c3) <= negligible) {
    D0 = D2;
  } else if (std::abs(c3) >= std::abs(c0)) {
    D0 = D1 + real_cubic_root(c2 / c3, c1 / c3, c0 / c3) * D2;
  } else {
    D0 = D2 + real_cubic_root(c1 / c0, c2 / c0, c3 / c0) * D1;
  }
  if (!D0.allFinite()) return 0;

  // D0 has eigenvalues sigma_1, sigma_2 and 0: sigma^2 - trace sigma + (sum of principal minors).
  const Scalar trace = D0.trace();
  const Scalar minors = D0(0, 0) * D0(1, 1) - D0(0, 1) * D0(0, 1) + D0(0, 0) * D0(2, 2) -
                        D0(0, 2) * D0(0, 2) + D0(1, 1) * D0(2, 2) - D0(1, 2) * D0(1, 2);
  const Scalar half_gap = std::sqrt(std::max(trace * trace / 4 - minors, Scalar(0)));
  Scalar sigma1 = trace / 2 + half_gap, sigma2 = trace / 2 - half_gap;
  if (std::abs(sigma1) < std::abs(sigma2)) std::swap(sigma1, sigma2);
  if (!(std::abs(sigma1) > 0)) return 0;
  Vector3 e1, e2;
  if (!eigenvector_for<Scalar>(D0, sigma1, e1) || !eigenvector_for<Scalar>(D0, sigma2, e2)) return 0;
  // Both signs: sigma_1 (e1.L)^2 + sigma_2 (e2.L)^2 = 0 needs sigma_2 / sigma_1 <= 0.
  const Scalar s = std::sqrt(std::max(-sigma2 / sigma1, Scalar(0)));

  int count = 0;
  for (const Scalar sign : {Scalar(1), Scalar(-1)}) {
    const Vector3 u = e1 - sign * s * e2;  // the plane u . Lambda = 0
    std::array<Scalar, 2> taus;
    int num_taus = 0;
    // Eliminate the lambda with the larger coefficient (lambda_1 or lambda_2; u = e3 alone would
    // force lambda_3 = 0, no solution).
    const bool eliminate_1 = std::abs(u(0)) >= std::abs(u(1));
    if (!(std::max(std::abs(u(0)), std::abs(u(1))) > 0)) continue;
    Scalar w0, w1;
    if (eliminate_1) {
      // lambda_1 = w0 lambda_2 + w1 lambda_3, tau = lambda_3 / lambda_2, into
      // a13 * eq(1,2) - a12 * eq(1,3) = 0.
      w0 = -u(1) / u(0), w1 = -u(2) / u(0);
      const Scalar a = (a13 - a12) * w1 * w1 + 2 * a12 * b13 * w1 - a12;
      const Scalar b = 2 * (a13 - a12) * w0 * w1 - 2 * a13 * b12 * w1 + 2 * a12 * b13 * w0;
      const Scalar c = (a13 - a12) * w0 * w0 - 2 * a13 * b12 * w0 + a13;
      num_taus = positive_quadratic_roots(a, b, c, taus);
    } else {
      // lambda_2 = w0 lambda_1 + w1 lambda_3, tau = lambda_3 / lambda_1, into
      // a23 * eq(1,3) - a13 * eq(2,3) = 0.
      w0 = -u(0) / u(1), w1 = -u(2) / u(1);
      const Scalar a = a23 - a13 - a13 * w1 * w1 + 2 * a13 * b23 * w1;
      const Scalar b = -2 * a23 * b13 - 2 * a13 * w0 * w1 + 2 * a13 * b23 * w0;
      const Scalar c = a23 - a13 * w0 * w0;
      num_taus = positive_quadratic_roots(a, b, c, taus);
    }
    for (int k = 0; k < num_taus; ++k) {
      const Scalar tau = taus[k];
      Vector3 L;
      if (eliminate_1) {
        L(1) = std::sqrt(a23 / ((tau - 2 * b23) * tau + 1));  // eq(2,3) with lambda_3 = tau lambda_2
        L(2) = tau * L(1);
        L(0) = w0 * L(1) + w1 * L(2);
      } else {
        L(0) = std::sqrt(a13 / ((tau - 2 * b13) * tau + 1));  // eq(1,3) with lambda_3 = tau lambda_1
        L(2) = tau * L(0);
        L(1) = w0 * L(0) + w1 * L(2);
      }
      if (!(L.minCoeff() > 0) || !L.allFinite()) continue;
      refine_depths(L, a12, a13, a23, b12, b13, b23);
      if (!(L.minCoeff() > 0) || !L.allFinite()) continue;
      // The rotation from the two triangles' orthonormal frames: exactly a rotation even when
      // the depths carry rounding.
      const Vector3 p0 = L(0) * y[0];
      Matrix3 cam_frame;
      if (!triangle_frame<Scalar>(p0, Vector3(L(1) * y[1]), Vector3(L(2) * y[2]), cam_frame)) continue;
      if (count == 4) break;
      rotations[count] = cam_frame * world_frame.transpose();
      translations[count] = p0 - rotations[count] * X[0];
      if (std::isfinite(translations[count].sum())) ++count;  // a NaN in R reaches t
    }
  }
  return count;
}

}  // namespace detail

template <typename Scalar>
int p3p(const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& points_world,
        const std::array<Eigen::Matrix<Scalar, 3, 1>, 3>& bearings,
        std::array<RigidTransform<Scalar>, 4>& poses) {
  std::array<Eigen::Matrix<Scalar, 3, 1>, 3> y;
  for (int i = 0; i < 3; ++i) {
    const Scalar norm = bearings[i].norm();
    if (!(norm > 0) || !std::isfinite(norm)) return 0;
    y[i] = bearings[i] / norm;
  }
  std::array<Eigen::Matrix<Scalar, 3, 3>, 4> R;
  std::array<Eigen::Matrix<Scalar, 3, 1>, 4> t;
  const int count = detail::lambda_twist<Scalar>(points_world, y, R, t);
  for (int k = 0; k < count; ++k) poses[k] = RigidTransform<Scalar>(R[k], t[k], Scalar(1e-3));
  return count;
}

}  // namespace rigsense::geometry
