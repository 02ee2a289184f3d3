// Keypoint lifting against depth images rendered from known 3-D joints: each joint a sphere of its
// documented offset radius (so the joint centre is exactly one radius behind the surface seen along
// the ray through it), a torso plane and a far background plane, ray-traced per pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rigsense/body/lift_keypoints.hpp"
#include "rigsense/core/errors.hpp"

using namespace rigsense::body;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const Eigen::Matrix3d kK = (Eigen::Matrix3d() << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1).finished();

struct Sphere {
  Eigen::Vector3d centre;
  double radius;
};

/// Depth (z, metres) of the nearest surface along each pixel's ray: spheres, an optional torso
/// rectangle at z = torso_z spanning [x0, x1] x [y0, y1] in metres, a background plane at z = far.
cv::Mat render(const std::vector<Sphere>& spheres, double far, double torso_z = kNaN,
               Eigen::Vector4d torso = Eigen::Vector4d::Zero()) {
  cv::Mat depth(480, 640, CV_32FC1);
  const Eigen::Matrix3d K_inv = kK.inverse();
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const Eigen::Vector3d ray = K_inv * Eigen::Vector3d(u, v, 1);  // z = 1
      double t = far;
      if (std::isfinite(torso_z)) {
        const Eigen::Vector3d p = torso_z * ray;
        if (p.x() >= torso(0) && p.x() <= torso(1) && p.y() >= torso(2) && p.y() <= torso(3))
          t = std::min(t, torso_z);
      }
      for (const Sphere& s : spheres) {  // |t ray - c|^2 = r^2, nearest root
        const double a = ray.squaredNorm(), b = -2 * ray.dot(s.centre),
                     c = s.centre.squaredNorm() - s.radius * s.radius;
        const double disc = b * b - 4 * a * c;
        if (disc >= 0) t = std::min(t, (-b - std::sqrt(disc)) / (2 * a));
      }
      depth.at<float>(v, u) = float(t);
    }
  return depth;
}

Eigen::Vector2d project(const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = kK * p;
  return q.head<2>() / q.z();
}

// COCO's 17: 5/6 shoulders, 7/8 elbows, 9/10 wrists, 11/12 hips, 13/14 knees, 15/16 ankles.
struct Scene {
  std::vector<Eigen::Vector3d> joints;  // 17, NaN where the joint is not drawn
  std::vector<Sphere> spheres;
  KeypointsXyc keypoints;
};

Scene seated_person(bool wrist_in_front) {
  Scene s;
  const std::vector<double> offsets = pose_depth_offsets_m(17);
  s.joints.assign(17, Eigen::Vector3d::Constant(kNaN));
  s.joints[5] = {0.18, -0.35, 2.25};
  s.joints[6] = {-0.18, -0.35, 2.25};
  s.joints[7] = {0.30, -0.10, 2.20};
  s.joints[8] = {-0.30, -0.10, 2.20};
  s.joints[9] = wrist_in_front ? Eigen::Vector3d(0.15, -0.05, 1.95) : Eigen::Vector3d(0.40, 0.10, 2.00);
  s.joints[10] = {-0.42, 0.12, 2.05};
  s.joints[11] = {0.12, 0.15, 2.27};
  s.joints[12] = {-0.12, 0.15, 2.27};
  s.keypoints.setConstant(17, 3, kNaN);
  for (int j = 0; j < 17; ++j) {
    if (!s.joints[std::size_t(j)].allFinite()) {
      s.keypoints(j, 2) = 0.0;
      continue;
    }
    s.spheres.push_back({s.joints[std::size_t(j)], offsets[std::size_t(j)]});
    const Eigen::Vector2d uv = project(s.joints[std::size_t(j)]);
    s.keypoints.row(j) << uv.x(), uv.y(), 0.9;
  }
  return s;
}
}  // namespace

TEST(LiftKeypoints, SpheresOnBackgroundGiveTheirCentres) {
  const Scene s = seated_person(false);
  const cv::Mat depth = render(s.spheres, 4.0);
  const Joints3dc out = lift_keypoints(s.keypoints, depth, kK);
  ASSERT_EQ(out.rows(), 17);
  for (int j = 0; j < 17; ++j) {
    EXPECT_DOUBLE_EQ(out(j, 3), s.keypoints(j, 2));
    if (!s.joints[std::size_t(j)].allFinite()) {
      EXPECT_TRUE(std::isnan(out(j, 0)) && std::isnan(out(j, 2))) << j;
      continue;
    }
    // The window's median sits a little behind the cap's apex: within 5 mm.
    EXPECT_LT((out.row(j).head<3>().transpose() - s.joints[std::size_t(j)]).norm(), 0.005) << "joint " << j;
  }
}

TEST(LiftKeypoints, WristInFrontOfTheTorsoKeepsItsOwnDepth) {
  const Scene s = seated_person(true);
  // torso rectangle behind everything but the wrist sphere
  const cv::Mat depth = render(s.spheres, 4.0, 2.3, Eigen::Vector4d(-0.2, 0.2, -0.4, 0.2));
  LiftOptions wide;
  wide.window_radius_px = 12;  // the window holds the wrist (radius 7 px) and much torso around it
  const Joints3dc out = lift_keypoints(s.keypoints, depth, kK, wide);
  const Eigen::Vector3d wrist = out.row(9).head<3>().transpose();
  EXPECT_LT((wrist - s.joints[9]).norm(), 0.015) << wrist.transpose();
  // what a window mean would give, for the record: pulled back by about 0.3 m
  cv::Rect window(int(std::lround(s.keypoints(9, 0))) - 12, int(std::lround(s.keypoints(9, 1))) - 12, 25, 25);
  EXPECT_GT(cv::mean(depth(window))[0] - s.joints[9].z(), 0.2);
}

TEST(LiftKeypoints, SomethingNearerThanABoneFromTheElbowIsNotTheWrist) {
  Scene s = seated_person(false);
  // a ball 0.6 m in front of the left wrist, 5 px to the right of its keypoint, half in its window
  const Eigen::Vector3d w = s.joints[9];
  const double z = w.z() - 0.6;
  const Eigen::Vector3d ball =
      kK.inverse() * Eigen::Vector3d(s.keypoints(9, 0) + 5, s.keypoints(9, 1), 1) * z;
  std::vector<Sphere> spheres = s.spheres;
  spheres.push_back({ball, 5 * z / 525});
  const cv::Mat depth = render(spheres, 4.0);
  const Joints3dc out = lift_keypoints(s.keypoints, depth, kK);
  EXPECT_LT((out.row(9).head<3>().transpose() - w).norm(), 0.01);
  LiftOptions unchecked;
  unchecked.max_arm_bone_m = 0;
  EXPECT_NEAR(lift_keypoints(s.keypoints, depth, kK, unchecked)(9, 2), ball.z(), 0.05);  // the ball
  // the wrist hidden behind the ball altogether: NaN, not the ball
  Scene hidden = seated_person(false);
  const Eigen::Vector3d in_front = w * (z / w.z());
  std::vector<Sphere> covered = hidden.spheres;
  covered.push_back({in_front, 0.03});
  EXPECT_TRUE(std::isnan(lift_keypoints(hidden.keypoints, render(covered, 4.0), kK)(9, 2)));
}

TEST(LiftKeypoints, TheTableTopIsNotAHand) {
  // a table top at y = 0.3 m (camera y down) from z = 1.5 to 2.6 m, a wrist sphere resting on it
  const Eigen::Vector3d wrist(0.1, 0.3 - 0.025, 2.0);
  cv::Mat depth = render({{wrist, 0.025}}, 4.0);
  const Eigen::Matrix3d K_inv = kK.inverse();
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const Eigen::Vector3d ray = K_inv * Eigen::Vector3d(u, v, 1);
      if (ray.y() <= 0) continue;
      const double t = 0.3 / ray.y();
      if (t >= 1.5 && t <= 2.6 && t < depth.at<float>(v, u)) depth.at<float>(v, u) = float(t);
    }
  const Eigen::Vector2d uv = project(wrist);
  KeypointsXyc k(2, 3);
  k << uv.x(), uv.y(), 0.9,          // the wrist
      uv.x() + 30, uv.y() + 5, 0.6;  // a hand keypoint beside it, on the table top
  LiftOptions o;
  o.depth_offset_m = {0.025, 0.01};
  const Joints3dc plain = lift_keypoints(k, depth, kK, o);
  EXPECT_TRUE(std::isfinite(plain(1, 2)));         // the table
  o.table_plane = Eigen::Vector4d(0, -2, 0, 0.6);  // n up (-y), any length: -y + 0.3 = 0
  const Joints3dc out = lift_keypoints(k, depth, kK, o);
  EXPECT_LT((out.row(0).head<3>().transpose() - wrist).norm(), 0.01);
  EXPECT_TRUE(std::isnan(out(1, 2)));
  o.table_plane = Eigen::Vector4d(0, 0, 0, 1);
  EXPECT_THROW(lift_keypoints(k, depth, kK, o), rigsense::InvalidArgument);
}

TEST(LiftKeypoints, KeypointOnTheBackgroundIsNaN) {
  Scene s = seated_person(false);
  const cv::Mat depth = render(s.spheres, 4.0);
  s.keypoints.row(10) << s.keypoints(10, 0) - 40, s.keypoints(10, 1), 0.8;  // off the hand, on the wall
  const Joints3dc out = lift_keypoints(s.keypoints, depth, kK);
  EXPECT_TRUE(std::isnan(out(10, 2)));
  EXPECT_DOUBLE_EQ(out(10, 3), 0.8);
  LiftOptions no_rejection;
  no_rejection.background_margin_m = 0;
  no_rejection.max_arm_bone_m = 0;  // else the wall, 2 m behind the elbow, is no wrist either
  EXPECT_NEAR(lift_keypoints(s.keypoints, depth, kK, no_rejection)(10, 2), 4.0, 0.05);
}

TEST(LiftKeypoints, NoDepthNaNInputAndBorders) {
  const Scene s = seated_person(false);
  const cv::Mat none(480, 640, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_TRUE(lift_keypoints(s.keypoints, none, kK).leftCols<3>().array().isNaN().all());
  const cv::Mat zeros = cv::Mat::zeros(480, 640, CV_32FC1);
  EXPECT_TRUE(lift_keypoints(s.keypoints, zeros, kK).leftCols<3>().array().isNaN().all());

  // a joint sphere in the image corner, its keypoint on the border pixel: a clipped window
  const Eigen::Vector3d corner = kK.inverse() * Eigen::Vector3d(0, 0, 1) * 1.5;
  const cv::Mat depth = render({{corner, 0.025}}, 4.0);
  KeypointsXyc k(3, 3);
  k << 0.0, 0.0, 1.0,   //
      -3.0, 10.0, 1.0,  // outside the image
      kNaN, kNaN, 0.0;  // not detected
  LiftOptions o;
  o.depth_offset_m = {0.025, 0.025, 0.025};
  const Joints3dc out = lift_keypoints(k, depth, kK, o);
  // a quarter window: all its samples lie on one side of the cap's apex, so 1 cm (measured 6 mm)
  EXPECT_LT((out.row(0).head<3>().transpose() - corner).norm(), 0.01);
  EXPECT_TRUE(out.row(1).head<3>().array().isNaN().all());
  EXPECT_TRUE(out.row(2).head<3>().array().isNaN().all());
  EXPECT_DOUBLE_EQ(out(2, 3), 0.0);
}

TEST(LiftKeypoints, BadInputThrowsNamingTheArgument) {
  const KeypointsXyc k = KeypointsXyc::Zero(17, 3);
  const cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(1.0f));
  EXPECT_THROW(lift_keypoints(k, cv::Mat(480, 640, CV_16UC1), kK), rigsense::InvalidArgument);
  EXPECT_THROW(lift_keypoints(k, cv::Mat(), kK), rigsense::InvalidArgument);
  EXPECT_THROW(lift_keypoints(k, depth, Eigen::Matrix3d::Zero()), rigsense::InvalidArgument);
  LiftOptions o;
  o.depth_offset_m = {0.1};
  try {
    lift_keypoints(k, depth, kK, o);
    FAIL();
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("depth_offset_m:", 0), 0u) << e.what();
  }
  o = {};
  o.window_radius_px = -1;
  EXPECT_THROW(o.check(), rigsense::InvalidArgument);
}

TEST(LiftKeypoints, DefaultOffsetsFollowTheLayouts) {
  EXPECT_EQ(pose_depth_offsets_m(33).size(), 33u);
  EXPECT_DOUBLE_EQ(pose_depth_offsets_m(33)[0], 0.0);    // nose
  EXPECT_DOUBLE_EQ(pose_depth_offsets_m(33)[11], 0.05);  // left shoulder
  EXPECT_DOUBLE_EQ(pose_depth_offsets_m(17)[9], 0.025);  // left wrist
  EXPECT_DOUBLE_EQ(pose_depth_offsets_m(5)[4], 0.0);
}
