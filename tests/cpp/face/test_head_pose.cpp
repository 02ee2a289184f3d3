// Head pose on synthetic projections of the 3-D face model at known yaw/pitch/roll with pixel
// noise (truth known), cv::solvePnP(SOLVEPNP_ITERATIVE) as the independent peer, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <random>

#include "../../support/face_projection.hpp"
#include "rigsense/face/head_pose.hpp"
#include "statistics.hpp"

#include "angles.hpp"

namespace rigsense::face {
namespace {

using rigsense::testing::kDeg;  // tests/support/angles.hpp

geometry::Intrinsics<double> camera_640x480() {
  geometry::Intrinsics<double> K;
  K.fx = K.fy = 600;
  K.cx = 320;
  K.cy = 240;
  K.width = 640;
  K.height = 480;
  return K;
}

using testing::project_face_model;

using rigsense::testing::median;

TEST(HeadPose, EulerRoundTripAndSigns) {
  for (double yaw : {-60.0, -10.0, 0.0, 35.0}) {
    for (double pitch : {-30.0, 0.0, 20.0}) {
      for (double roll : {-15.0, 0.0, 25.0}) {
        const auto a = euler_from_rotation(rotation_from_euler(yaw * kDeg, pitch * kDeg, roll * kDeg));
        EXPECT_NEAR(a.yaw_rad / kDeg, yaw, 1e-9);
        EXPECT_NEAR(a.pitch_rad / kDeg, pitch, 1e-9);
        EXPECT_NEAR(a.roll_rad / kDeg, roll, 1e-9);
      }
    }
  }
  // Positive yaw moves the nose tip towards the image's left (the convention stated).
  const FaceModel3D model = FaceModel3D::fgnet_generic();
  std::mt19937 rng(1);
  const Eigen::Vector3d t(0, 0, 0.8);
  const Landmarks frontal =
      project_face_model(model, Eigen::Matrix3d::Identity(), t, camera_640x480(), 0, rng);
  const Landmarks turned =
      project_face_model(model, rotation_from_euler(20 * kDeg, 0, 0), t, camera_640x480(), 0, rng);
  EXPECT_LT(turned(6, 0), frontal(6, 0));  // row 6 of the model is the nose tip
}

struct Errors {
  std::vector<double> yaw, pitch, roll;
};

Errors run_synthetic(HeadPoseMethod method, double noise_px, int trials, unsigned seed,
                     bool with_peer = false, std::vector<double>* peer_yaw_gap = nullptr) {
  const FaceModel3D model = FaceModel3D::fgnet_generic();
  const auto K = camera_640x480();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> yaw(-50, 50), pitch(-25, 25), roll(-20, 20), depth(0.5, 1.2),
      lateral(-0.1, 0.1);
  HeadPoseOptions options;
  options.method = method;
  Errors e;
  for (int k = 0; k < trials; ++k) {
    const double y = yaw(rng), p = pitch(rng), r = roll(rng);
    const Eigen::Matrix3d R = rotation_from_euler(y * kDeg, p * kDeg, r * kDeg);
    const Eigen::Vector3d t(lateral(rng), lateral(rng), depth(rng));
    const Landmarks pixels = project_face_model(model, R, t, K, noise_px, rng);
    const HeadPoseResult result = head_pose(pixels, K, model, options);
    EXPECT_TRUE(result.success) << result.message;
    if (!result.success) continue;
    e.yaw.push_back(std::abs(result.yaw_rad / kDeg - y));
    e.pitch.push_back(std::abs(result.pitch_rad / kDeg - p));
    e.roll.push_back(std::abs(result.roll_rad / kDeg - r));
    if (with_peer) {
      // Peer: OpenCV's iterative PnP on the same pairs.
      std::vector<cv::Point3d> object;
      std::vector<cv::Point2d> image;
      for (int i = 0; i < model.size(); ++i) {
        object.emplace_back(model.points_in_head_m(i, 0), model.points_in_head_m(i, 1),
                            model.points_in_head_m(i, 2));
        image.emplace_back(pixels(i, 0), pixels(i, 1));
      }
      const cv::Matx33d Kcv(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
      cv::Mat rvec, tvec;
      cv::Matx33d Rcv;
      cv::solvePnP(object, image, Kcv, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
      cv::Rodrigues(rvec, Rcv);
      Eigen::Matrix3d R_peer;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R_peer(r, c) = Rcv(r, c);
      peer_yaw_gap->push_back(std::abs(euler_from_rotation(R_peer).yaw_rad - result.yaw_rad) / kDeg);
    }
  }
  return e;
}

TEST(HeadPose, NoiseFreeProjectionsAreRecoveredExactly) {
  for (auto method : {HeadPoseMethod::posit_refined, HeadPoseMethod::epnp_refined}) {
    const Errors e = run_synthetic(method, 0.0, 50, 7);
    EXPECT_LT(*std::max_element(e.yaw.begin(), e.yaw.end()), 1e-4);
    EXPECT_LT(*std::max_element(e.pitch.begin(), e.pitch.end()), 1e-4);
    EXPECT_LT(*std::max_element(e.roll.begin(), e.roll.end()), 1e-4);
  }
}

TEST(HeadPose, MedianErrorAtOnePixelNoiseIsUnderTwoDegrees) {
  std::vector<double> peer_gap;
  const Errors e = run_synthetic(HeadPoseMethod::posit_refined, 1.0, 300, 2024, true, &peer_gap);
  EXPECT_LE(median(e.yaw), 2.0);
  EXPECT_LE(median(e.pitch), 2.0);
  EXPECT_LE(median(e.roll), 2.0);
  // Both minimise the same reprojection error: they agree far closer than the truth.
  EXPECT_LT(median(peer_gap), 0.05);
  const Errors epnp = run_synthetic(HeadPoseMethod::epnp_refined, 1.0, 300, 2024);
  EXPECT_LE(median(epnp.yaw), 2.0);
  EXPECT_LE(median(epnp.pitch), 2.0);
}

TEST(HeadPose, ResidualGrowsWithNoise) {
  const FaceModel3D model = FaceModel3D::fgnet_generic();
  const auto K = camera_640x480();
  std::mt19937 rng(3);
  const Eigen::Matrix3d R = rotation_from_euler(10 * kDeg, 5 * kDeg, 0);
  const Eigen::Vector3d t(0, 0, 0.7);
  const auto clean = head_pose(project_face_model(model, R, t, K, 0.0, rng), K);
  const auto noisy = head_pose(project_face_model(model, R, t, K, 3.0, rng), K);
  ASSERT_TRUE(clean.success && noisy.success);
  EXPECT_LT(clean.rms_residual_px, 1e-6);
  EXPECT_GT(noisy.rms_residual_px, 0.5);
  EXPECT_GT(noisy.rms_residual_per_iod, 0.0);
}

TEST(HeadPose, Accepts68PointShapes) {
  const FaceModel3D model = FaceModel3D::fgnet_generic();
  const auto K = camera_640x480();
  std::mt19937 rng(4);
  const Landmarks sparse =
      project_face_model(model, rotation_from_euler(-15 * kDeg, 0, 0), {0, 0, 0.8}, K, 0.0, rng);
  Landmarks full = Landmarks::Constant(68, 2, 100.0);
  for (int i = 0; i < model.size(); ++i) full.row(model.landmark_indices[size_t(i)]) = sparse.row(i);
  const auto result = head_pose(full, K);
  ASSERT_TRUE(result.success);
  EXPECT_NEAR(result.yaw_rad / kDeg, -15, 1e-4);
}

TEST(HeadPose, BadInputThrows) {
  const auto K = camera_640x480();
  EXPECT_THROW(head_pose(Landmarks::Zero(5, 2), K), InvalidArgument);
  Landmarks nan = Landmarks::Zero(11, 2);
  nan(0, 0) = std::nan("");
  EXPECT_THROW(head_pose(nan, K), InvalidArgument);
  geometry::Intrinsics<double> bad;
  EXPECT_THROW(head_pose(Landmarks::Zero(11, 2), bad), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
