// Gaze angles (eq 3-4), their calibration, the gaze ray in the world and the plane hit:
// closed forms, and the whole chain on synthetic eyes (render at a known gaze -> improved IDO ->
// eq 3-4 with calibrated γ, ε -> angle error).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "rigsense/face/detail/eye_synthetic.hpp"
#include "rigsense/face/eye_region.hpp"
#include "rigsense/face/gaze_angles.hpp"
#include "rigsense/face/gaze_calibration.hpp"
#include "rigsense/face/gaze_ray.hpp"
#include "rigsense/face/ido.hpp"
#include "rigsense/face/mutual_gaze.hpp"

#include "angles.hpp"

namespace rigsense::face {
namespace {

using rigsense::testing::kDeg;  // tests/support/angles.hpp

TEST(GazeAngles, Eq34ClosedForm) {
  // Level corners 40 px apart; pupil 6 px right and 2 px down of their midpoint.
  GazeAngleParameters p;
  p.gamma = 2.5, p.epsilon = 3.0;
  const EyeAngles a = gaze_angles({106, 52}, {80, 50}, {120, 50}, p);
  EXPECT_NEAR(a.theta_rad, std::atan(2.5 * 6 / 40.0), 1e-12);
  EXPECT_NEAR(a.phi_rad, std::atan(3.0 * 2 / 40.0), 1e-12);
  // |p - c| cos α and cos β for a tilted corner line: rotate everything by 20 deg.
  const double t = 20 * kDeg;
  auto rot = [&](cv::Point2d q) {
    return cv::Point2d(100 + std::cos(t) * (q.x - 100) - std::sin(t) * (q.y - 50),
                       50 + std::sin(t) * (q.x - 100) + std::cos(t) * (q.y - 50));
  };
  const EyeAngles b = gaze_angles(rot({106, 52}), rot({80, 50}), rot({120, 50}), p);
  EXPECT_NEAR(b.theta_rad, a.theta_rad, 1e-9);
  EXPECT_NEAR(b.phi_rad, a.phi_rad, 1e-9);
  // An eye height H replaces L in φ.
  EXPECT_NEAR(gaze_angles({106, 52}, {80, 50}, {120, 50}, p, 16).phi_rad, std::atan(3.0 * 2 / 16.0), 1e-12);
  EXPECT_THROW(gaze_angles({1, 1}, {5, 5}, {5, 5}), InvalidArgument);
}

TEST(GazeAngles, DirectionRoundTripsAndComposesWithTheHead) {
  for (double theta : {-30.0, 0.0, 12.0}) {
    for (double phi : {-15.0, 0.0, 20.0}) {
      const EyeAngles a{theta * kDeg, phi * kDeg};
      const Eigen::Vector3d d = gaze_direction_in_head(a);
      EXPECT_NEAR(d.norm(), 1, 1e-12);
      const EyeAngles back = eye_angles_from_direction_in_head(d);
      EXPECT_NEAR(back.theta_rad, a.theta_rad, 1e-12);
      EXPECT_NEAR(back.phi_rad, a.phi_rad, 1e-12);
    }
  }
  // A face looking into the camera (head z = -camera z, head y = camera y): θ > 0 must turn the
  // gaze to the camera's +x (the image's right).
  Eigen::Matrix3d cam_from_head;
  cam_from_head << -1, 0, 0, 0, 1, 0, 0, 0, -1;
  const Eigen::Vector3d d = gaze_direction_in_world(cam_from_head, {10 * kDeg, 0});
  EXPECT_GT(d.x(), 0.1);
  EXPECT_LT(d.z(), -0.9);
}

TEST(GazeCalibration, RecoversGammaEpsilonAndBiasesFromExactFixations) {
  GazeAngleParameters truth;
  truth.gamma = 2.3, truth.epsilon = 3.1, truth.theta_bias = 0.05, truth.phi_bias = -0.08;
  std::vector<Eigen::Vector2d> displacements;
  std::vector<EyeAngles> angles;
  for (double u : {-0.2, -0.05, 0.1, 0.18}) {
    for (double v : {-0.1, 0.0, 0.07}) {
      displacements.emplace_back(u, v);
      angles.push_back(eye_angles_from_displacement({u, v}, truth));
    }
  }
  GazeCalibrationOptions options;
  options.fit_biases = true;
  const GazeCalibrationResult fit = calibrate_gaze(displacements, angles, options);
  ASSERT_TRUE(fit.success);
  EXPECT_NEAR(fit.parameters.gamma, truth.gamma, 1e-9);
  EXPECT_NEAR(fit.parameters.epsilon, truth.epsilon, 1e-9);
  EXPECT_NEAR(fit.parameters.theta_bias, truth.theta_bias, 1e-9);
  EXPECT_NEAR(fit.parameters.phi_bias, truth.phi_bias, 1e-9);
  EXPECT_LT(fit.rms_theta_rad, 1e-9);
  // All fixations straight ahead constrain no gain.
  EXPECT_FALSE(calibrate_gaze({{0, 0}, {0, 0}}, {{0, 0}, {0, 0}}).success);
  EXPECT_THROW(calibrate_gaze({{0, 0}}, {}), InvalidArgument);
}

// The offset (drift) correction: the eyes barely turn, and the truth in the estimated head frame
// is a fixed offset plus a noise larger than the eyes' own rotation (a head-pose error), so the
// least-squares gain is not constrained (it comes out <= 0 here), while the offset is.
TEST(GazeCalibration, FitsTheBiasesAloneWhereTheGainsAreNotConstrained) {
  GazeAngleParameters truth;
  truth.gamma = 2.0, truth.epsilon = 2.0, truth.theta_bias = std::tan(-3 * kDeg),
  truth.phi_bias = std::tan(8 * kDeg);
  std::mt19937 rng(7);
  std::normal_distribution<double> pupil(0, 0.01), head_pose_error(0, 4 * kDeg);
  std::vector<Eigen::Vector2d> displacements;
  std::vector<EyeAngles> angles;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d d(pupil(rng), pupil(rng));
    const EyeAngles exact = eye_angles_from_displacement(d, truth);
    displacements.push_back(d);
    // The head-pose error turns against the pupil (a turned face's landmarks lag): the slope of
    // the truth on u is negative although the eye model's gain is 2.
    angles.push_back(
        {exact.theta_rad - 6 * d.x() + head_pose_error(rng), exact.phi_rad + head_pose_error(rng)});
  }
  GazeCalibrationOptions both;
  both.fit_biases = true;
  const GazeCalibrationResult failed = calibrate_gaze(displacements, angles, both);
  EXPECT_FALSE(failed.success);
  EXPECT_NE(failed.message.find("gamma"), std::string::npos) << failed.message;
  EXPECT_NE(failed.message.find("fit_gains = false"), std::string::npos) << failed.message;

  GazeCalibrationOptions offset_only = both;
  offset_only.fit_gains = false;
  offset_only.fixed_gains.gamma = offset_only.fixed_gains.epsilon = 2.0;
  const GazeCalibrationResult fit = calibrate_gaze(displacements, angles, offset_only);
  ASSERT_TRUE(fit.success) << fit.message;
  EXPECT_TRUE(fit.message.empty());
  EXPECT_EQ(fit.parameters.gamma, 2.0);
  EXPECT_EQ(fit.parameters.epsilon, 2.0);
  // The mean of 200 draws of sigma 4 deg: within 1.5 deg (about 5 standard errors).
  EXPECT_NEAR(std::atan(fit.parameters.theta_bias), -3 * kDeg, 1.5 * kDeg);
  EXPECT_NEAR(std::atan(fit.parameters.phi_bias), 8 * kDeg, 1.5 * kDeg);

  // Exact fixations at a fixed gain: the biases to rounding, from a single fixation.
  const EyeAngles one = eye_angles_from_displacement({0.05, -0.02}, truth);
  const GazeCalibrationResult single = calibrate_gaze({{0.05, -0.02}}, {one}, offset_only);
  ASSERT_TRUE(single.success) << single.message;
  EXPECT_NEAR(single.parameters.theta_bias, truth.theta_bias, 1e-12);
  EXPECT_NEAR(single.parameters.phi_bias, truth.phi_bias, 1e-12);

  GazeCalibrationOptions nothing;
  nothing.fit_gains = false;
  EXPECT_THROW(calibrate_gaze(displacements, angles, nothing), InvalidArgument);
  EXPECT_FALSE(calibrate_gaze({}, {}, offset_only).success);
}

// Renders an eye looking at (θ, φ): the iris moves by the eyeball radius times the sines
// (orthographic view of a frontal eye), from a straight-ahead position above the midpoint.
cv::Mat render_gaze(const EyeAngles& a, std::uint64_t seed, detail::SyntheticEye& eye) {
  const double eyeball_radius_px = 24;
  eye.seed = seed;
  eye.iris_radius_px = 11;
  eye.opening_height_px = 26;
  eye.iris_centre_px =
      eye.opening_centre_px + cv::Point2d(0, -2) +
      eyeball_radius_px * cv::Point2d(std::sin(a.theta_rad) * std::cos(a.phi_rad), std::sin(a.phi_rad));
  return eye.render();
}

TEST(Gaze, SyntheticEyesMedianErrorBelowFiveDegrees) {
  detail::SyntheticEye eye;
  ImprovedIdo ido;
  const cv::Rect region = eye_region_from_corners(eye.outer_corner_px(), eye.inner_corner_px());
  auto displacement_of = [&](const EyeAngles& a, std::uint64_t seed) {
    const cv::Mat gray = render_gaze(a, seed, eye);
    const EyeCentreResult pupil = ido.locate(gray, region);
    EXPECT_TRUE(pupil.success);
    return normalised_pupil_displacement(pupil.centre_px, eye.outer_corner_px(), eye.inner_corner_px());
  };
  // Calibration: nine fixations on known targets.
  std::vector<Eigen::Vector2d> displacements;
  std::vector<EyeAngles> targets;
  std::uint64_t seed = 100;
  for (double theta : {-20.0, 0.0, 20.0}) {
    for (double phi : {-10.0, 0.0, 10.0}) {
      targets.push_back({theta * kDeg, phi * kDeg});
      displacements.push_back(displacement_of(targets.back(), ++seed));
    }
  }
  GazeCalibrationOptions options;
  options.fit_biases = true;
  const GazeCalibrationResult fit = calibrate_gaze(displacements, targets, options);
  ASSERT_TRUE(fit.success);
  // Test gazes drawn at random in +-25 deg horizontally, +-12 deg vertically.
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> horizontal(-25, 25), vertical(-12, 12);
  std::vector<double> errors_deg;
  // Mutual gaze through the same chain: a robot head 2, 6, 14 or 20 deg off the true gaze (at
  // 1.5 m, random side), decided with a 10 deg tolerance from the estimated gaze.
  std::uniform_real_distribution<double> roll(0, 2 * M_PI);
  int decisions = 0, correct = 0;
  for (int i = 0; i < 30; ++i) {
    const EyeAngles truth{horizontal(rng) * kDeg, vertical(rng) * kDeg};
    const EyeAngles estimate = eye_angles_from_displacement(displacement_of(truth, 1000 + i), fit.parameters);
    const double c = gaze_direction_in_head(truth).dot(gaze_direction_in_head(estimate));
    errors_deg.push_back(std::acos(std::clamp(c, -1.0, 1.0)) / kDeg);
    const Eigen::Vector3d true_direction = gaze_direction_in_head(truth);
    for (double off_deg : {2.0, 6.0, 14.0, 20.0}) {
      const Eigen::Vector3d side =
          Eigen::AngleAxisd(roll(rng), true_direction) * true_direction.unitOrthogonal();
      const Eigen::Vector3d robot = 1.5 * (Eigen::AngleAxisd(off_deg * kDeg, side) * true_direction);
      const Ray estimated{Eigen::Vector3d::Zero(), gaze_direction_in_head(estimate)};
      ++decisions;
      correct += is_mutual_gaze(estimated, robot, 10.0) == (off_deg < 10);
    }
  }
  RecordProperty("mutual_gaze_correct_share", std::to_string(double(correct) / decisions));
  EXPECT_GE(double(correct) / decisions, 0.95);
  std::nth_element(errors_deg.begin(), errors_deg.begin() + errors_deg.size() / 2, errors_deg.end());
  const double median = errors_deg[errors_deg.size() / 2];
  RecordProperty("median_gaze_error_deg", std::to_string(median));
  EXPECT_LE(median, 5.0);
}

TEST(GazeRay, OriginThroughDepthAndRigAndDirectionFromTheHead) {
  geometry::Intrinsics<double> K;
  K.fx = K.fy = 500, K.cx = 320, K.cy = 240;
  const geometry::PinholeCamera<double> camera(K);
  const auto world_from_cam = geometry::RigidTransform<double>::from_axis_angle(Eigen::Vector3d(0, 0.3, 0),
                                                                                Eigen::Vector3d(1, 2, 0.5));
  const Eigen::Vector3d eye_in_cam(0.1, -0.05, 1.2);
  const Eigen::Vector2d pixel = camera.project(eye_in_cam);
  const Eigen::Matrix3d world_from_head = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const EyeAngles eye{5 * kDeg, -3 * kDeg};
  const auto ray =
      gaze_ray_in_world(camera, world_from_cam, {pixel.x(), pixel.y()}, eye_in_cam.z(), world_from_head, eye);
  ASSERT_TRUE(ray);
  EXPECT_LT((ray->origin_in_world - world_from_cam * eye_in_cam).norm(), 1e-9);
  EXPECT_LT((ray->direction_in_world - world_from_head * gaze_direction_in_head(eye)).norm(), 1e-12);
  EXPECT_FALSE(gaze_ray_in_world(camera, world_from_cam, {pixel.x(), pixel.y()}, 0.0, world_from_head, eye));
  EXPECT_FALSE(gaze_ray_in_world(camera, world_from_cam, {pixel.x(), pixel.y()}, NAN, world_from_head, eye));
}

TEST(GazeRay, HitsATablePlaneAtTheClosedFormPoint) {
  // Table z = 0.7 through three desk points; head at 1.2 m looking down 30 deg along +x.
  const Plane table = Plane::through({0, 0, 0.7}, {1, 0, 0.7}, {0, 1, 0.7});
  const double down = 30 * kDeg;
  const Ray ray{{0, 0, 1.2}, {std::cos(down), 0, -std::sin(down)}};
  const auto hit = intersect_plane(ray, table);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->z(), 0.7, 1e-12);
  EXPECT_NEAR(hit->x(), 0.5 / std::tan(down), 1e-12);
  EXPECT_FALSE(intersect_plane({{0, 0, 1.2}, {1, 0, 0}}, table));  // parallel
  EXPECT_FALSE(intersect_plane({{0, 0, 1.2}, {0, 0, 1}}, table));  // table behind
  EXPECT_THROW(Plane::through({0, 0, 0}, {1, 1, 1}, {2, 2, 2}), InvalidArgument);
  // The head-gaze ray runs along the head's z axis.
  const auto world_from_head = geometry::RigidTransform<double>::from_axis_angle(Eigen::Vector3d(0.2, 0, 0),
                                                                                 Eigen::Vector3d(0, 0, 1.2));
  const Ray head = head_gaze_ray(world_from_head);
  EXPECT_LT((head.direction_in_world - world_from_head.rotation().col(2)).norm(), 1e-12);
}

}  // namespace
}  // namespace rigsense::face
