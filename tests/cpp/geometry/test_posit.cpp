// POSIT against the truth (noise-free: its fixed point is the exact perspective pose) and
// against OpenCV's SOLVEPNP_ITERATIVE (the ML pose) under noise, on a 3-D face model.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "pnp_peer.hpp"
#include "rigsense/geometry/pnp_refine.hpp"
#include "rigsense/geometry/posit.hpp"
#include "statistics.hpp"

namespace {
using namespace rigsense::geometry;

// A generic six-landmark head model (nose tip, chin, eye corners, mouth corners), metres.
PnPPoints<double> face_model() {
  PnPPoints<double> model(6, 3);
  model << 0, 0, 0, 0, -0.330, -0.065, -0.225, 0.170, -0.135, 0.225, 0.170, -0.135, -0.150, -0.150, -0.125,
      0.150, -0.150, -0.125;
  return model / 4;  // a child-sized head: ~11 cm between the outer eye corners
}

SyntheticPnP face_problem(uint64_t seed, double sigma_px) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-30.0, 30.0);
  std::normal_distribution<double> noise(0.0, sigma_px);
  SyntheticPnP problem;
  problem.points_world = face_model();
  problem.intrinsics = {800, 800, 320, 240, 0, 640, 480};
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(angle(rng) * M_PI / 180, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(angle(rng) * M_PI / 180, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))  // model y up and facing +z; camera y down
          .toRotationMatrix();
  problem.cam_from_world = RigidTransformd(R, Eigen::Vector3d(0.05, -0.03, 0.6));
  problem.pixels.resize(6, 2);
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d p =
        problem.cam_from_world * Eigen::Vector3d(problem.points_world.row(i).transpose());
    problem.pixels.row(i) << 800 * p.x() / p.z() + 320 + noise(rng), 800 * p.y() / p.z() + 240 + noise(rng);
  }
  problem.is_outlier = PnPMask::Constant(6, false);
  return problem;
}

using rigsense::testing::median;

TEST(Posit, ExactOnNoiseFreeFaceAndGeneralPoints) {
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const auto problem = face_problem(seed, 0.0);
    const auto result = posit<double>(problem.points_world, problem.pixels, problem.intrinsics);
    ASSERT_TRUE(result.success) << result.message;
    EXPECT_LT(rotation_error_deg(result.pose.cam_from_world, problem.cam_from_world), 1e-4) << seed;
    EXPECT_LT(translation_error_percent(result.pose.cam_from_world, problem.cam_from_world), 1e-4) << seed;
    EXPECT_GT(result.iterations, 1);
  }
  SyntheticPnPOptions options;
  options.num_points = 30;
  const auto general = make_synthetic_pnp(options, 3);
  const auto result = posit<double>(general.points_world, general.pixels, general.intrinsics);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_LT(rotation_error_deg(result.pose.cam_from_world, general.cam_from_world), 1e-4);
}

// Under 1 px noise POSIT is within a small factor of the ML pose, and POSIT + refinement is
// the ML pose (OpenCV ITERATIVE's median within 2 %).
TEST(Posit, CloseToOpenCVIterativeAndEqualAfterRefinement) {
  std::vector<double> posit_rot, refined_rot, iterative_rot;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const auto problem = face_problem(100 + seed, 1.0);
    const auto result = posit<double>(problem.points_world, problem.pixels, problem.intrinsics);
    ASSERT_TRUE(result.success) << result.message;
    const auto refined =
        refine_pose<double>(result.pose, problem.points_world, problem.pixels, problem.intrinsics);
    ASSERT_TRUE(refined.success) << refined.message;
    const auto peer = rigsense::testing::opencv_solve_pnp(rigsense::testing::OpenCVPnPInput(problem),
                                                          cv::SOLVEPNP_ITERATIVE);
    posit_rot.push_back(rotation_error_deg(result.pose.cam_from_world, problem.cam_from_world));
    refined_rot.push_back(rotation_error_deg(refined.pose.cam_from_world, problem.cam_from_world));
    iterative_rot.push_back(rotation_error_deg(peer, problem.cam_from_world));
  }
  EXPECT_LT(median(posit_rot), 3.0 * median(iterative_rot));
  EXPECT_LT(median(refined_rot), 1.02 * median(iterative_rot));
}

TEST(Posit, FloatScalar) {
  const auto problem = face_problem(5, 0.0);
  const PnPPoints<float> model = problem.points_world.cast<float>();
  const PnPPixels<float> pixels = problem.pixels.cast<float>();
  const auto result = posit<float>(model, pixels, problem.intrinsics.cast<float>());
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_LT(rotation_error_deg(result.pose.cam_from_world.cast<double>(), problem.cam_from_world), 0.05);
}

TEST(Posit, CoplanarModelOrTooFewPointsIsRefused) {
  auto problem = face_problem(1, 0.0);
  PnPPoints<double> flat = problem.points_world;
  flat.col(2).setZero();
  const auto result = posit<double>(flat, problem.pixels, problem.intrinsics);
  EXPECT_FALSE(result.success);
  EXPECT_NE(result.message.find("coplanar"), std::string::npos) << result.message;
  const PnPPoints<double> three = problem.points_world.topRows(3);
  const PnPPixels<double> three_px = problem.pixels.topRows(3);
  EXPECT_THROW(posit<double>(three, three_px, problem.intrinsics), rigsense::InvalidArgument);
  problem.pixels(2, 0) = std::nan("");
  EXPECT_THROW(posit<double>(problem.points_world, problem.pixels, problem.intrinsics),
               rigsense::InvalidArgument);
}

}  // namespace
