#pragma once
// LO-MSAC PnP definitions (declared in rigsense/geometry/pnp_robust.hpp).
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace rigsense::geometry {
namespace detail {

/// The pairs in the layouts the kernels want, gathered once per call.
template <typename Scalar>
struct PnPData {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  std::vector<Scalar> points;      // n x 3
  std::vector<Scalar> pixels;      // n x 2
  std::vector<Scalar> normalised;  // n x 2
  Intrinsics<Scalar> K;
  int n = 0;

  PnPData(const PointsRef<Scalar>& points_world, const PixelsRef<Scalar>& image, const Intrinsics<Scalar>& k)
      : K(k), n(int(points_world.rows())) {
    points.resize(3 * n);
    pixels.resize(2 * n);
    normalised.resize(2 * n);
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) points[3 * i + c] = points_world(i, c);
      pixels[2 * i] = image(i, 0);
      pixels[2 * i + 1] = image(i, 1);
      const auto xy = normalised_from_pixel(K, image(i, 0), image(i, 1));
      normalised[2 * i] = xy.x();
      normalised[2 * i + 1] = xy.y();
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

  /// MSAC score sum_i min(e_i^2, tau^2) and the inlier count.
  Scalar msac(const RigidTransform<Scalar>& T, Scalar tau2, int& inliers) const {
    Scalar score = 0;
    inliers = 0;
    const auto& R = T.rotation();
    const auto& t = T.translation();
    for (int i = 0; i < n; ++i) {
      const Scalar e2 = squared_error(R, t, i);
      if (e2 <= tau2) {
        score += e2;
        ++inliers;
      } else {
        score += tau2;
      }
    }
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

/// Hypotheses needed for `confidence` with inlier ratio w and samples of size s.
inline int ransac_iterations_needed(double inlier_ratio, int sample_size, double confidence, int cap) {
  const double clean = std::pow(inlier_ratio, sample_size);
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
  std::uniform_int_distribution<int> pick(0, n - 1);
  RigidTransform<Scalar> best;
  Scalar best_score = Scalar(n) * tau2;
  int best_inliers = 0;
  int needed = options.max_iterations;
  std::array<RigidTransform<Scalar>, 4> poses;
  std::vector<int> inlier_indices;
  std::vector<Scalar> pts, px, xy;

  // LO step: EPnP on the current inliers, then a few LM steps; keeps whichever scores best.
  auto locally_optimise = [&]() {
    for (int round = 0; round < 2; ++round) {
      data.inliers_of(best, tau2, inlier_indices);
      if (int(inlier_indices.size()) < options.min_inliers) return;
      data.gather(inlier_indices, pts, px, xy);
      bool improved = false;
      RigidTransform<Scalar> candidate;
      if (detail::epnp_normalised(pts.data(), xy.data(), int(inlier_indices.size()), EPnPOptions{},
                                  candidate)) {
        int count = 0;
        const Scalar score = data.msac(candidate, tau2, count);
        if (score < best_score) {
          best = candidate, best_score = score, best_inliers = count, improved = true;
        }
      }
      PoseRefinementOptions lm = options.refinement;
      lm.max_iterations = options.local_refinement_iterations;
      Eigen::Matrix<Scalar, 3, 3> R = best.rotation();
      Vector3 t = best.translation();
      int steps = 0;
      if (lm.max_iterations > 0 &&
          std::isfinite(detail::refine_gathered(pts, px, intrinsics, lm, R, t, steps))) {
        const RigidTransform<Scalar> refined(detail::nearest_rotation<Scalar>(R), t);
        int count = 0;
        const Scalar score = data.msac(refined, tau2, count);
        if (score < best_score) {
          best = refined, best_score = score, best_inliers = count, improved = true;
        }
      }
      if (!improved) return;
    }
  };

  int iteration = 0;
  for (; iteration < options.max_iterations && (iteration < options.min_iterations || iteration < needed);
       ++iteration) {
    int sample[3];
    sample[0] = pick(rng);
    do sample[1] = pick(rng);
    while (sample[1] == sample[0]);
    do sample[2] = pick(rng);
    while (sample[2] == sample[0] || sample[2] == sample[1]);
    std::array<Vector3, 3> X, f;
    for (int k = 0; k < 3; ++k) {
      X[k] = data.point(sample[k]);
      f[k] = Vector3(data.normalised[2 * sample[k]], data.normalised[2 * sample[k] + 1], 1);
    }
    const int count = p3p<Scalar>(X, f, poses);
    bool new_best = false;
    for (int s = 0; s < count; ++s) {
      int inliers = 0;
      const Scalar score = data.msac(poses[s], tau2, inliers);
      if (score < best_score) {
        best = poses[s], best_score = score, best_inliers = inliers, new_best = true;
      }
    }
    if (new_best) {
      if (options.local_optimisation && best_inliers >= options.min_inliers) locally_optimise();
      needed = detail::ransac_iterations_needed(double(best_inliers) / n, 3, options.confidence,
                                                options.max_iterations);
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
