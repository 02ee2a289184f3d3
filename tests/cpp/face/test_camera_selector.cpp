// Camera scoring and selection on synthetic three-camera views: the face model projected into
// the three cameras of report 001 Table 5.1 (poses with respect to Kinect0, millimetres) while
// the head turns; truth = the camera with the smallest angle of the true head pose (|yaw|, or the
// line-of-sight angle).
#include <gtest/gtest.h>

#include <random>

#include "../../support/face_projection.hpp"
#include "rigsense/face/camera_selector.hpp"

#include "angles.hpp"

namespace rigsense::face {
namespace {

using rigsense::testing::kDeg;  // tests/support/angles.hpp

struct RigCamera {
  Eigen::Matrix3d R_world_from_cam;  // Table 5.1: P = R P' + t is world_from_cam (docs/DESIGN.md)
  Eigen::Vector3d t_world_from_cam_m;
};

std::vector<RigCamera> table_5_1() {
  std::vector<RigCamera> cams(3);
  cams[0].R_world_from_cam << -0.98808, 0.08217, 0.13015, -0.01150, -0.88261, 0.46996, 0.15349, 0.46287,
      0.87304;
  cams[0].t_world_from_cam_m = Eigen::Vector3d(-23.4745, -139.0706, 36.2407) * 1e-3;
  cams[1].R_world_from_cam << -0.94568, 0.24830, 0.20983, 0.01914, -0.60182, 0.79841, 0.32452, 0.75906,
      0.56438;
  cams[1].t_world_from_cam_m = Eigen::Vector3d(-265.7251, -640.1735, 251.9052) * 1e-3;
  cams[2].R_world_from_cam << -0.83212, -0.43233, -0.34736, -0.11177, -0.48276, 0.86859, -0.54321, 0.76160,
      0.35339;
  cams[2].t_world_from_cam_m = Eigen::Vector3d(457.1840, -634.0433, 509.5746) * 1e-3;
  for (auto& c : cams) {  // the table's rotations are orthonormal to 1e-5 only
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(c.R_world_from_cam, Eigen::ComputeFullU | Eigen::ComputeFullV);
    c.R_world_from_cam = svd.matrixU() * svd.matrixV().transpose();
  }
  return cams;
}

/// The point nearest the three optical axes: where the cameras look, the child's head.
Eigen::Vector3d head_position(const std::vector<RigCamera>& cams) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& c : cams) {
    const Eigen::Vector3d d = c.R_world_from_cam.col(2);
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - d * d.transpose();
    A += P, b += P * c.t_world_from_cam_m;
  }
  return A.ldlt().solve(b);
}

/// world_from_head rotation for a head at azimuth `azimuth_rad` about world +y (Kinect: y up),
/// tilted down by `tilt_rad`; head frame as in face_model_3d.hpp (z into the head).
Eigen::Matrix3d world_from_head(double azimuth_rad, double tilt_rad) {
  const Eigen::Vector3d forward(std::sin(azimuth_rad) * std::cos(tilt_rad), -std::sin(tilt_rad),
                                -std::cos(azimuth_rad) * std::cos(tilt_rad));
  const Eigen::Vector3d z = -forward;
  const Eigen::Vector3d down(0, -1, 0);
  const Eigen::Vector3d y = (down - down.dot(z) * z).normalized();
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z), R.col(1) = y, R.col(2) = z;
  return R;
}

geometry::Intrinsics<double> camera_1280x960() {
  geometry::Intrinsics<double> K;
  K.fx = K.fy = 1100;
  K.cx = 640, K.cy = 480, K.width = 1280, K.height = 960;
  return K;
}

using testing::project_face_model;

TEST(CameraScore, MoreFrontalViewsScoreHigher) {
  const FaceModel3D model = FaceModel3D::fgnet_generic();
  const auto K = camera_1280x960();
  std::mt19937 rng(5);
  double previous = 2.0;
  for (double yaw : {0.0, 15.0, 30.0, 45.0, 60.0}) {
    const auto s = score_camera(
        project_face_model(model, rotation_from_euler(yaw * kDeg, 0, 0), {0, 0, 1.0}, K, 0, rng), K);
    ASSERT_TRUE(s.face);
    EXPECT_LT(s.score, previous) << yaw;
    EXPECT_NEAR(s.head_pose.yaw_rad / kDeg, yaw, 1e-3);
    previous = s.score;
  }
  // The similarity fit is blind to scale, rotation in the image and translation.
  const auto frontal = project_face_model(model, Eigen::Matrix3d::Identity(), {0, 0, 1.0}, K, 0, rng);
  Eigen::MatrixX2d f = model.points_in_head_m.leftCols<2>();
  Eigen::Matrix2d Q;
  Q << std::cos(0.3), -std::sin(0.3), std::sin(0.3), std::cos(0.3);
  const Eigen::MatrixX2d moved = ((3.0 * f * Q.transpose()).rowwise() + Eigen::RowVector2d(5, -2)).eval();
  EXPECT_LT(similarity_residual(moved, f, 0.063), 1e-9);
  EXPECT_LT(score_camera(frontal, K).shape_residual_per_iod, 1e-9 + 0.01);
}

struct TurningHeadRun {
  double share_correct = 0;
  int switches = 0, real_changes = 0;
};

// Head azimuths held for 100 frame sets each (3.3 s at 30 fps), turning at 4 deg per frame set
// between them (each hold at least 6 deg of |yaw| away from a tie between two cameras); the head
// looks 20 deg down (the cameras sit below it, on the table). Truth: the camera with the smallest
// angle by `measure` of the true head pose; the selector scores by the same measure.
TurningHeadRun select_while_the_head_turns(FrontalMeasure measure) {
  const auto cams = table_5_1();
  const Eigen::Vector3d head = head_position(cams);
  const FaceModel3D model = FaceModel3D::fgnet_generic();
  const auto K = camera_1280x960();
  std::map<int, geometry::Intrinsics<double>> intrinsics{{0, K}, {1, K}, {2, K}};
  CameraSelectorOptions options;
  options.score.frontal_measure = measure;
  CameraSelector selector(intrinsics, options);
  std::mt19937 rng(2024);
  const std::vector<double> targets_deg{-30, -5, 40, -5, -40, 25, -5, 60, -25, -5};
  std::vector<double> azimuth_deg;
  double a = targets_deg.front();
  for (double target : targets_deg) {
    while (std::abs(target - a) > 4) azimuth_deg.push_back(a += (target > a ? 4 : -4));
    for (int k = 0; k < 100; ++k) azimuth_deg.push_back(a = target);
  }
  TurningHeadRun run;
  int correct = 0, truth_previous = -1;
  for (double az : azimuth_deg) {
    const Eigen::Matrix3d w_R_h = world_from_head(az * kDeg, 20 * kDeg);
    std::map<int, CameraObservation> views;
    int truth = -1;
    double smallest = 1e9;
    for (int id = 0; id < 3; ++id) {
      const Eigen::Matrix3d c_R_w = cams[size_t(id)].R_world_from_cam.transpose();
      const Eigen::Vector3d c_t_w = -c_R_w * cams[size_t(id)].t_world_from_cam_m;
      const Eigen::Matrix3d R = c_R_w * w_R_h;
      const Eigen::Vector3d t = c_R_w * head + c_t_w;
      const double angle = measure == FrontalMeasure::yaw ? std::abs(euler_from_rotation(R).yaw_rad)
                                                          : line_of_sight_angle_rad(R, t);
      if (angle < smallest) smallest = angle, truth = id;
      views[id].landmarks = project_face_model(model, R, t, K, 1.0, rng);
    }
    const CameraSelection s = selector.update(views);
    EXPECT_EQ(s.state, 1);
    correct += s.id == truth;
    run.switches += s.switched && truth_previous >= 0;
    run.real_changes += truth_previous >= 0 && truth != truth_previous;
    truth_previous = truth;
  }
  run.share_correct = double(correct) / double(azimuth_deg.size());
  return run;
}

TEST(CameraSelector, PicksTheSmallestYawOnTable51RigWhileTheHeadTurns) {
  const TurningHeadRun run = select_while_the_head_turns(FrontalMeasure::yaw);
  EXPECT_GE(run.share_correct, 0.98);
  EXPECT_LE(run.switches, run.real_changes);
  EXPECT_GE(run.real_changes, 6);
  RecordProperty("share_correct", std::to_string(run.share_correct));
}

TEST(CameraSelector, PicksTheSmallestLineOfSightAngleOnTable51RigWhileTheHeadTurns) {
  const TurningHeadRun run = select_while_the_head_turns(FrontalMeasure::line_of_sight);
  EXPECT_GE(run.share_correct, 0.98);
  EXPECT_LE(run.switches, run.real_changes);
  EXPECT_GE(run.real_changes, 4);  // the head's 20 deg pitch moves the ties: 4 changes, not 6
  RecordProperty("share_correct", std::to_string(run.share_correct));
}

TEST(CameraScore, LineOfSightAngleIsZeroForAFaceLookingAtTheCameraFromTheImageEdge) {
  // A face 0.5 m to the side at 1 m, turned to face the camera centre: the line-of-sight angle is
  // 0 while the yaw from the optical axis is atan(0.5).
  const Eigen::Vector3d t(0.5, 0, 1.0);
  const double yaw = std::atan2(0.5, 1.0);
  const Eigen::Matrix3d R = rotation_from_euler(yaw, 0, 0);
  EXPECT_NEAR(std::abs(euler_from_rotation(R).yaw_rad), yaw, 1e-12);
  EXPECT_NEAR(line_of_sight_angle_rad(R, t), 0.0, 1e-12);
  EXPECT_NEAR(line_of_sight_angle_rad(Eigen::Matrix3d::Identity(), t), yaw, 1e-12);
}

TEST(CameraSelector, StateZeroWithoutFacesAndImmediateSwitchWhenTheFaceIsLost) {
  const FaceModel3D model = FaceModel3D::fgnet_generic();
  const auto K = camera_1280x960();
  std::mt19937 rng(9);
  CameraSelector selector({{0, K}, {1, K}, {2, K}});
  // Before any face: [-1, 0].
  auto s = selector.update({{0, {}}, {1, {}}, {2, {}}});
  EXPECT_EQ(s.id, -1);
  EXPECT_EQ(s.state, 0);
  const auto frontal = project_face_model(model, rotation_from_euler(0, 0, 0), {0, 0, 1.0}, K, 0, rng);
  const auto turned = project_face_model(model, rotation_from_euler(35 * kDeg, 0, 0), {0, 0, 1.0}, K, 0, rng);
  s = selector.update({{0, {turned, 1.0}}, {1, {frontal, 1.0}}});
  EXPECT_EQ(s.id, 1);
  EXPECT_EQ(s.state, 1);
  // Camera 1 loses the face: camera 0 at once, no hysteresis wait.
  s = selector.update({{0, {turned, 1.0}}, {1, {}}});
  EXPECT_EQ(s.id, 0);
  EXPECT_TRUE(s.switched);
  // Nobody sees a face: state 0, the id of the last camera kept.
  s = selector.update({});
  EXPECT_EQ(s.id, 0);
  EXPECT_EQ(s.state, 0);
  // One frame set of a better view is not enough (switch_frames = 2), two are.
  s = selector.update({{0, {turned, 1.0}}});
  s = selector.update({{0, {turned, 1.0}}, {2, {frontal, 1.0}}});
  EXPECT_EQ(s.id, 0);
  s = selector.update({{0, {turned, 1.0}}, {2, {frontal, 1.0}}});
  EXPECT_EQ(s.id, 2);
}

TEST(CameraSelector, BadInputThrows) {
  const auto K = camera_1280x960();
  EXPECT_THROW(CameraSelector({}), InvalidArgument);
  CameraSelectorOptions options;
  options.switch_frames = 0;
  EXPECT_THROW(CameraSelector({{0, K}}, options), InvalidArgument);
  CameraSelector selector({{0, K}});
  EXPECT_THROW(selector.update({{7, {}}}), InvalidArgument);
  EXPECT_THROW(score_camera(Landmarks::Zero(11, 2), K, 1.5), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
