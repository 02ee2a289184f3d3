#include <gtest/gtest.h>

#include <Eigen/Core>  // before opencv2/core/eigen.hpp, which needs it
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "rigsense/geometry/rigid_transform.hpp"

using namespace rigsense::geometry;

namespace {
template <typename Scalar>
RigidTransform<Scalar> random_transform(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d axis_angle(n(rng), n(rng), n(rng));
  const Eigen::Vector3d t(n(rng), n(rng), n(rng));
  return RigidTransform<double>::from_axis_angle(axis_angle, t).cast<Scalar>();
}
}  // namespace

template <typename Scalar>
class RigidTransformTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(RigidTransformTyped, Scalars);

TYPED_TEST(RigidTransformTyped, ComposeInverseIsIdentity) {
  using T = RigidTransform<TypeParam>;
  std::mt19937 rng(7);
  const TypeParam tolerance = std::is_same_v<TypeParam, float> ? TypeParam(1e-5) : TypeParam(1e-12);
  for (int i = 0; i < 50; ++i) {
    const T a_from_b = random_transform<TypeParam>(rng);
    const T identity = a_from_b * a_from_b.inverse();
    EXPECT_LT((identity.matrix() - T::Matrix4::Identity()).norm(), 10 * tolerance);
  }
}

TYPED_TEST(RigidTransformTyped, ComposeMatchesMatrixProductAndApply) {
  using T = RigidTransform<TypeParam>;
  std::mt19937 rng(11);
  const T a_from_b = random_transform<TypeParam>(rng), b_from_c = random_transform<TypeParam>(rng);
  const typename T::Vector3 x_in_c(TypeParam(0.3), TypeParam(-1.2), TypeParam(2.0));
  const auto a_from_c = a_from_b * b_from_c;
  EXPECT_LT((a_from_c.matrix() - a_from_b.matrix() * b_from_c.matrix()).norm(), TypeParam(1e-5));
  EXPECT_LT((a_from_c * x_in_c - a_from_b * (b_from_c * x_in_c)).norm(), TypeParam(1e-5));
  typename T::Points points(2, 3);
  points.row(0) = x_in_c.transpose();
  points.row(1) = -x_in_c.transpose();
  const auto moved = a_from_c.apply(points);
  EXPECT_LT((moved.row(1).transpose() - a_from_c * (-x_in_c)).norm(), TypeParam(1e-5));
}

TEST(RigidTransform, AxisAngleMatchesOpenCvRodrigues) {
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    const auto T = random_transform<double>(rng);
    cv::Mat rvec, R_cv;
    cv::eigen2cv(Eigen::Vector3d(T.axis_angle()), rvec);
    cv::Rodrigues(rvec, R_cv);
    Eigen::Matrix3d R;
    cv::cv2eigen(R_cv, R);
    EXPECT_LT((R - T.rotation()).norm(), 1e-9);
  }
}

TEST(RigidTransform, QuaternionRoundTrip) {
  std::mt19937 rng(5);
  const auto T = random_transform<double>(rng);
  const auto back = RigidTransform<double>::from_quaternion(T.quaternion(), T.translation());
  EXPECT_LT(T.rotation_angle_to(back), 1e-12);
  // Unnormalised quaternions are normalised, not rejected.
  const Eigen::Quaterniond q(2.0, 0.0, 0.0, 0.0);
  EXPECT_LT((RigidTransform<double>::from_quaternion(q, Eigen::Vector3d::Zero()).rotation() -
             Eigen::Matrix3d::Identity())
                .norm(),
            1e-15);
}

TEST(RigidTransform, RejectsNonRotationsNamingTheArgument) {
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(0, 0) = -1;
  try {
    RigidTransform<double>(reflection, Eigen::Vector3d::Zero());
    FAIL() << "a reflection was accepted";
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("rotation"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RigidTransform<double>(2.0 * Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()),
               rigsense::InvalidArgument);
  EXPECT_THROW(RigidTransform<double>(Eigen::Matrix3d::Identity(), Eigen::Vector3d(NAN, 0, 0)),
               rigsense::InvalidArgument);
  Eigen::Matrix4d bad = Eigen::Matrix4d::Identity();
  bad(3, 0) = 1;
  EXPECT_THROW(RigidTransform<double>::from_matrix(bad), rigsense::InvalidArgument);
  EXPECT_THROW(
      RigidTransform<double>::from_quaternion(Eigen::Quaterniond(0, 0, 0, 0), Eigen::Vector3d::Zero()),
      rigsense::InvalidArgument);
}

// Report 001 eq 5-3, P = R P' + t, is world_from_cam: a point at the camera centre lands on t.
TEST(RigidTransform, Eq53IsWorldFromCam) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(0.1, -0.2, 1.5);
  const RigidTransform<double> world_from_cam(R, t);
  EXPECT_LT((world_from_cam * Eigen::Vector3d::Zero() - t).norm(), 1e-15);
  const Eigen::Vector3d x_in_cam(0.0, 0.0, 2.0);
  EXPECT_LT((world_from_cam.inverse() * (world_from_cam * x_in_cam) - x_in_cam).norm(), 1e-14);
}
