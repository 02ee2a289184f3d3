// Lambda Twist P3P (p3p) against independent oracles: OpenCV's cv::solveP3P (SOLVEPNP_P3P, Gao
// et al. 2003, and SOLVEPNP_AP3P, Ke and Roumeliotis 2017), our Grunert solver (p3p_grunert) and
// the truth of the synthetic protocol; near-degenerate and degenerate triples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "pnp_peer.hpp"
#include "rigsense/geometry/p3p.hpp"
#include "rigsense/geometry/pnp_synthetic.hpp"

namespace {
using namespace rigsense::geometry;
using Triple = std::array<Eigen::Vector3d, 3>;

struct P3PProblem {
  Triple X, f;  // world points, bearings (x/z, y/z, 1)
  RigidTransformd truth;
};

P3PProblem synthetic(uint64_t seed) {
  SyntheticPnPOptions options;
  options.num_points = 3;
  const auto problem = make_synthetic_pnp(options, seed);
  P3PProblem out;
  out.truth = problem.cam_from_world;
  for (int i = 0; i < 3; ++i) {
    out.X[i] = problem.points_world.row(i).transpose();
    const Eigen::Vector3d p = out.truth * out.X[i];
    out.f[i] = p / p.z();  // exact bearings (the protocol's pixels are rounded through K)
  }
  return out;
}

// A camera-frame triple given directly, world = camera moved by a random rotation.
P3PProblem from_camera_points(const Triple& cam, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
  P3PProblem out;
  out.truth = RigidTransformd(q.toRotationMatrix(), Eigen::Vector3d(g(rng), g(rng), g(rng)));
  const RigidTransformd world_from_cam = out.truth.inverse();
  for (int i = 0; i < 3; ++i) {
    out.X[i] = world_from_cam * cam[i];
    out.f[i] = cam[i] / cam[i].z();
  }
  return out;
}

double pose_distance(const RigidTransformd& a, const RigidTransformd& b) {
  return rotation_error_deg(a, b) + (a.translation() - b.translation()).norm();
}

double closest(const std::array<RigidTransformd, 4>& poses, int count, const RigidTransformd& target) {
  double best = 1e9;
  for (int s = 0; s < count; ++s) best = std::min(best, pose_distance(poses[s], target));
  return best;
}

double max_reprojection(const RigidTransformd& pose, const P3PProblem& p) {
  double worst = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d c = pose * p.X[i];
    if (!(c.z() > 0)) return 1e9;
    worst = std::max(worst, (c / c.z() - p.f[i]).head<2>().norm());
  }
  return worst;
}

std::vector<RigidTransformd> opencv_p3p(const P3PProblem& p, int flags) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int i = 0; i < 3; ++i) {
    object.emplace_back(p.X[i].x(), p.X[i].y(), p.X[i].z());
    image.emplace_back(p.f[i].x(), p.f[i].y());
  }
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::solveP3P(object, image, K, cv::noArray(), rvecs, tvecs, flags);
  std::vector<RigidTransformd> out;
  for (size_t s = 0; s < rvecs.size(); ++s)
    out.push_back(rigsense::testing::transform_from_rvec(rvecs[s], tvecs[s]));
  return out;
}

TEST(P3PLambdaTwist, RecoversTheTruthOnTheProtocol) {
  int exact = 0;
  for (uint64_t seed = 0; seed < 1000; ++seed) {
    const auto p = synthetic(seed);
    std::array<RigidTransformd, 4> poses;
    const int count = p3p<double>(p.X, p.f, poses);
    ASSERT_LE(count, 4);
    for (int s = 0; s < count; ++s) EXPECT_LT(max_reprojection(poses[s], p), 1e-8) << "seed " << seed;
    exact += closest(poses, count, p.truth) < 1e-8;
  }
  EXPECT_GE(exact, 999);
}

// Every solution an independent solver finds (and that really reprojects) is one of ours.
TEST(P3PLambdaTwist, FindsEverySolutionOpenCVAndGrunertFind) {
  for (const int flags : {int(cv::SOLVEPNP_P3P), int(cv::SOLVEPNP_AP3P)}) {
    int peer_solutions = 0, matched = 0;
    for (uint64_t seed = 0; seed < 500; ++seed) {
      const auto p = synthetic(10000 + seed);
      std::array<RigidTransformd, 4> poses;
      const int count = p3p<double>(p.X, p.f, poses);
      for (const auto& peer : opencv_p3p(p, flags)) {
        if (max_reprojection(peer, p) > 1e-6) continue;  // a peer root that does not reproject
        ++peer_solutions;
        matched += closest(poses, count, peer) < 3e-3;  // OpenCV is accurate to about 1e-4 here
      }
    }
    EXPECT_GE(matched, int(0.995 * peer_solutions))
        << "flags " << flags << ": " << matched << " of " << peer_solutions;
    EXPECT_GT(peer_solutions, 500);
  }
  int grunert_solutions = 0, matched = 0;
  for (uint64_t seed = 0; seed < 500; ++seed) {
    const auto p = synthetic(20000 + seed);
    std::array<RigidTransformd, 4> ours, grunert;
    const int count = p3p<double>(p.X, p.f, ours);
    const int g = p3p_grunert<double>(p.X, p.f, grunert);
    for (int s = 0; s < g; ++s) {
      if (max_reprojection(grunert[s], p) > 1e-6) continue;
      ++grunert_solutions;
      matched += closest(ours, count, grunert[s]) < 1e-4;
    }
  }
  EXPECT_GE(matched, int(0.995 * grunert_solutions)) << matched << " of " << grunert_solutions;
}

// Closed-form case: an equilateral triangle seen head-on from its axis. The truth is exact.
TEST(P3PLambdaTwist, EquilateralTriangleOnTheAxis) {
  Triple cam;
  for (int i = 0; i < 3; ++i) {
    const double angle = 2 * M_PI * i / 3;
    cam[i] = Eigen::Vector3d(std::cos(angle), std::sin(angle), 4);
  }
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const auto p = from_camera_points(cam, seed);
    std::array<RigidTransformd, 4> poses;
    const int count = p3p<double>(p.X, p.f, poses);
    EXPECT_LT(closest(poses, count, p.truth), 1e-8) << "seed " << seed;
  }
}

// Near-degenerate triples still give the truth to a precision that degrades gracefully, and
// every pose returned is a valid rotation that reprojects the three points.
TEST(P3PLambdaTwist, NearDegenerateTriples) {
  struct Case {
    const char* name;
    Triple cam;
    double tolerance;
  };
  const std::vector<Case> cases = {
      // World points almost collinear: the triangle's height is 1/200 of its base (thinner ones,
      // 1/2000, lose the truth here, as Grunert's solver does; docs/geometry-pose.md).
      {"nearly collinear",
       {Eigen::Vector3d(-1, 0, 5), Eigen::Vector3d(1, 0, 5), Eigen::Vector3d(0.3, 1e-2, 5)},
       1e-3},
      // A very narrow field of view: bearings within 0.06 deg of one another, points 1000 away.
      {"narrow view",
       {Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(1, 0, 1000.5), Eigen::Vector3d(0, 1, 999.5)},
       1e-2},
      // Two points at almost the same bearing (0.0006 deg), at different depths.
      {"nearly parallel rays",
       {Eigen::Vector3d(0.5, 0.5, 4), Eigen::Vector3d(1.0, 1.00001, 8), Eigen::Vector3d(-1, 0.3, 6)},
       1e-3},
      // A wide field of view: bearings 150 deg apart.
      {"wide view", {Eigen::Vector3d(-4, 0, 1), Eigen::Vector3d(4, 0.1, 1), Eigen::Vector3d(0, 3, 1)}, 1e-6},
      // The camera centre almost in the plane of the points.
      {"centre near the plane",
       {Eigen::Vector3d(-1, 1e-3, 4), Eigen::Vector3d(1, 1e-3, 5), Eigen::Vector3d(0, 1.2e-3, 6)},
       1e-2},
  };
  for (const Case& c : cases) {
    int found = 0;
    for (uint64_t seed = 0; seed < 50; ++seed) {
      const auto p = from_camera_points(c.cam, seed);
      std::array<RigidTransformd, 4> poses;
      const int count = p3p<double>(p.X, p.f, poses);  // RigidTransform checks each rotation
      for (int s = 0; s < count; ++s) {
        EXPECT_LT(max_reprojection(poses[s], p), 1e-6) << c.name << " seed " << seed;
      }
      found += closest(poses, count, p.truth) < c.tolerance;
    }
    EXPECT_GE(found, 48) << c.name;
  }
}

TEST(P3PLambdaTwist, DegenerateTriplesGiveNoPose) {
  Triple X{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(1, 0, 5), Eigen::Vector3d(2, 0, 5)};
  const Triple f{Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.2, 0, 1), Eigen::Vector3d(0.4, 0, 1)};
  std::array<RigidTransformd, 4> poses;
  EXPECT_EQ(p3p<double>(X, f, poses), 0) << "collinear";
  X[2] = Eigen::Vector3d(2, 1e-15, 5);
  EXPECT_EQ(p3p<double>(X, f, poses), 0) << "collinear to rounding";
  X[2] = X[1];
  EXPECT_EQ(p3p<double>(X, f, poses), 0) << "coincident";
  X[2] = Eigen::Vector3d(0, 1, 5);
  Triple zero = f;
  zero[1].setZero();
  EXPECT_EQ(p3p<double>(X, zero, poses), 0) << "zero bearing";
  zero[1] = Eigen::Vector3d(NAN, 0, 1);
  EXPECT_EQ(p3p<double>(X, zero, poses), 0) << "NaN bearing";
}

TEST(P3PLambdaTwist, FloatScalar) {
  int found = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const auto p = synthetic(30000 + seed);
    std::array<Eigen::Vector3f, 3> X, f;
    for (int i = 0; i < 3; ++i) X[i] = p.X[i].cast<float>(), f[i] = p.f[i].cast<float>();
    std::array<RigidTransform<float>, 4> poses;
    const int count = p3p<float>(X, f, poses);
    double best = 1e9;
    for (int s = 0; s < count; ++s)
      best = std::min(best, rotation_error_deg(poses[s].cast<double>(), p.truth));
    found += best < 0.05;
  }
  EXPECT_GE(found, 196);
}

}  // namespace
