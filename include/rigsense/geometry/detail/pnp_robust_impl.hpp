#pragma once
// LO-MSAC PnP definitions (declared in rigsense/geometry/pnp_robust.hpp).
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "rigsense/geometry/detail/sprt.hpp"

namespace rigsense::geometry {
namespace detail {

/// The pairs in the layouts the kernels want, gathered once per call.
template <typename Scalar>
struct PnPData {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  std::vector<Scalar> points;              // n x 3
  std::vector<Scalar> pixels;              // n x 2
  std::vector<Scalar> normalised;          // n x 2
  std::vector<Vector3> bearings;           // unit rays (x, y, 1) / |(x, y, 1)|, for P3P
  std::vector<Scalar> xs, ys, zs, us, vs;  // the same pairs, one array per coordinate (scoring)
  Intrinsics<Scalar> K;
  int n = 0;

  PnPData(const PointsRef<Scalar>& points_world, const PixelsRef<Scalar>& image, const Intrinsics<Scalar>& k)
      : K(k), n(int(points_world.rows())) {
    points.resize(3 * n);
    pixels.resize(2 * n);
    normalised.resize(2 * n);
    bearings.resize(n);
    for (auto* v : {&xs, &ys, &zs, &us, &vs}) v->resize(n);
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) points[3 * i + c] = points_world(i, c);
      pixels[2 * i] = image(i, 0);
      pixels[2 * i + 1] = image(i, 1);
      const auto xy = normalised_from_pixel(K, image(i, 0), image(i, 1));
      normalised[2 * i] = xy.x();
      normalised[2 * i + 1] = xy.y();
      bearings[i] = Vector3(xy.x(), xy.y(), 1).normalized();
      xs[i] = points_world(i, 0), ys[i] = points_world(i, 1), zs[i] = points_world(i, 2);
      us[i] = image(i, 0), vs[i] = image(i, 1);
    }
  }
  Vector3 point(int i) const { return Eigen::Map<const Vector3>(&points[3 * i]); }

  /// Squared pixel error of pair i; +inf behind the camera.
  Scalar squared_error(const Eigen::Matrix<Scalar, 3, 3>& R, const Vector3& t, int i) const {
    const Vector3 p = R * point(i) + t;
    if (!(p.z() > 0)) return std::numeric_limits<Scalar>::infinity();
    const Scalar inv_z = 1 / p.z(), x = p.x() * inv_z, y = p.y() * inv_z;
    const Scalar du = K.fx * x + K.skew * y + K.cx - pixels[2 * i], dv = K.fy * y + K.cy - pixels[2 * i + 1];
    return du * du + dv * dv;
  }

  /// MSAC score sum_i min(e_i^2, tau^2) and the inlier count (msac_bounded without a bound).
  Scalar msac(const RigidTransform<Scalar>& T, Scalar tau2, int& inliers) const {
    int checked = 0;
    bool rejected = false;
    return msac_bounded(T.rotation(), T.translation(), tau2, std::numeric_limits<Scalar>::infinity(),
                        SprtTest(1, 1), inliers, checked, rejected);
  }

  /// The MSAC score of (R, t), or a value >= `bound` as soon as the partial sum reaches it: the
  /// terms are non-negative, so such a hypothesis cannot beat the best and the rest of its
  /// points need not be looked at (exact: the same hypotheses win as with full scoring).
  /// K is folded into the rows, P = K [R | t]; the pairs are read from separate coordinate
  /// arrays and scored without branches (min(e^2, tau^2) as a select), the bound checked once a
  /// block of 8, so the loop has no data-dependent jumps to mispredict. The sum is taken in
  /// blocks, so it can differ from msac() in the last bits; the winner is rescored by msac().
  /// `sprt` may reject the hypothesis earlier (checked at the same block ends; `consistent` and
  /// `checked` say how many pairs were inliers of how many looked at, `sprt_rejected` whether the
  /// SPRT, not the bound, stopped it).
  Scalar msac_bounded(const Eigen::Matrix<Scalar, 3, 3>& R, const Vector3& t, Scalar tau2, Scalar bound,
                      const SprtTest& sprt, int& consistent, int& checked, bool& sprt_rejected) const {
    const Eigen::Matrix<Scalar, 1, 3> r0 = K.fx * R.row(0) + K.skew * R.row(1) + K.cx * R.row(2);
    const Eigen::Matrix<Scalar, 1, 3> r1 = K.fy * R.row(1) + K.cy * R.row(2);
    const Eigen::Matrix<Scalar, 1, 3> r2 = R.row(2);
    const Scalar t0 = K.fx * t(0) + K.skew * t(1) + K.cx * t(2), t1 = K.fy * t(1) + K.cy * t(2), t2 = t(2);
    const Scalar *X = xs.data(), *Y = ys.data(), *Z = zs.data(), *U = us.data(), *V = vs.data();
    // One pair's term; the block loops below have a fixed trip count so the compiler can run
    // them two pairs per instruction, and the block sum breaks the chain of dependent adds.
    const auto term = [&](int i) {
      const Scalar w = r2(0) * X[i] + r2(1) * Y[i] + r2(2) * Z[i] + t2;
      const Scalar inv_w = 1 / w;
      const Scalar du = (r0(0) * X[i] + r0(1) * Y[i] + r0(2) * Z[i] + t0) * inv_w - U[i];
      const Scalar dv = (r1(0) * X[i] + r1(1) * Y[i] + r1(2) * Z[i] + t1) * inv_w - V[i];
      const Scalar e2 = du * du + dv * dv;
      return (w > 0 && e2 <= tau2) ? e2 : tau2;  // NaN (w = 0) fails the test: tau^2
    };
    constexpr int kBlock = 8;
    Scalar score = 0;
    int begin = 0;
    consistent = 0;
    sprt_rejected = false;
    for (; begin + kBlock <= n; begin += kBlock) {
      Scalar terms[kBlock];
      for (int j = 0; j < kBlock; ++j) terms[j] = term(begin + j);
      for (int j = 0; j < kBlock; ++j) consistent += terms[j] < tau2;
      score +=
          ((terms[0] + terms[1]) + (terms[2] + terms[3])) + ((terms[4] + terms[5]) + (terms[6] + terms[7]));
      checked = begin + kBlock;
      if (score >= bound) return score;
      if (sprt.rejects(consistent, checked)) {
        sprt_rejected = true;
        return std::numeric_limits<Scalar>::infinity();
      }
    }
    for (; begin < n; ++begin) {
      const Scalar e2 = term(begin);
      consistent += e2 < tau2;
      score += e2;
    }
    checked = n;
    return score;
  }

  void inliers_of(const RigidTransform<Scalar>& T, Scalar tau2, std::vector<int>& out) const {
    out.clear();
    for (int i = 0; i < n; ++i) {
      if (squared_error(T.rotation(), T.translation(), i) <= tau2) out.push_back(i);
    }
  }

  void gather(const std::vector<int>& indices, std::vector<Scalar>& pts, std::vector<Scalar>& px,
              std::vector<Scalar>& xy) const {
    pts.clear();
    px.clear();
    xy.clear();
    for (int i : indices) {
      for (int c = 0; c < 3; ++c) pts.push_back(points[3 * i + c]);
      px.push_back(pixels[2 * i]);
      px.push_back(pixels[2 * i + 1]);
      xy.push_back(normalised[2 * i]);
      xy.push_back(normalised[2 * i + 1]);
    }
  }
};

/// nullptr when the points span a plane or more; else why they cannot fix a pose.
template <typename Scalar>
const char* point_set_degeneracy(const std::vector<Scalar>& points, int n) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  Vector3 centroid = Vector3::Zero();
  for (int i = 0; i < n; ++i) centroid += Eigen::Map<const Vector3>(&points[3 * i]);
  centroid /= Scalar(n);
  Eigen::Matrix<Scalar, 3, 3> scatter = Eigen::Matrix<Scalar, 3, 3>::Zero();
  for (int i = 0; i < n; ++i) {
    const Vector3 d = Eigen::Map<const Vector3>(&points[3 * i]) - centroid;
    scatter.noalias() += d * d.transpose();
  }
  const Vector3 spread =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, 3, 3>>(scatter, Eigen::EigenvaluesOnly)
          .eigenvalues();
  const Scalar epsilon = std::numeric_limits<Scalar>::epsilon();
  if (!(spread(2) > epsilon * epsilon * (centroid.squaredNorm() + 1) * Scalar(n)))
    return "the 3-D points coincide";
  if (spread(1) <= 100 * epsilon * spread(2)) return "the 3-D points are collinear";
  return nullptr;
}

/// Hypotheses needed for `confidence` with inlier ratio w and samples of size s, when a clean
/// sample's hypothesis survives verification with probability `pass` (the SPRT's 1 - 1/A).
inline int ransac_iterations_needed(double inlier_ratio, int sample_size, double confidence, int cap,
                                    double pass = 1) {
  const double clean = std::pow(inlier_ratio, sample_size) * pass;
  if (clean >= 1) return 0;
  if (clean <= 0) return cap;
  const double k = std::log(1 - confidence) / std::log1p(-clean);
  return k >= cap ? cap : int(std::ceil(k));
}

}  // namespace detail

template <typename Scalar>
PoseResult<Scalar> solve_pnp_robust(const PointsRef<Scalar>& points_world, const PixelsRef<Scalar>& pixels,
                                    const Intrinsics<Scalar>& intrinsics, const RobustPnPOptions& options) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  options.check();
  check_pnp_input<Scalar>(points_world, pixels, intrinsics, 4);
  const detail::PnPData<Scalar> data(points_world, pixels, intrinsics);
  const int n = data.n;
  const Scalar tau2 = Scalar(options.threshold_px * options.threshold_px);
  PoseResult<Scalar> result;
  auto fail = [&](const std::string& why) {
    result.success = false;
    result.message = why;
    if (result.inlier_mask.size() != n) {
      result.inlier_mask = PnPMask::Constant(n, false);
      result.reprojection_errors_px.setConstant(n, std::numeric_limits<Scalar>::infinity());
      result.num_inliers = 0;
    }
    return result;
  };
  if (const char* why = detail::point_set_degeneracy(data.points, n)) return fail(why);

  std::mt19937_64 rng(options.seed);
  // An index in [0, n) from the top 32 bits of one draw by multiply-shift (Lemire, "Fast random
  // integer generation in an interval", ACM TOMACS 2019; bias n / 2^32, negligible here): no
  // division and no rejection loop, unlike std::uniform_int_distribution.
  const auto pick = [&rng, n]() { return int(((rng() >> 32) * uint64_t(n)) >> 32); };
  RigidTransform<Scalar> best;
  Scalar best_score = Scalar(n) * tau2;
  int best_inliers = 0;
  int optimised_inliers = 0;  // the inlier count of the last hypothesis the LO step refitted
  int needed = options.max_iterations;
  std::array<Eigen::Matrix<Scalar, 3, 3>, 4> rotations;
  std::array<Vector3, 4> translations;
  std::vector<int> inlier_indices;
  std::vector<Scalar> pts, px, xy;

  // SPRT verification (sprt.hpp): t_M = 100 pair checks per hypothesis (Lambda Twist costs about
  // as much as verifying 100 pairs, measured here), m_S = 2 solutions per sample on average;
  // delta starts at 0.05 (weight 20 pairs) and follows the losing hypotheses; epsilon is the
  // best inlier ratio so far (0.1 before any has min_inliers inliers). Off for n < 50:
  // there the MSAC bail-out already stops a bad hypothesis after 8-16 pairs, as the SPRT would,
  // and the SPRT would only add the hypotheses it wrongly rejects.
  detail::SprtTest sprt(100.0, 2.0);
  long bad_consistent = 0, bad_checked = 0, losers = 0;
  const bool use_sprt = options.sprt && n >= 50;
  auto update_sprt = [&]() {
    if (!use_sprt) return;
    // Until a hypothesis has min_inliers inliers, epsilon = 0.1: a mild test (about 20 straight
    // outliers to reject) that a model with a higher inlier ratio passes almost surely.
    const double epsilon = best_inliers >= options.min_inliers ? double(best_inliers) / n : 0.1;
    sprt.update(epsilon, (bad_consistent + 1.0) / (bad_checked + 20.0));
  };
  update_sprt();

  // LO step: a few LM steps on the hypothesis' inliers (started at the hypothesis, which a clean
  // minimal sample puts close to the optimum), rescored on all pairs. One round: its purpose is
  // the inlier count that ends the sampling early; the final refinement below iterates on the
  // grown set. Tolerances are loose (1e-8): the final refinement polishes to full precision.
  PoseRefinementOptions lo_lm = options.refinement;
  lo_lm.max_iterations = options.local_refinement_iterations;
  lo_lm.step_tolerance = std::max(lo_lm.step_tolerance, 1e-8);
  lo_lm.cost_tolerance = std::max(lo_lm.cost_tolerance, 1e-8);
  auto locally_optimise = [&]() {
    if (lo_lm.max_iterations == 0) return;
    for (int round = 0; round < 1; ++round) {
      data.inliers_of(best, tau2, inlier_indices);
      if (int(inlier_indices.size()) < options.min_inliers) return;
      data.gather(inlier_indices, pts, px, xy);
      Eigen::Matrix<Scalar, 3, 3> R = best.rotation();
      Vector3 t = best.translation();
      int steps = 0;
      if (!std::isfinite(detail::refine_gathered(pts, px, intrinsics, lo_lm, R, t, steps))) return;
      const RigidTransform<Scalar> refined(detail::nearest_rotation<Scalar>(R), t);
      int count = 0;
      const Scalar score = data.msac(refined, tau2, count);
      if (!(score < best_score)) return;
      const int before = best_inliers;
      best = refined, best_score = score, best_inliers = count;
      if (count <= before) return;  // the same consensus set: a second refit changes little
    }
  };

  int iteration = 0;
  for (; iteration < options.max_iterations && (iteration < options.min_iterations || iteration < needed);
       ++iteration) {
    int sample[3];
    sample[0] = pick();
    do sample[1] = pick();
    while (sample[1] == sample[0]);
    do sample[2] = pick();
    while (sample[2] == sample[0] || sample[2] == sample[1]);
    std::array<Vector3, 3> X, y;
    for (int k = 0; k < 3; ++k) {
      X[k] = data.point(sample[k]);
      y[k] = data.bearings[sample[k]];
    }
    const int count = detail::lambda_twist<Scalar>(X, y, rotations, translations);
    bool new_best = false;
    for (int s = 0; s < count; ++s) {
      int consistent = 0, checked = 0;
      bool sprt_rejected = false;
      const Scalar score = data.msac_bounded(rotations[s], translations[s], tau2, best_score, sprt,
                                             consistent, checked, sprt_rejected);
      if (!(score < best_score)) {
        // delta: the inlier fraction of losing hypotheses (as Chum and Matas 2008 estimate it).
        bad_consistent += consistent, bad_checked += checked;
        if (++losers % 64 == 0) update_sprt();
        continue;
      }
      // A winner was scored on every pair (no early stop), so score and count are final: the same
      // numbers msac() would give.
      best = RigidTransform<Scalar>(rotations[s], translations[s], Scalar(1e-3));
      best_score = score, best_inliers = consistent, new_best = true;
    }
    if (new_best) {
      // LO only on a new maximum of the inlier count (Chum, Matas, Kittler 2003): a better
      // MSAC score with no more inliers is the same consensus set, refitting it gains nothing.
      if (options.local_optimisation && best_inliers >= options.min_inliers &&
          best_inliers > optimised_inliers) {
        locally_optimise();
        optimised_inliers = best_inliers;
      }
      update_sprt();
      needed = detail::ransac_iterations_needed(double(best_inliers) / n, 3, options.confidence,
                                                options.max_iterations, sprt.pass_probability());
    }
  }
  result.iterations = iteration;
  if (best_inliers < options.min_inliers) {
    return fail("no pose with at least " + std::to_string(options.min_inliers) + " inliers (best " +
                std::to_string(best_inliers) + ")");
  }

  // Final: LM on the inliers until the inlier set settles (at most three rounds).
  PoseRefinementOptions final_lm = options.refinement;
  for (int round = 0; round < 3; ++round) {
    data.inliers_of(best, tau2, inlier_indices);
    data.gather(inlier_indices, pts, px, xy);
    Eigen::Matrix<Scalar, 3, 3> R = best.rotation();
    Vector3 t = best.translation();
    int steps = 0;
    if (!std::isfinite(detail::refine_gathered(pts, px, intrinsics, final_lm, R, t, steps))) break;
    const RigidTransform<Scalar> refined(detail::nearest_rotation<Scalar>(R), t);
    std::vector<int> before = inlier_indices;
    best = refined;
    data.inliers_of(best, tau2, inlier_indices);
    if (inlier_indices == before) break;
  }
  result.pose.cam_from_world = best;
  score_pose<Scalar>(result, points_world, pixels, intrinsics, Scalar(options.threshold_px));
  if (result.num_inliers < options.min_inliers) {
    return fail("the refined pose keeps only " + std::to_string(result.num_inliers) + " inliers");
  }
  result.success = true;
  return result;
}

}  // namespace rigsense::geometry
