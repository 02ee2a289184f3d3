#pragma once
// The pairs of a PnP problem in the layouts robust PnP's kernels want, and its MSAC scoring.
#include <Eigen/Dense>
#include <limits>
#include <vector>

#include "rigsense/geometry/pose.hpp"
#include "rigsense/geometry/ransac.hpp"

namespace rigsense::geometry::detail {

/// The pairs in the layouts the kernels want, gathered once per call.
template <typename Scalar>
struct PnPData {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  std::vector<Scalar> points;              // n x 3
  std::vector<Scalar> pixels;              // n x 2
  std::vector<Vector3> bearings;           // unit rays (x, y, 1) / |(x, y, 1)|, for P3P
  std::vector<Scalar> xs, ys, zs, us, vs;  // the same pairs, one array per coordinate (scoring)
  Intrinsics<Scalar> K;
  int n = 0;

  PnPData(const PointsRef<Scalar>& points_world, const PixelsRef<Scalar>& image, const Intrinsics<Scalar>& k)
      : K(k), n(int(points_world.rows())) {
    points.resize(3 * n);
    pixels.resize(2 * n);
    bearings.resize(n);
    for (auto* v : {&xs, &ys, &zs, &us, &vs}) v->resize(n);
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) points[3 * i + c] = points_world(i, c);
      pixels[2 * i] = image(i, 0);
      pixels[2 * i + 1] = image(i, 1);
      const auto xy = normalised_from_pixel(K, image(i, 0), image(i, 1));
      bearings[i] = Vector3(xy.x(), xy.y(), 1).normalized();
      xs[i] = points_world(i, 0), ys[i] = points_world(i, 1), zs[i] = points_world(i, 2);
      us[i] = image(i, 0), vs[i] = image(i, 1);
    }
  }
  Vector3 point(int i) const { return Eigen::Map<const Vector3>(&points[3 * i]); }

  /// P = K [R | t] as three rows: a pair's pixel error costs three dot products and one division.
  struct FoldedProjection {
    Eigen::Matrix<Scalar, 1, 3> r0, r1, r2;
    Scalar t0, t1, t2;
    FoldedProjection(const Intrinsics<Scalar>& K, const Eigen::Matrix<Scalar, 3, 3>& R, const Vector3& t)
        : r0(K.fx * R.row(0) + K.skew * R.row(1) + K.cx * R.row(2)),
          r1(K.fy * R.row(1) + K.cy * R.row(2)),
          r2(R.row(2)),
          t0(K.fx * t(0) + K.skew * t(1) + K.cx * t(2)),
          t1(K.fy * t(1) + K.cy * t(2)),
          t2(t(2)) {}
    /// The squared pixel error of (x, y, z) against (u, v); `w` is the depth (in front: w > 0).
    Scalar squared_error(Scalar x, Scalar y, Scalar z, Scalar u, Scalar v, Scalar& w) const {
      w = r2(0) * x + r2(1) * y + r2(2) * z + t2;
      const Scalar inv_w = 1 / w;
      const Scalar du = (r0(0) * x + r0(1) * y + r0(2) * z + t0) * inv_w - u;
      const Scalar dv = (r1(0) * x + r1(1) * y + r1(2) * z + t1) * inv_w - v;
      return du * du + dv * dv;
    }
  };

  /// The MSAC score sum_i min(e_i^2, tau^2) of (R, t) on every pair, with the inlier count.
  ModelScore<Scalar> msac(const Eigen::Matrix<Scalar, 3, 3>& R, const Vector3& t, Scalar tau2) const {
    return msac_bounded(R, t, tau2, std::numeric_limits<Scalar>::infinity(), SprtTest(1, 1));
  }

  /// The MSAC score of (R, t), or a value >= `bound` as soon as the partial sum reaches it: the
  /// terms are non-negative, so such a hypothesis cannot beat the best and the rest of its
  /// points need not be looked at (exact: the same hypotheses win as with full scoring).
  /// K is folded into the rows, P = K [R | t]; the pairs are read from separate coordinate
  /// arrays and scored without branches (min(e^2, tau^2) as a select), the bound checked once a
  /// block of 8, so the loop has no data-dependent jumps to mispredict. The sum is taken in
  /// blocks of 8. `sprt` may reject the hypothesis earlier (checked at the same block ends; the
  /// cost is then +inf, `inliers` and `checked` say how many pairs were inliers of how many
  /// looked at).
  ModelScore<Scalar> msac_bounded(const Eigen::Matrix<Scalar, 3, 3>& R, const Vector3& t, Scalar tau2,
                                  Scalar bound, const SprtTest& sprt) const {
    const FoldedProjection P(K, R, t);
    const Scalar *X = xs.data(), *Y = ys.data(), *Z = zs.data(), *U = us.data(), *V = vs.data();
    // One pair's term; the block loops below have a fixed trip count so the compiler can run
    // them two pairs per instruction, and the block sum breaks the chain of dependent adds.
    const auto term = [&](int i) {
      Scalar w;
      const Scalar e2 = P.squared_error(X[i], Y[i], Z[i], U[i], V[i], w);
      return (w > 0 && e2 <= tau2) ? e2 : tau2;  // NaN (w = 0) fails the test: tau^2
    };
    constexpr int kBlock = 8;
    ModelScore<Scalar> out;
    Scalar score = 0;
    int begin = 0, consistent = 0;
    for (; begin + kBlock <= n; begin += kBlock) {
      Scalar terms[kBlock];
      for (int j = 0; j < kBlock; ++j) terms[j] = term(begin + j);
      for (int j = 0; j < kBlock; ++j) consistent += terms[j] < tau2;
      score +=
          ((terms[0] + terms[1]) + (terms[2] + terms[3])) + ((terms[4] + terms[5]) + (terms[6] + terms[7]));
      out.inliers = consistent, out.checked = begin + kBlock;
      if (score >= bound) {
        out.cost = score;
        return out;
      }
      if (sprt.rejects(consistent, out.checked)) {
        out.sprt_rejected = true;
        return out;  // cost +inf
      }
    }
    for (; begin < n; ++begin) {
      const Scalar e2 = term(begin);
      consistent += e2 < tau2;
      score += e2;
    }
    out.cost = score, out.inliers = consistent, out.checked = n;
    return out;
  }

  /// The pairs whose squared error under (R, t) is at most tau2 (in front of the camera), by the
  /// same folded projection as the scoring, without branches (an index is written at the end
  /// and kept by advancing the end: inliers and outliers interleave at random, and a branch on
  /// each would be mispredicted about half the time).
  void inliers_of(const Eigen::Matrix<Scalar, 3, 3>& R, const Vector3& t, Scalar tau2,
                  std::vector<int>& out) const {
    const FoldedProjection P(K, R, t);
    out.resize(n);
    int kept = 0;
    for (int i = 0; i < n; ++i) {
      Scalar w;
      const Scalar e2 = P.squared_error(xs[i], ys[i], zs[i], us[i], vs[i], w);
      out[kept] = i;
      kept += w > 0 && e2 <= tau2;
    }
    out.resize(kept);
  }

  /// Every pair's squared error under (R, t), +inf behind the camera: one pass for the LO
  /// schedule's several thresholds on one pose.
  void squared_errors(const Eigen::Matrix<Scalar, 3, 3>& R, const Vector3& t,
                      std::vector<Scalar>& out) const {
    const FoldedProjection P(K, R, t);
    out.resize(n);
    for (int i = 0; i < n; ++i) {
      Scalar w;
      const Scalar e2 = P.squared_error(xs[i], ys[i], zs[i], us[i], vs[i], w);
      out[i] = w > 0 ? e2 : std::numeric_limits<Scalar>::infinity();
    }
  }

  /// The pairs whose squared error in `errors` (squared_errors' output) is at most `bound`, without
  /// branches as inliers_of: the LO schedule's thresholds select from one pose's errors.
  void within(const std::vector<Scalar>& errors, Scalar bound, std::vector<int>& out) const {
    out.resize(n);
    int kept = 0;
    for (int i = 0; i < n; ++i) {
      out[kept] = i;
      kept += errors[i] <= bound;
    }
    out.resize(kept);
  }

  /// The MSAC score of the pose whose squared errors are `errors` (squared_errors' output, +inf
  /// behind the camera): msac's terms, min(e^2, tau^2), summed in pair order.
  ModelScore<Scalar> msac_of_errors(const std::vector<Scalar>& errors, Scalar tau2) const {
    ModelScore<Scalar> out;
    Scalar cost = 0;
    int consistent = 0;
    for (int i = 0; i < n; ++i) {
      const Scalar term = errors[i] <= tau2 ? errors[i] : tau2;
      cost += term;
      consistent += term < tau2;
    }
    out.cost = cost, out.inliers = consistent, out.checked = n;
    return out;
  }

  /// The pairs `indices` as refine_gathered wants them (n x 3 and n x 2, row-major).
  void gather(const std::vector<int>& indices, std::vector<Scalar>& pts, std::vector<Scalar>& px) const {
    const size_t m = indices.size();
    pts.resize(3 * m);
    px.resize(2 * m);
    for (size_t k = 0; k < m; ++k) {
      const int i = indices[k];
      for (int c = 0; c < 3; ++c) pts[3 * k + c] = points[3 * i + c];
      px[2 * k] = pixels[2 * i];
      px[2 * k + 1] = pixels[2 * i + 1];
    }
  }
};

}  // namespace rigsense::geometry::detail
