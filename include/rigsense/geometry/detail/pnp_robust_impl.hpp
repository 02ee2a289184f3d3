#pragma once
// Robust PnP as an estimator of the generic loop (ransac.hpp); declared in
// rigsense/geometry/pnp_robust.hpp.
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/geometry/detail/pnp_data.hpp"
#include "rigsense/geometry/detail/point_spread.hpp"
#include "rigsense/geometry/ransac.hpp"

namespace rigsense::geometry {

inline double RobustPnPOptions::inlier_threshold() const {
  if (!(noise_sigma_px > 0)) return threshold_px;
  // |e|^2 / sigma^2 of an inlier is chi-square with 2 degrees of freedom, whose quantile has the
  // closed form -2 ln(1 - p) (Hartley and Zisserman 2004, §4.7.1).
  return noise_sigma_px * std::sqrt(-2 * std::log1p(-inlier_probability));
}

namespace detail {

/// A pose hypothesis: (R, t) without RigidTransform's checks, which only the answer needs.
template <typename Scalar>
struct PoseHypothesis {
  Eigen::Matrix<Scalar, 3, 3> R;
  Eigen::Matrix<Scalar, 3, 1> t;
};

/// Lambda Twist P3P hypotheses scored by MSAC with threshold tau; LO and the final polish are
/// Levenberg-Marquardt on the inliers.
template <typename Scalar>
class RobustPnPEstimator {
 public:
  using Model = PoseHypothesis<Scalar>;
  using Cost = Scalar;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  static constexpr int kSampleSize = 3;
  static constexpr int kMaxModels = 4;
  static constexpr int kLocalSampleSize = 4;  // LM is well posed on 4 pairs (8 equations, 6 unknowns)

  RobustPnPEstimator(const PnPData<Scalar>& data, const RobustPnPOptions& options) : data_(data) {
    const Scalar tau = Scalar(options.inlier_threshold());
    tau2_ = tau * tau;
    // LO: a few LM steps with loose tolerances (1e-8), since the final refinement polishes to full
    // precision; started at the hypothesis, which a clean minimal sample puts close to the optimum.
    local_lm_ = options.refinement;
    local_lm_.max_iterations = options.local_refinement_iterations;
    local_lm_.step_tolerance = std::max(local_lm_.step_tolerance, 1e-8);
    local_lm_.cost_tolerance = std::max(local_lm_.cost_tolerance, 1e-8);
    final_lm_ = options.refinement;
  }

  int num_data() const { return data_.n; }
  Scalar max_cost() const { return Scalar(data_.n) * tau2_; }
  Scalar squared_threshold() const { return tau2_; }
  // Lambda Twist costs about as much as verifying 100 pairs (measured here) and gives about two
  // solutions per sample.
  double model_time() const { return 100.0; }
  double models_per_sample() const { return 2.0; }

  int generate(const std::array<int, kSampleSize>& sample, std::array<Model, kMaxModels>& models) const {
    std::array<Vector3, 3> X, y;
    for (int k = 0; k < 3; ++k) {
      X[k] = data_.point(sample[k]);
      y[k] = data_.bearings[sample[k]];
    }
    std::array<Eigen::Matrix<Scalar, 3, 3>, 4> rotations;
    std::array<Vector3, 4> translations;
    const int count = lambda_twist<Scalar>(X, y, rotations, translations);
    for (int s = 0; s < count; ++s) models[s] = {rotations[s], translations[s]};
    return count;
  }

  ModelScore<Scalar> score(const Model& model, Scalar bound, const SprtTest& sprt) const {
    return data_.msac_bounded(model.R, model.t, tau2_, bound, sprt);
  }

  /// The LO step, iterated least squares with a shrinking threshold (Lebeda, Matas, Chum, BMVC
  /// 2012): LM on the pairs within 3 tau of the model, then on those within 2.33, 1.82 and
  /// sqrt(2) tau of each fit (a factor 1.29 a step), rescored on all pairs with tau; only the
  /// rescoring at tau decides what is kept. Why wider than tau: a pair the model was not fitted
  /// to is predicted with error variance sigma^2 (1 + h), h its leverage, and a P3P pose, fitted
  /// to three pairs, extrapolates to the others with h often above 1, so its pairs within tau
  /// (or sqrt(2) tau, the bound for h <= 1) miss true inliers that the refit, with h below 1
  /// for every pair in it, then predicts well. The last threshold is sqrt(2) tau: for h <= 1 a
  /// true inlier outside the fit is within it about as often as one inside the fit within tau.
  /// A step whose pairs are the previous step's is skipped.
  bool locally_optimise(Model& model, ModelScore<Scalar>& score) const {
    errors_of_last_optimised_ = false;
    if (!shrinking_refit(model)) return false;
    score = data_.msac_of_errors(errors_, tau2_);  // the schedule left the fit's errors in errors_
    last_optimised_ = model;
    errors_of_last_optimised_ = true;
    return true;
  }

  /// The same shrinking refit from the winner when that is not the last LO step's output (a
  /// P3P pose the LO step did not improve on, say), then LM on the inliers at tau until the set
  /// settles (at most three rounds).
  void refine(Model& model) const {
    std::vector<int>& before = inliers_;
    std::vector<int>& after = fitted_on_;
    if (!last_optimised_ || model.R != last_optimised_->R || model.t != last_optimised_->t) {
      shrinking_refit(model);  // leaves the errors of its result in errors_
      data_.within(errors_, tau2_, before);
    } else if (errors_of_last_optimised_) {
      data_.within(errors_, tau2_, before);
    } else {
      data_.inliers_of(model.R, model.t, tau2_, before);
    }
    for (int round = 0; round < 3; ++round) {
      if (!refit(before, model, final_lm_)) return;
      data_.inliers_of(model.R, model.t, tau2_, after);
      if (after == before) return;
      before.swap(after);
    }
  }

 private:
  // The squared threshold factors of the LO schedule: 3 to sqrt(2) in three equal ratios.
  static constexpr std::array<double, 4> kShrinkingFactors2 = {9.0, 5.4514, 3.3019, 2.0};

  /// false when no fit was made (LO off, or fewer than kLocalSampleSize pairs within 3 tau);
  /// a later step with too few pairs ends the schedule with the previous fit. The errors are
  /// computed once per pose, each threshold only selects from them.
  bool shrinking_refit(Model& model) const {
    data_.squared_errors(model.R, model.t, errors_);
    if (local_lm_.max_iterations == 0) return false;
    bool fitted = false;
    std::vector<int>& fitted_on = fitted_on_;
    for (const double factor2 : kShrinkingFactors2) {
      data_.within(errors_, Scalar(factor2) * tau2_, inliers_);
      if (int(inliers_.size()) < kLocalSampleSize) break;
      if (fitted && inliers_ == fitted_on) continue;  // the pairs of the fit just made
      if (!refit(inliers_, model, local_lm_)) break;
      fitted = true;
      fitted_on.swap(inliers_);
      data_.squared_errors(model.R, model.t, errors_);
    }
    return fitted;
  }
  bool refit(const std::vector<int>& indices, Model& model, const PoseRefinementOptions& lm) const {
    data_.gather(indices, points_, pixels_);
    Eigen::Matrix<Scalar, 3, 3> R = model.R;
    Vector3 t = model.t;
    int steps = 0;
    if (!std::isfinite(refine_gathered(points_, pixels_, data_.K, lm, R, t, steps))) return false;
    model = {nearest_rotation<Scalar>(R), t};
    return true;
  }

  const PnPData<Scalar>& data_;
  Scalar tau2_;
  PoseRefinementOptions local_lm_, final_lm_;
  // Scratch reused by every LO step and the final refinement (one estimator per call, never
  // shared between threads): allocating them each time cost about 3 % of a call.
  mutable std::vector<int> inliers_, fitted_on_;
  mutable std::optional<Model> last_optimised_;
  mutable bool errors_of_last_optimised_ = false;  // errors_ are last_optimised_'s
  mutable std::vector<Scalar> points_, pixels_, errors_;
};

}  // namespace detail

template <typename Scalar>
PoseResult<Scalar> solve_pnp_robust(const PointsRef<Scalar>& points_world, const PixelsRef<Scalar>& pixels,
                                    const Intrinsics<Scalar>& intrinsics, const RobustPnPOptions& options) {
  options.check();
  check_pnp_input<Scalar>(points_world, pixels, intrinsics, 4);
  const detail::PnPData<Scalar> data(points_world, pixels, intrinsics);
  const int n = data.n;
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
  if (const char* why = detail::point_spread(data.points.data(), n, false).degeneracy()) return fail(why);

  const detail::RobustPnPEstimator<Scalar> estimator(data, options);
  RansacOptions loop;
  loop.confidence = options.confidence;
  loop.min_iterations = options.min_iterations;
  loop.max_iterations = options.max_iterations;
  loop.min_inliers = options.min_inliers;
  // Off for n < 50: there the MSAC bail-out already stops a bad hypothesis after 8-16 pairs, as
  // the SPRT would, and the SPRT would only add the hypotheses it wrongly rejects.
  loop.sprt = options.sprt && n >= 50;
  loop.local_optimisation = options.local_optimisation;
  std::mt19937_64 rng(options.seed);
  const auto found = ransac(estimator, loop, rng);
  result.iterations = found.iterations;
  if (!found.found) {
    return fail("no pose with at least " + std::to_string(options.min_inliers) + " inliers (best " +
                std::to_string(found.score.inliers) + ")");
  }
  result.pose.cam_from_world = RigidTransform<Scalar>(found.model.R, found.model.t, Scalar(1e-3));
  score_pose<Scalar>(result, points_world, pixels, intrinsics, Scalar(options.inlier_threshold()));
  if (result.num_inliers < options.min_inliers) {
    return fail("the refined pose keeps only " + std::to_string(result.num_inliers) + " inliers");
  }
  result.success = true;
  return result;
}

}  // namespace rigsense::geometry
