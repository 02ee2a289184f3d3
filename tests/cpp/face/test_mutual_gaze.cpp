// Mutual gaze (F1): the single-frame decision against the angle's closed form on random rays,
// and the hysteresis over frames.
#include <gtest/gtest.h>

#include <random>

#include "rigsense/face/mutual_gaze.hpp"

#include "angles.hpp"

namespace rigsense::face {
namespace {

using rigsense::testing::kDeg;  // tests/support/angles.hpp

// A ray from `origin` whose direction makes exactly `angle_deg` with the line to `target`.
Ray ray_at_angle(const Eigen::Vector3d& origin, const Eigen::Vector3d& target, double angle_deg,
                 double roll_rad) {
  const Eigen::Vector3d to_target = (target - origin).normalized();
  Eigen::Vector3d side = to_target.unitOrthogonal();
  side = Eigen::AngleAxisd(roll_rad, to_target) * side;
  return {origin, Eigen::AngleAxisd(angle_deg * kDeg, side) * to_target};
}

TEST(MutualGaze, DecidesCorrectlyAwayFromTheToleranceBoundary) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coordinate(-2, 2), angle(0, 40), roll(0, 2 * M_PI);
  const double tolerance = 10;
  int frames = 0, correct = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d origin(coordinate(rng), coordinate(rng), 1.0),
        robot(coordinate(rng), 3.0, coordinate(rng));
    const double a = angle(rng);
    if (std::abs(a - tolerance) < 1.0) continue;  // the boundary band
    const Ray gaze = ray_at_angle(origin, robot, a, roll(rng));
    EXPECT_NEAR(angle_to_target_rad(gaze, robot) / kDeg, a, 1e-6);
    ++frames;
    correct += is_mutual_gaze(gaze, robot, tolerance) == (a < tolerance);
  }
  EXPECT_GE(double(correct) / frames, 0.95);
  EXPECT_EQ(correct, frames);
}

TEST(MutualGaze, HysteresisHoldsTheStateInsideTheBand) {
  MutualGazeOptions options;
  options.enter_tolerance_deg = 8, options.exit_tolerance_deg = 12, options.frames_to_switch = 2;
  MutualGazeTracker tracker(options);
  const Eigen::Vector3d origin(0, 0, 0), robot(0, 0, 2);
  auto at = [&](double a) { return std::optional<Ray>(ray_at_angle(origin, robot, a, 0.3)); };
  EXPECT_FALSE(tracker.update(at(5), robot));  // one frame is not enough
  EXPECT_TRUE(tracker.update(at(5), robot));
  EXPECT_TRUE(tracker.update(at(10), robot));  // inside the band: stays on
  EXPECT_TRUE(tracker.update(at(11.5), robot));
  EXPECT_TRUE(tracker.update(at(20), robot));  // one frame out: not yet
  EXPECT_TRUE(tracker.update(at(10), robot));  // back in the band resets the count
  EXPECT_TRUE(tracker.update(at(20), robot));
  EXPECT_FALSE(tracker.update(at(20), robot));
  EXPECT_FALSE(tracker.update(at(10), robot));  // the band does not turn it on
  EXPECT_FALSE(tracker.update(std::nullopt, robot));
  EXPECT_NEAR(tracker.last_angle_deg(), 180, 1e-12);
  MutualGazeOptions bad;
  bad.exit_tolerance_deg = 5;
  EXPECT_THROW(MutualGazeTracker{bad}, InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
