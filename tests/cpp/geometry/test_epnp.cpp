// EPnP against the truth of the standard synthetic protocol and against OpenCV's SOLVEPNP_EPNP
// (an independent implementation of the same paper) on identical data.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "pnp_peer.hpp"
#include "rigsense/geometry/epnp.hpp"
#include "rigsense/geometry/pnp_synthetic.hpp"
#include "statistics.hpp"

namespace {
using namespace rigsense::geometry;

using rigsense::testing::median;

TEST(EPnP, ExactOnNoiseFreeDataNonPlanarAndPlanar) {
  for (bool planar : {false, true}) {
    for (int n : {4, 5, 6, 10, 50, 200}) {
      for (uint64_t seed = 0; seed < 20; ++seed) {
        SyntheticPnPOptions options;
        options.num_points = n;
        options.planar = planar;
        const auto problem = make_synthetic_pnp(options, 1000 * n + seed);
        const auto result = epnp<double>(problem.points_world, problem.pixels, problem.intrinsics);
        ASSERT_TRUE(result.success) << result.message << " n=" << n << " planar=" << planar;
        EXPECT_LT(rotation_error_deg(result.pose.cam_from_world, problem.cam_from_world), 1e-5)
            << "n=" << n << " seed=" << seed << " planar=" << planar;
        EXPECT_LT(translation_error_percent(result.pose.cam_from_world, problem.cam_from_world), 1e-5);
        EXPECT_LT(result.reprojection_errors_px.maxCoeff(), 1e-5);
      }
    }
  }
}

TEST(EPnP, FloatScalarIsAccurateToSinglePrecision) {
  SyntheticPnPOptions options;
  options.num_points = 50;
  const auto problem = make_synthetic_pnp(options, 7);
  const PnPPoints<float> points = problem.points_world.cast<float>();
  const PnPPixels<float> pixels = problem.pixels.cast<float>();
  const auto result = epnp<float>(points, pixels, problem.intrinsics.cast<float>());
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_LT(rotation_error_deg(result.pose.cam_from_world.cast<double>(), problem.cam_from_world), 0.05);
}

// Same data, same paper: our median errors must not exceed OpenCV's EPNP by more than 5 %
// (at n = 1000 as well: the "no larger error" for n = 20, 100, 1000).
TEST(EPnP, NoLessAccurateThanOpenCVEPnPUnderNoise) {
  for (int n : {6, 20, 100, 1000}) {
    for (double sigma : {1.0, 5.0}) {
      std::vector<double> ours_rot, ours_trans, cv_rot, cv_trans;
      for (uint64_t seed = 0; seed < 400; ++seed) {
        SyntheticPnPOptions options;
        options.num_points = n;
        options.noise_sigma_px = sigma;
        const auto problem = make_synthetic_pnp(options, 77 + seed);
        const auto ours = epnp<double>(problem.points_world, problem.pixels, problem.intrinsics);
        const auto peer = rigsense::testing::opencv_solve_pnp(rigsense::testing::OpenCVPnPInput(problem),
                                                              cv::SOLVEPNP_EPNP);
        const auto ours_pose = ours.success ? ours.pose.cam_from_world : RigidTransformd();
        ours_rot.push_back(rotation_error_deg(ours_pose, problem.cam_from_world));
        ours_trans.push_back(translation_error_percent(ours_pose, problem.cam_from_world));
        cv_rot.push_back(rotation_error_deg(peer, problem.cam_from_world));
        cv_trans.push_back(translation_error_percent(peer, problem.cam_from_world));
      }
      EXPECT_LE(median(ours_rot), 1.05 * median(cv_rot)) << "n=" << n << " sigma=" << sigma;
      EXPECT_LE(median(ours_trans), 1.05 * median(cv_trans)) << "n=" << n << " sigma=" << sigma;
    }
  }
}

// Mean pixel error of `cam_from_world` over the problem's pairs (EPnP's own choice criterion).
double mean_reprojection_px(const SyntheticPnP& problem, const RigidTransformd& cam_from_world) {
  double sum = 0;
  for (int i = 0; i < problem.points_world.rows(); ++i) {
    const Eigen::Vector3d x = cam_from_world * Eigen::Vector3d(problem.points_world.row(i).transpose());
    const Eigen::Vector2d pixel(problem.intrinsics.fx * x.x() / x.z() + problem.intrinsics.cx,
                                problem.intrinsics.fy * x.y() / x.z() + problem.intrinsics.cy);
    sum += (pixel - problem.pixels.row(i).transpose()).norm();
  }
  return sum / double(problem.points_world.rows());
}

// The two implementations differ in where the control points go: each PCA axis's sign is the
// eigen-solver's arbitrary choice, and under noise EPnP's answer depends on it. With the matching
// choice (one of 8) ours reproduces OpenCV's pose; without it the answers differ by about as much
// as either differs from the truth, with the same error distribution (test above). Where no
// choice reproduces it (small n), ours has a smaller reprojection error: it also tries the
// N = 1 solution, which OpenCV leaves out, and picks by that error.
TEST(EPnP, ReproducesOpenCVEPnPWithTheSameControlPoints) {
  for (int n : {6, 20, 100, 1000}) {
    int reproduced = 0, better_fit = 0, differs_by_default = 0;
    const int problems = 25;
    for (uint64_t seed = 0; seed < uint64_t(problems); ++seed) {
      SyntheticPnPOptions options;
      options.num_points = n;
      options.noise_sigma_px = 5.0;
      const auto problem = make_synthetic_pnp(options, 5000 + seed);
      const auto peer =
          rigsense::testing::opencv_solve_pnp(rigsense::testing::OpenCVPnPInput(problem), cv::SOLVEPNP_EPNP);
      double closest_deg = 1e9, closest_percent = 1e9, closest_fit_px = 1e9;
      for (int signs = 0; signs < 8; ++signs) {
        EPnPOptions epnp_options;
        epnp_options.control_point_signs = signs;
        const auto ours =
            epnp<double>(problem.points_world, problem.pixels, problem.intrinsics, epnp_options);
        ASSERT_TRUE(ours.success) << ours.message;
        const double deg = rotation_error_deg(ours.pose.cam_from_world, peer);
        if (signs == 0) differs_by_default += deg > 1e-3;
        if (deg < closest_deg) {
          closest_deg = deg;
          closest_percent = translation_error_percent(ours.pose.cam_from_world, peer);
          closest_fit_px = mean_reprojection_px(problem, ours.pose.cam_from_world);
        }
      }
      if (closest_deg < 1e-6 && closest_percent < 1e-6) {
        ++reproduced;
      } else {
        better_fit += closest_fit_px < mean_reprojection_px(problem, peer);
      }
    }
    EXPECT_EQ(reproduced + better_fit, problems) << "n=" << n;
    EXPECT_GE(reproduced, problems - 5) << "n=" << n;
    EXPECT_GT(differs_by_default, 0) << "n=" << n;  // the placement matters (else the test proves nothing)
    RecordProperty("reproduced_n" + std::to_string(n), reproduced);
  }
}

TEST(EPnP, BadInputThrowsNamingTheArgument) {
  SyntheticPnPOptions options;
  options.num_points = 3;
  const auto three = make_synthetic_pnp(options, 1);
  EXPECT_THROW(epnp<double>(three.points_world, three.pixels, three.intrinsics), rigsense::InvalidArgument);
  options.num_points = 10;
  auto problem = make_synthetic_pnp(options, 2);
  problem.points_world(4, 1) = std::nan("");
  try {
    epnp<double>(problem.points_world, problem.pixels, problem.intrinsics);
    FAIL() << "NaN accepted";
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("points_world"), std::string::npos) << e.what();
  }
  problem = make_synthetic_pnp(options, 2);
  const PnPPixels<double> fewer = problem.pixels.topRows(9);
  EXPECT_THROW(epnp<double>(problem.points_world, fewer, problem.intrinsics), rigsense::InvalidArgument);
}

TEST(EPnP, DegenerateConfigurationsAreFailuresNotPoses) {
  SyntheticPnPOptions options;
  options.num_points = 12;
  auto problem = make_synthetic_pnp(options, 3);
  PnPPoints<double> collinear = problem.points_world;
  for (Eigen::Index i = 0; i < collinear.rows(); ++i)
    collinear.row(i) = double(i) * Eigen::RowVector3d(0.1, 0.2, 0.3);
  EXPECT_FALSE(epnp<double>(collinear, problem.pixels, problem.intrinsics).success);
  PnPPoints<double> coincident = PnPPoints<double>::Constant(12, 3, 0.5);
  EXPECT_FALSE(epnp<double>(coincident, problem.pixels, problem.intrinsics).success);
}

// Pixels of a scene that straddles the camera plane (some points behind it, projected through
// the same pinhole formula): the exact fit leaves points behind the camera, and no pose puts
// them all in front, so the result must be a failure, never a pose reported as good.
TEST(EPnP, PointsBehindTheCameraAreNotReportedAsAGoodPose) {
  for (uint64_t seed = 0; seed < 20; ++seed) {
    SyntheticPnPOptions options;
    options.num_points = 15;
    auto problem = make_synthetic_pnp(options, 500 + seed);
    PnPPoints<double> in_cam = problem.cam_from_world.apply(problem.points_world);
    for (Eigen::Index i = 0; i < 5; ++i) in_cam(i, 2) = -in_cam(i, 2);  // five points behind
    for (Eigen::Index i = 0; i < in_cam.rows(); ++i) {
      problem.pixels(i, 0) = 800 * in_cam(i, 0) / in_cam(i, 2) + 320;
      problem.pixels(i, 1) = 800 * in_cam(i, 1) / in_cam(i, 2) + 240;
    }
    problem.points_world = problem.cam_from_world.inverse().apply(in_cam);
    const auto result = epnp<double>(problem.points_world, problem.pixels, problem.intrinsics);
    EXPECT_FALSE(result.success && result.reprojection_errors_px.maxCoeff() < 1.0) << "seed " << seed;
  }
}

}  // namespace
