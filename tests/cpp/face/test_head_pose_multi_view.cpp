// Multi-view head pose against known poses: the generic model projected into three cameras
// around the head (exact, noisy, a smaller face than the model, landmarks pulled towards each
// camera as SDM's are), views that fail or disagree, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "rigsense/face/head_pose_multi_view.hpp"

#include "angles.hpp"

namespace rigsense::face {
namespace {
using rigsense::testing::kDeg;  // tests/support/angles.hpp

geometry::Intrinsics<double> camera_intrinsics() {
  geometry::Intrinsics<double> K;
  K.fx = K.fy = 600;
  K.cx = 320;
  K.cy = 240;
  return K;
}

/// A camera `azimuth_deg` around the vertical (world y, down) axis from the one in front of the
/// head, 1 m from the head's origin, looking at it.
geometry::RigidTransform<double> camera_around_head(double azimuth_deg, const Eigen::Vector3d& head_m) {
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(azimuth_deg * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // The front camera sits at -z from the head and looks along +z (the head frame's z points into
  // the head, so a frontal face has cam_from_head = I); the others are turned about the head.
  const Eigen::Vector3d centre = head_m + turn * Eigen::Vector3d(0, 0, -1.0);
  return geometry::RigidTransform<double>(turn, centre);
}

/// The model's 11 points in one camera for a head at world_from_head, its points scaled by
/// `face_scale` about the head's origin.
Landmarks project(const FaceModel3D& model, const Eigen::Matrix3d& world_from_head,
                  const Eigen::Vector3d& head_m, const geometry::RigidTransform<double>& world_from_camera,
                  double face_scale = 1.0) {
  const auto K = camera_intrinsics();
  Landmarks pixels(model.size(), 2);
  const auto camera_from_world = world_from_camera.inverse();
  for (int i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d X = face_scale * model.points_in_head_m.row(i).transpose();
    const Eigen::Vector3d x = camera_from_world * (world_from_head * X + head_m);
    pixels(i, 0) = K.fx * x.x() / x.z() + K.cx;
    pixels(i, 1) = K.fy * x.y() / x.z() + K.cy;
  }
  return pixels;
}

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() / kDeg;
}

struct Rig {
  FaceModel3D model = FaceModel3D::fgnet_generic();
  Eigen::Vector3d head_m{0.1, -0.2, 2.0};
  std::vector<geometry::RigidTransform<double>> cameras{
      camera_around_head(-40, head_m), camera_around_head(0, head_m), camera_around_head(40, head_m)};
  std::vector<HeadPoseView> views(const Eigen::Matrix3d& world_from_head, double face_scale = 1.0) const {
    std::vector<HeadPoseView> out;
    for (const auto& c : cameras)
      out.push_back({project(model, world_from_head, head_m, c, face_scale), camera_intrinsics(), c});
    return out;
  }
};

TEST(HeadPoseMultiView, RecoversAnExactPoseFromThreeCameras) {
  const Rig rig;
  const Eigen::Matrix3d truth = rotation_from_euler(15 * kDeg, -10 * kDeg, 5 * kDeg);
  const auto result = head_pose_multi_view(rig.views(truth), rig.model);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.views_used, 3);
  EXPECT_LT(angle_deg(result.world_from_head, truth), 1e-6);
  EXPECT_LT(result.rms_residual_px, 1e-6);
  // The most frontal view is the front camera's (15 deg of yaw, against 25 and 55 for the others).
  EXPECT_EQ(result.reference_view, 1);
  for (size_t k = 0; k < 3; ++k) {
    const Eigen::Vector3d expected = rig.cameras[k].inverse() * rig.head_m;
    EXPECT_LT((result.head_in_camera_m[k] - expected).norm(), 1e-6) << k;
  }
}

TEST(HeadPoseMultiView, AFaceSmallerThanTheModelKeepsItsRotation) {
  // A child's face at 0.8 of the model: each camera's depth is off, the rotation barely.
  const Rig rig;
  const Eigen::Matrix3d truth = rotation_from_euler(-20 * kDeg, 8 * kDeg, 0);
  const auto result = head_pose_multi_view(rig.views(truth, 0.8), rig.model);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_LT(angle_deg(result.world_from_head, truth), 0.5);
}

TEST(HeadPoseMultiView, NoisyLandmarksGiveASmallerErrorThanOneCamera) {
  const Rig rig;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise_px(0.0, 1.5);
  std::uniform_real_distribution<double> angle(-25, 25);
  std::vector<double> joint_errors, single_errors;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d truth = rotation_from_euler(angle(rng) * kDeg, 0.4 * angle(rng) * kDeg, 0);
    auto views = rig.views(truth);
    for (auto& v : views) {
      for (int i = 0; i < v.landmarks.rows(); ++i)
        v.landmarks.row(i) += Eigen::RowVector2d(noise_px(rng), noise_px(rng));
    }
    const auto joint = head_pose_multi_view(views, rig.model);
    const auto single = head_pose_multi_view({views[1]}, rig.model);
    ASSERT_TRUE(joint.success && single.success);
    joint_errors.push_back(angle_deg(joint.world_from_head, truth));
    single_errors.push_back(angle_deg(single.world_from_head, truth));
  }
  std::sort(joint_errors.begin(), joint_errors.end());
  std::sort(single_errors.begin(), single_errors.end());
  // Three cameras' 33 points against one camera's 11: well under the single view's error.
  EXPECT_LT(joint_errors[100], 0.75 * single_errors[100])
      << joint_errors[100] << " vs " << single_errors[100];
}

TEST(HeadPoseMultiView, LandmarksPulledTowardsEachCameraPartlyCancel) {
  // SDM's landmarks look as if the face turned only 0.56 of its true yaw from each camera
  // (scripts/eval-head-pose-sim). Rendered that way, for the cameras a frontal face detector
  // would see it in (|yaw| <= 35 deg): the two cameras either side of the face pull opposite
  // ways.
  const Rig rig;
  const double pull = 0.56;
  for (const double yaw_deg : {-20.0, -12.0, 12.0, 20.0, 26.0}) {
    const Eigen::Matrix3d truth = rotation_from_euler(yaw_deg * kDeg, 0, 0);
    std::vector<HeadPoseView> views;
    for (const auto& c : rig.cameras) {
      // The face's yaw as this camera sees it, shrunk, and turned back into the world.
      const EulerAngles seen = euler_from_rotation(c.inverse().rotation() * truth);
      if (std::abs(seen.yaw_rad) > 35 * kDeg) continue;
      const Eigen::Matrix3d pulled =
          c.rotation() * rotation_from_euler(pull * seen.yaw_rad, seen.pitch_rad, seen.roll_rad);
      views.push_back({project(rig.model, pulled, rig.head_m, c), camera_intrinsics(), c});
    }
    ASSERT_EQ(views.size(), 2u) << "yaw " << yaw_deg;
    const auto joint = head_pose_multi_view(views, rig.model);
    ASSERT_TRUE(joint.success) << joint.message;
    const auto frontal = head_pose_multi_view({views[size_t(joint.reference_view)]}, rig.model);
    const double joint_error = angle_deg(joint.world_from_head, truth);
    const double frontal_error = angle_deg(frontal.world_from_head, truth);
    std::printf("yaw %+.0f deg: joint %.2f deg, the most frontal view alone %.2f deg\n", yaw_deg, joint_error,
                frontal_error);
    // Never worse than the most frontal view alone; much better where the face sits between two
    // cameras (20 deg from one, 20 from the other: 1.7 against 8.8 deg), hardly where one camera
    // sees it nearly frontal (12 deg: 5.1 against 5.3).
    EXPECT_LE(joint_error, frontal_error) << "yaw " << yaw_deg;
    if (std::abs(yaw_deg) == 20.0) {
      EXPECT_LT(joint_error, 0.3 * frontal_error) << "yaw " << yaw_deg;
    }
  }
}

TEST(HeadPoseMultiView, LeavesOutAViewThatDisagreesAndReportsIt) {
  const Rig rig;
  const Eigen::Matrix3d truth = rotation_from_euler(5 * kDeg, 0, 0);
  auto views = rig.views(truth);
  // Camera 2's "face" is the model turned 60 deg the other way: a false face.
  views[2].landmarks = project(rig.model, rotation_from_euler(-55 * kDeg, 0, 0), rig.head_m, rig.cameras[2]);
  const auto result = head_pose_multi_view(views, rig.model);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.views_used, 2);
  EXPECT_FALSE(result.view_used[2]);
  EXPECT_TRUE(std::isnan(result.head_in_camera_m[2].x()));
  EXPECT_NE(result.message.find("views[2] left out"), std::string::npos) << result.message;
  EXPECT_LT(angle_deg(result.world_from_head, truth), 1e-6);
}

TEST(HeadPoseMultiView, NoViewsOrBadInput) {
  const Rig rig;
  const auto none = head_pose_multi_view({}, rig.model);
  EXPECT_FALSE(none.success);
  EXPECT_EQ(none.message, "no views");
  auto views = rig.views(Eigen::Matrix3d::Identity());
  views[1].landmarks(3, 0) = std::nan("");
  try {
    head_pose_multi_view(views, rig.model);
    FAIL() << "a NaN landmark accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("views[1]"), std::string::npos) << e.what();
  }
  MultiViewHeadPoseOptions chosen;
  chosen.reference_view = 2;
  const auto with_reference = head_pose_multi_view(rig.views(Eigen::Matrix3d::Identity()), rig.model, chosen);
  ASSERT_TRUE(with_reference.success) << with_reference.message;
  EXPECT_EQ(with_reference.reference_view, 2);
  chosen.reference_view = 3;
  try {
    head_pose_multi_view(rig.views(Eigen::Matrix3d::Identity()), rig.model, chosen);
    FAIL() << "a reference view past the views accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("reference_view"), std::string::npos) << e.what();
  }
  MultiViewHeadPoseOptions options;
  options.max_view_disagreement_deg = 0;
  EXPECT_THROW(head_pose_multi_view(rig.views(Eigen::Matrix3d::Identity()), rig.model, options),
               InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
