// P3P, LM refinement, robust PnP and EPnP with resampling on the standard synthetic protocol,
// against the truth and against OpenCV (SOLVEPNP_ITERATIVE: the ML pose; solvePnPRansac
// USAC_DEFAULT) on identical data.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "pnp_peer.hpp"
#include "rigsense/geometry/p3p.hpp"
#include "rigsense/geometry/pnp_refine.hpp"
#include "rigsense/geometry/pnp_resampled.hpp"
#include "rigsense/geometry/pnp_robust.hpp"
#include "statistics.hpp"

namespace {
using namespace rigsense::geometry;
using rigsense::testing::OpenCVPnPInput;

using rigsense::testing::median;

SyntheticPnP problem_of(int n, double sigma, double outliers, uint64_t seed) {
  SyntheticPnPOptions options;
  options.num_points = n;
  options.noise_sigma_px = sigma;
  options.outlier_fraction = outliers;
  return make_synthetic_pnp(options, seed);
}

bool good(const RigidTransformd& estimate, const RigidTransformd& truth) {
  return rotation_error_deg(estimate, truth) < 1.0 && translation_error_percent(estimate, truth) < 5.0;
}

TEST(P3P, OneOfTheSolutionsIsTheTruth) {
  int solved = 0;
  for (uint64_t seed = 0; seed < 500; ++seed) {
    const auto problem = problem_of(3, 0.0, 0.0, seed);
    std::array<Eigen::Vector3d, 3> X, f;
    for (int i = 0; i < 3; ++i) {
      X[i] = problem.points_world.row(i).transpose();
      f[i] = Eigen::Vector3d((problem.pixels(i, 0) - 320) / 800, (problem.pixels(i, 1) - 240) / 800, 1);
    }
    std::array<RigidTransformd, 4> poses;
    const int count = p3p<double>(X, f, poses);
    EXPECT_LE(count, 4);
    double best = 1e9;
    for (int s = 0; s < count; ++s)
      best = std::min(best, rotation_error_deg(poses[s], problem.cam_from_world));
    solved += best < 1e-6;
  }
  EXPECT_GE(solved, 498) << "P3P lost the true solution too often";
}

TEST(P3P, DegenerateTriplesGiveNoPose) {
  std::array<Eigen::Vector3d, 3> X{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(1, 0, 5),
                                   Eigen::Vector3d(2, 0, 5)};
  std::array<Eigen::Vector3d, 3> f{Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.2, 0, 1),
                                   Eigen::Vector3d(0.4, 0, 1)};
  std::array<RigidTransformd, 4> poses;
  EXPECT_EQ(p3p<double>(X, f, poses), 0);
  X[2] = X[1];
  EXPECT_EQ(p3p<double>(X, f, poses), 0);
}

// The goal: EPnP + refinement within 2 % of ITERATIVE's median rotation error.
TEST(PoseRefinement, EPnPPlusRefinementReachesOpenCVIterative) {
  for (int n : {6, 20, 100}) {
    std::vector<double> ours, iterative, epnp_only;
    for (uint64_t seed = 0; seed < 200; ++seed) {
      const auto problem = problem_of(n, 2.0, 0.0, 3000 + seed);
      const auto initial = epnp<double>(problem.points_world, problem.pixels, problem.intrinsics);
      ASSERT_TRUE(initial.success) << initial.message;
      const auto refined =
          refine_pose<double>(initial.pose, problem.points_world, problem.pixels, problem.intrinsics);
      ASSERT_TRUE(refined.success) << refined.message;
      ours.push_back(rotation_error_deg(refined.pose.cam_from_world, problem.cam_from_world));
      epnp_only.push_back(rotation_error_deg(initial.pose.cam_from_world, problem.cam_from_world));
      iterative.push_back(rotation_error_deg(
          rigsense::testing::opencv_solve_pnp(OpenCVPnPInput(problem), cv::SOLVEPNP_ITERATIVE),
          problem.cam_from_world));
    }
    EXPECT_LE(median(ours), 1.02 * median(iterative)) << "n=" << n;
    EXPECT_LE(median(ours), median(epnp_only)) << "n=" << n;
  }
}

TEST(PoseRefinement, MaskAndRobustLossIgnoreOutliers) {
  const auto problem = problem_of(40, 1.0, 0.25, 11);
  const Pose<double> truth{problem.cam_from_world};
  const PnPMask clean = problem.is_outlier.array() == false;
  const auto masked =
      refine_pose<double>(truth, problem.points_world, problem.pixels, problem.intrinsics, {}, clean);
  ASSERT_TRUE(masked.success);
  EXPECT_LT(rotation_error_deg(masked.pose.cam_from_world, problem.cam_from_world), 0.5);
  EXPECT_EQ(masked.num_inliers, int(clean.count()));
  PoseRefinementOptions cauchy;
  cauchy.loss = RobustLoss::cauchy;
  cauchy.loss_scale_px = 2.0;
  const auto robust =
      refine_pose<double>(truth, problem.points_world, problem.pixels, problem.intrinsics, cauchy);
  ASSERT_TRUE(robust.success);
  EXPECT_LT(rotation_error_deg(robust.pose.cam_from_world, problem.cam_from_world), 0.5);
  const auto plain = refine_pose<double>(truth, problem.points_world, problem.pixels, problem.intrinsics);
  EXPECT_GT(rotation_error_deg(plain.pose.cam_from_world, problem.cam_from_world),
            rotation_error_deg(robust.pose.cam_from_world, problem.cam_from_world));
}

// The goal: >= 99.5 % success (rotation < 1 deg, translation < 5 %) at 50 % outliers.
TEST(RobustPnP, SucceedsAtFiftyPercentOutliers) {
  for (int n : {20, 100}) {
    int successes = 0, peer_successes = 0;
    const int trials = 200;
    for (int trial = 0; trial < trials; ++trial) {
      const auto problem = problem_of(n, 1.0, 0.5, 7000 + trial);
      RobustPnPOptions options;
      options.seed = trial;
      const auto result =
          solve_pnp_robust<double>(problem.points_world, problem.pixels, problem.intrinsics, options);
      successes += result.success && good(result.pose.cam_from_world, problem.cam_from_world);
      RigidTransformd peer;
      peer_successes += rigsense::testing::opencv_solve_pnp_usac(OpenCVPnPInput(problem), 8.0, peer) &&
                        good(peer, problem.cam_from_world);
      if (result.success) {
        // Planted outliers that happen to reproject within the threshold are fine; most are caught.
        int caught = 0;
        for (int i = 0; i < n; ++i) caught += problem.is_outlier(i) && !result.inlier_mask(i);
        EXPECT_GE(caught, int(0.8 * problem.is_outlier.count()));
      }
    }
    EXPECT_GE(successes, int(0.995 * trials)) << "n=" << n << " (OpenCV USAC: " << peer_successes << ")";
  }
}

// tau from the noise: the chi-square (2 dof) quantile, checked against the tabulated 9.2103 at
// 99 % and 5.9915 at 95 % (Hartley and Zisserman 2004, Table 4.2).
TEST(RobustPnP, ThresholdFromTheNoiseIsTheChiSquareQuantile) {
  RobustPnPOptions options;
  EXPECT_EQ(options.inlier_threshold(), options.threshold_px);  // noise unknown
  options.noise_sigma_px = 5;
  EXPECT_NEAR(options.inlier_threshold(), 5 * std::sqrt(9.2103), 1e-3);
  options.inlier_probability = 0.95;
  EXPECT_NEAR(options.inlier_threshold(), 5 * std::sqrt(5.9915), 1e-3);
  options.noise_sigma_px = -1;
  EXPECT_THROW(options.check(), rigsense::InvalidArgument);
  options.noise_sigma_px = 1;
  options.inlier_probability = 1;
  EXPECT_THROW(options.check(), rigsense::InvalidArgument);
}

// At 5 px noise an 8 px threshold cuts about 28 % of the true inliers (exp(-64 / 50)); the pose
// fitted to the rest is less accurate. Telling the solver the noise keeps them, the accuracy of
// LM on all pairs (the ML estimate; no outliers here) is recovered.
TEST(RobustPnP, KnownNoiseKeepsTheNoisyInliers) {
  int fixed_successes = 0, noise_successes = 0, all_inliers = 0;
  const int trials = 100;
  for (int trial = 0; trial < trials; ++trial) {
    const auto problem = problem_of(20, 5.0, 0.0, 8000 + trial);
    RobustPnPOptions options;
    options.seed = trial;
    const auto fixed =
        solve_pnp_robust<double>(problem.points_world, problem.pixels, problem.intrinsics, options);
    options.noise_sigma_px = 5;
    const auto known =
        solve_pnp_robust<double>(problem.points_world, problem.pixels, problem.intrinsics, options);
    fixed_successes += fixed.success && good(fixed.pose.cam_from_world, problem.cam_from_world);
    noise_successes += known.success && good(known.pose.cam_from_world, problem.cam_from_world);
    all_inliers += known.success && known.num_inliers == 20;
  }
  EXPECT_GE(all_inliers, int(0.8 * trials));  // 0.99^20 = 82 % at the truth
  EXPECT_GT(noise_successes, fixed_successes + trials / 10);
}

TEST(RobustPnP, SeededAndDeterministic) {
  const auto problem = problem_of(50, 1.0, 0.4, 5);
  RobustPnPOptions options;
  options.seed = 42;
  const auto a = solve_pnp_robust<double>(problem.points_world, problem.pixels, problem.intrinsics, options);
  const auto b = solve_pnp_robust<double>(problem.points_world, problem.pixels, problem.intrinsics, options);
  ASSERT_TRUE(a.success && b.success);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.pose.R(), b.pose.R());
  EXPECT_EQ(a.inlier_mask, b.inlier_mask);
}

TEST(RobustPnP, DegenerateOrHopelessInputIsAFailure) {
  auto problem = problem_of(20, 0.0, 0.0, 9);
  PnPPoints<double> collinear = problem.points_world;
  for (int i = 0; i < 20; ++i) collinear.row(i) = double(i) * Eigen::RowVector3d(0.1, -0.1, 0.05);
  const auto line = solve_pnp_robust<double>(collinear, problem.pixels, problem.intrinsics);
  EXPECT_FALSE(line.success);
  EXPECT_EQ(line.inlier_mask.size(), 20);
  const auto noise = problem_of(20, 0.0, 0.95, 10);  // 19 of 20 pixels random
  const auto hopeless = solve_pnp_robust<double>(noise.points_world, noise.pixels, noise.intrinsics);
  EXPECT_FALSE(hopeless.success && !good(hopeless.pose.cam_from_world, noise.cam_from_world));
  RobustPnPOptions bad;
  bad.confidence = 1.5;
  EXPECT_THROW(solve_pnp_robust<double>(problem.points_world, problem.pixels, problem.intrinsics, bad),
               rigsense::InvalidArgument);
}

TEST(ResampledPnP, ExactWithoutOutliersAndFollowsTheReportsStopRule) {
  const auto clean = problem_of(20, 0.5, 0.0, 21);
  const auto result = solve_pnp_resampled<double>(clean.points_world, clean.pixels, clean.intrinsics);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.iterations, 1);  // EPnP on all pairs already meets the stop rule
  EXPECT_TRUE(good(result.pose.cam_from_world, clean.cam_from_world));
  for (uint64_t seed = 0; seed < 30; ++seed) {
    const auto problem = problem_of(20, 1.0, 0.3, 400 + seed);
    ResampledPnPOptions options;
    options.seed = seed;
    const auto r =
        solve_pnp_resampled<double>(problem.points_world, problem.pixels, problem.intrinsics, options);
    EXPECT_LE(r.iterations, options.max_loops);
    // success <=> the last pose has at most 40 % of the pairs above the threshold.
    EXPECT_EQ(r.success, 20 - r.num_inliers <= 8) << r.message;
  }
}

// The documented weakness, measured: at 50 % outliers the stop rule (<= 40 % outliers) cannot
// be met by the true pose, so the mode essentially never succeeds.
TEST(ResampledPnP, FailsAtFiftyPercentOutliersAsDocumented) {
  int good_and_successful = 0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const auto problem = problem_of(20, 1.0, 0.5, 900 + seed);
    ResampledPnPOptions options;
    options.seed = seed;
    const auto r =
        solve_pnp_resampled<double>(problem.points_world, problem.pixels, problem.intrinsics, options);
    good_and_successful += r.success && good(r.pose.cam_from_world, problem.cam_from_world);
  }
  EXPECT_LE(good_and_successful, 5);
}

TEST(RobustPnP, FloatScalar) {
  const auto problem = problem_of(30, 1.0, 0.3, 31);
  const PnPPoints<float> points = problem.points_world.cast<float>();
  const PnPPixels<float> pixels = problem.pixels.cast<float>();
  const auto result = solve_pnp_robust<float>(points, pixels, problem.intrinsics.cast<float>());
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_TRUE(good(result.pose.cam_from_world.cast<double>(), problem.cam_from_world));
}

}  // namespace
