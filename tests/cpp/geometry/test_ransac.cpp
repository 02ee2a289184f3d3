// The robust-estimation loop (ransac.hpp) on its own, against a mock estimator: a 2-D line
// through points of which a known set are outliers (as PoseLib tests its ransac<Solver>). The
// mock records what the loop asked of it, so each test checks one duty of the loop: finding the
// inliers, the stopping rule, the SPRT, the LO step, the final refinement, the seed.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "rigsense/geometry/ransac.hpp"

namespace {
using namespace rigsense::geometry;

/// Points on the line y = 0.5 x + 1 (x in [-10, 10], Gaussian noise `sigma` across it) and
/// outliers uniform in [-10, 10]^2 but at least 1 from the line, so the truth is unambiguous.
struct LineData {
  std::vector<Eigen::Vector2d> points;
  std::vector<bool> is_inlier;
  int num_inliers = 0;
};

LineData make_line_data(int n, double inlier_ratio, double sigma, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coordinate(-10, 10);
  std::normal_distribution<double> noise(0, 1);
  const Eigen::Vector2d normal = Eigen::Vector2d(0.5, -1).normalized();  // of 0.5 x - y + 1 = 0
  const double offset = 1 / Eigen::Vector2d(0.5, -1).norm();
  LineData data;
  const int inliers = int(std::lround(inlier_ratio * n));
  for (int i = 0; i < n; ++i) {
    const bool inlier = i < inliers;
    Eigen::Vector2d p;
    if (inlier) {
      const double x = coordinate(rng);
      p = Eigen::Vector2d(x, 0.5 * x + 1) + sigma * noise(rng) * normal;
    } else {
      do p = Eigen::Vector2d(coordinate(rng), coordinate(rng));
      while (std::abs(normal.dot(p) + offset) < 1);
    }
    data.points.push_back(p);
    data.is_inlier.push_back(inlier);
  }
  // Shuffled, so the inliers are not the first indices.
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  LineData shuffled;
  for (int i : order) {
    shuffled.points.push_back(data.points[i]);
    shuffled.is_inlier.push_back(data.is_inlier[i]);
  }
  shuffled.num_inliers = inliers;
  return shuffled;
}

/// A line n . x + c = 0 with |n| = 1.
struct Line {
  Eigen::Vector2d normal = Eigen::Vector2d::UnitY();
  double offset = 0;
  double distance(const Eigen::Vector2d& p) const { return normal.dot(p) + offset; }
};

/// The total-least-squares line through `indices` (the smallest principal axis of their scatter).
Line fit_line(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& indices) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i : indices) mean += points[i];
  mean /= double(indices.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (int i : indices) scatter += (points[i] - mean) * (points[i] - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(scatter);
  Line line;
  line.normal = eigen.eigenvectors().col(0);
  line.offset = -line.normal.dot(mean);
  return line;
}

/// MSAC line estimator: samples of 2 points, score sum min(d^2, tau^2), stopped after any point
/// once the partial cost reaches the bound or the SPRT rejects (as robust PnP's scoring does,
/// there once a block of 8 pairs), LO and refine the TLS fit on the inliers. It records what
/// the loop asked.
class LineEstimator {
 public:
  using Model = Line;
  using Cost = double;
  static constexpr int kSampleSize = 2;
  static constexpr int kMaxModels = 1;
  static constexpr int kLocalSampleSize = 2;

  LineEstimator(const LineData& data, double tau) : data_(data), tau2_(tau * tau) {}

  int num_data() const { return int(data_.points.size()); }
  double max_cost() const { return num_data() * tau2_; }
  double model_time() const { return 10; }
  double models_per_sample() const { return 1; }

  int generate(const std::array<int, 2>& sample, std::array<Line, 1>& models) const {
    ++samples;
    const Eigen::Vector2d d = data_.points[sample[1]] - data_.points[sample[0]];
    if (d.norm() == 0) return 0;
    models[0].normal = Eigen::Vector2d(-d.y(), d.x()).normalized();
    models[0].offset = -models[0].normal.dot(data_.points[sample[0]]);
    return 1;
  }

  ModelScore<double> score(const Line& line, double bound, const SprtTest& sprt) const {
    ModelScore<double> out;
    double cost = 0;
    for (int i = 0; i < num_data(); ++i) {
      const double d2 = std::pow(line.distance(data_.points[i]), 2);
      out.inliers += d2 < tau2_;
      cost += std::min(d2, tau2_);
      out.checked = i + 1;
      if (cost >= bound) break;
      if (sprt.rejects(out.inliers, out.checked)) {
        out.sprt_rejected = true;
        rejected_inlier_counts.push_back(int(inliers_of(line).size()));
        return out;
      }
    }
    out.cost = cost;
    return out;
  }

  bool locally_optimise(Line& line, ModelScore<double>& score) const {
    const std::vector<int> inliers = inliers_of(line);
    optimised_counts.push_back(int(inliers.size()));
    if (inliers.size() < 2) return false;
    line = fit_line(data_.points, inliers);
    score = this->score(line, max_cost(), SprtTest(1, 1));
    optimised_gains.push_back(score.inliers - int(inliers.size()));
    return true;
  }

  void refine(Line& line) const {
    ++refinements;
    line = fit_line(data_.points, inliers_of(line));
  }

  std::vector<int> inliers_of(const Line& line) const {
    std::vector<int> out;
    for (int i = 0; i < num_data(); ++i)
      if (std::pow(line.distance(data_.points[i]), 2) < tau2_) out.push_back(i);
    return out;
  }

  // What the loop asked (mutable: the loop holds the estimator as const).
  mutable int samples = 0, refinements = 0;
  mutable std::vector<int> optimised_counts;        ///< the inlier count of each model handed to LO
  mutable std::vector<int> optimised_gains;         ///< the inliers LO added to it
  mutable std::vector<int> rejected_inlier_counts;  ///< of each model the SPRT rejected, on all data

 private:
  const LineData& data_;
  double tau2_;
};

TEST(Ransac, FindsExactlyTheKnownInliersOfALine) {
  for (double ratio : {0.3, 0.5, 0.8}) {
    const LineData data = make_line_data(200, ratio, 0.01, 7);
    const LineEstimator estimator(data, 0.05);
    std::mt19937_64 rng(1);
    const auto result = ransac(estimator, RansacOptions{}, rng);
    ASSERT_TRUE(result.found) << ratio;
    const std::vector<int> inliers = estimator.inliers_of(result.model);
    EXPECT_EQ(int(inliers.size()), data.num_inliers) << ratio;
    for (int i : inliers) EXPECT_TRUE(data.is_inlier[i]) << ratio;
    EXPECT_NEAR(std::abs(result.model.normal.dot(Eigen::Vector2d(0.5, -1).normalized())), 1, 1e-4);
    EXPECT_EQ(estimator.refinements, 1);  // the winner, once
  }
}

TEST(Ransac, StopsAfterTheNumberOfSamplesTheFormulaGives) {
  // Noise-free inliers: every clean sample gives the exact line with all the inliers, every other
  // sample fewer, so after the first clean sample the best inlier ratio is exactly w and the loop
  // must stop at k = ceil(log(1 - confidence) / log(1 - w^2)) samples.
  for (double ratio : {0.4, 0.6, 0.9}) {
    const LineData data = make_line_data(100, ratio, 0.0, 11);
    const LineEstimator estimator(data, 0.05);
    RansacOptions options;
    options.min_iterations = 0;
    options.sprt = false;  // its pass probability would enter the formula
    options.local_optimisation = false;
    options.confidence = 0.999;
    std::mt19937_64 rng(3);
    const auto result = ransac(estimator, options, rng);
    ASSERT_TRUE(result.found);
    ASSERT_EQ(result.score.inliers, data.num_inliers);
    const double w = double(data.num_inliers) / 100;
    const int expected = int(std::ceil(std::log(1 - options.confidence) / std::log(1 - w * w)));
    EXPECT_EQ(result.iterations, expected) << ratio;
    EXPECT_EQ(estimator.samples, expected) << ratio;
    EXPECT_EQ(result.iterations, ransac_iterations_needed(w, 2, options.confidence, options.max_iterations));
  }
}

TEST(Ransac, IterationLimitsBoundTheSampleCount) {
  const LineData data = make_line_data(100, 0.9, 0.0, 11);
  const LineEstimator estimator(data, 0.05);
  RansacOptions options;
  options.min_iterations = 50;  // more than the formula's 4
  std::mt19937_64 rng(3);
  EXPECT_EQ(ransac(estimator, options, rng).iterations, 50);
  const LineData hard = make_line_data(100, 0.1, 0.0, 11);  // needs about 900 samples
  const LineEstimator hard_estimator(hard, 0.05);
  options.min_iterations = 0;
  options.max_iterations = 40;
  EXPECT_EQ(ransac(hard_estimator, options, rng).iterations, 40);
}

TEST(Ransac, SprtRejectsBadModelsAndKeepsGoodOnes) {
  const LineData data = make_line_data(1000, 0.5, 0.01, 5);
  LineEstimator with(data, 0.05), without(data, 0.05);
  RansacOptions options;
  options.min_iterations = 200;  // enough models to count
  std::mt19937_64 rng_with(9), rng_without(9);
  const auto a = ransac(with, options, rng_with);
  options.sprt = false;
  const auto b = ransac(without, options, rng_without);
  ASSERT_TRUE(a.found && b.found);
  EXPECT_EQ(with.inliers_of(a.model), without.inliers_of(b.model));
  EXPECT_EQ(b.sprt_rejections, 0);
  EXPECT_EQ(a.sprt_rejections, int(with.rejected_inlier_counts.size()));
  EXPECT_GT(a.sprt_rejections, a.models_scored / 4);
  // What it rejects is bad: on all the data, far fewer inliers than the line's 500 (a model
  // with the inlier ratio of the best is rejected with probability at most 1/A).
  int good_rejected = 0;
  for (int count : with.rejected_inlier_counts) good_rejected += count > 400;
  EXPECT_LE(good_rejected, 2);
}

TEST(Ransac, LocalOptimisationRunsOnEachNewInlierMaximumAndImprovesTheModel) {
  // Noisy inliers: a minimal sample's line misses some inliers, the fit on its inliers finds more.
  const LineData data = make_line_data(300, 0.5, 0.02, 13);
  LineEstimator estimator(data, 0.05);
  std::mt19937_64 rng(2);
  const auto result = ransac(estimator, RansacOptions{}, rng);
  ASSERT_TRUE(result.found);
  EXPECT_GE(result.local_optimisations, 1);
  EXPECT_EQ(result.local_optimisations, int(estimator.optimised_counts.size()));
  EXPECT_GE(result.local_improvements, 1);
  ASSERT_FALSE(estimator.optimised_gains.empty());
  EXPECT_GT(*std::max_element(estimator.optimised_gains.begin(), estimator.optimised_gains.end()), 0);
  // The answer has (nearly) all 150 inliers: tau = 2.5 sigma keeps 98.8 % of them.
  EXPECT_GE(result.score.inliers, 145);
  // Only on a new maximum of the inlier count: the counts it was handed strictly increase.
  for (size_t k = 1; k < estimator.optimised_counts.size(); ++k)
    EXPECT_GT(estimator.optimised_counts[k], estimator.optimised_counts[k - 1]);

  LineEstimator plain(data, 0.05);
  RansacOptions off;
  off.local_optimisation = false;
  std::mt19937_64 rng_off(2);
  const auto without = ransac(plain, off, rng_off);
  EXPECT_EQ(without.local_optimisations, 0);
  EXPECT_TRUE(plain.optimised_counts.empty());
}

TEST(Ransac, LocalOptimisationCanLiftAModelToMinInliers) {
  // Noisy inliers and min_inliers close to their count: the lines through two points fall short
  // of it, their LO refit does not. LO runs from kLocalSampleSize inliers, not from min_inliers.
  const LineData data = make_line_data(100, 0.5, 0.02, 23);
  RansacOptions options;
  // Of the 50 inliers (tau = 2.5 sigma keeps 98.8 % of them) the best line through two points
  // of this set has 48, the TLS refit of its inliers 49: with LO gated on min_inliers, as it
  // was, the loop would never refit and find nothing.
  options.min_inliers = 49;
  LineEstimator with(data, 0.05), without(data, 0.05);
  std::mt19937_64 rng_with(6), rng_without(6);
  const auto lifted = ransac(with, options, rng_with);
  options.local_optimisation = false;
  const auto plain = ransac(without, options, rng_without);
  EXPECT_LT(plain.score.inliers, 49);
  EXPECT_FALSE(plain.found);
  ASSERT_TRUE(lifted.found);
  EXPECT_GE(lifted.score.inliers, 49);
  EXPECT_LT(with.optimised_counts.front(), 49);  // the first LO started below min_inliers
}

TEST(Ransac, TooFewInliersIsNoAnswerAndNoRefinement) {
  const LineData data = make_line_data(100, 0.3, 0.0, 17);
  LineEstimator estimator(data, 0.05);
  RansacOptions options;
  options.min_inliers = 31;  // one more than the line has
  std::mt19937_64 rng(4);
  const auto result = ransac(estimator, options, rng);
  EXPECT_FALSE(result.found);
  EXPECT_EQ(result.score.inliers, 30);
  EXPECT_EQ(estimator.refinements, 0);
}

TEST(Ransac, SameSeedSameAnswer) {
  const LineData data = make_line_data(200, 0.4, 0.02, 19);
  const LineEstimator estimator(data, 0.05);
  std::mt19937_64 a(123), b(123);
  const auto first = ransac(estimator, RansacOptions{}, a);
  const auto second = ransac(estimator, RansacOptions{}, b);
  EXPECT_EQ(first.iterations, second.iterations);
  EXPECT_EQ(first.model.normal, second.model.normal);
  EXPECT_EQ(first.model.offset, second.model.offset);
}

}  // namespace
