#pragma once
// Rigid transforms named by their frames (docs/CONVENTIONS.md):
//   x_in_a = a_from_b * x_in_b,   a_from_c = a_from_b * b_from_c.
// Report 001 eq 5-3 "P = R P' + t" is world_from_cam; OpenCV's solvePnP returns cam_from_world.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

#include "rigsense/core/errors.hpp"

namespace rigsense::geometry {

template <typename Scalar>
class RigidTransform {
 public:
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Matrix4 = Eigen::Matrix<Scalar, 4, 4>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Quaternion = Eigen::Quaternion<Scalar>;
  /// N points, one per row (the layout numpy (N, 3) arrays have).
  using Points = Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor>;

  /// The identity.
  RigidTransform() : rotation_(Matrix3::Identity()), translation_(Vector3::Zero()) {}

  /// From a rotation matrix and a translation; throws InvalidArgument unless the rotation is
  /// orthonormal with determinant +1 (to `tolerance`) and both are finite.
  RigidTransform(const Matrix3& rotation, const Vector3& translation, Scalar tolerance = default_tolerance())
      : rotation_(rotation), translation_(translation) {
    require(rotation.allFinite(), "rotation", "must be finite");
    require(translation.allFinite(), "translation", "must be finite");
    const Scalar orthogonality = (rotation.transpose() * rotation - Matrix3::Identity()).norm();
    require(orthogonality <= tolerance, "rotation", "must be orthonormal, |R^T R - I| = ", orthogonality);
    require(rotation.determinant() > 0, "rotation", "must have determinant +1 (a reflection was given)");
  }

  /// From a 4x4 homogeneous matrix whose last row is [0 0 0 1].
  static RigidTransform from_matrix(const Matrix4& matrix, Scalar tolerance = default_tolerance()) {
    require(matrix.allFinite(), "matrix", "must be finite");
    const Eigen::Matrix<Scalar, 1, 4> last_row = matrix.template bottomRows<1>();
    require((last_row - Eigen::Matrix<Scalar, 1, 4>(0, 0, 0, 1)).norm() <= tolerance, "matrix",
            "last row must be [0 0 0 1]");
    return RigidTransform(matrix.template topLeftCorner<3, 3>(), matrix.template topRightCorner<3, 1>(),
                          tolerance);
  }

  /// From a unit quaternion (normalised here; a zero quaternion is rejected).
  static RigidTransform from_quaternion(const Quaternion& rotation, const Vector3& translation) {
    require(rotation.coeffs().allFinite(), "quaternion", "must be finite");
    require(rotation.norm() > Scalar(1e-12), "quaternion", "must not be zero");
    return RigidTransform(rotation.normalized().toRotationMatrix(), translation);
  }

  /// From an axis-angle (Rodrigues) vector in radians, as OpenCV's rvec.
  static RigidTransform from_axis_angle(const Vector3& axis_angle_rad, const Vector3& translation) {
    require(axis_angle_rad.allFinite(), "axis_angle", "must be finite");
    const Scalar angle = axis_angle_rad.norm();
    Matrix3 rotation = Matrix3::Identity();
    if (angle > Scalar(0)) {
      rotation = Eigen::AngleAxis<Scalar>(angle, axis_angle_rad / angle).toRotationMatrix();
    }
    return RigidTransform(rotation, translation);
  }

  const Matrix3& rotation() const { return rotation_; }
  const Vector3& translation() const { return translation_; }

  Matrix4 matrix() const {
    Matrix4 out = Matrix4::Identity();
    out.template topLeftCorner<3, 3>() = rotation_;
    out.template topRightCorner<3, 1>() = translation_;
    return out;
  }
  Quaternion quaternion() const { return Quaternion(rotation_); }
  Vector3 axis_angle() const {
    const Eigen::AngleAxis<Scalar> angle_axis(rotation_);
    return angle_axis.axis() * angle_axis.angle();
  }

  /// b_from_a from a_from_b.
  RigidTransform inverse() const {
    RigidTransform out;
    out.rotation_ = rotation_.transpose();
    out.translation_ = -(out.rotation_ * translation_);
    return out;
  }

  /// a_from_c = a_from_b * b_from_c.
  RigidTransform operator*(const RigidTransform& b_from_c) const {
    RigidTransform out;
    out.rotation_ = rotation_ * b_from_c.rotation_;
    out.translation_ = rotation_ * b_from_c.translation_ + translation_;
    return out;
  }

  /// x_in_a = a_from_b * x_in_b.
  Vector3 operator*(const Vector3& point) const { return rotation_ * point + translation_; }

  /// Every row of `points` moved by this transform.
  Points apply(const Eigen::Ref<const Points>& points) const {
    Points out = (points * rotation_.transpose()).rowwise() + translation_.transpose();
    return out;
  }

  /// Rotation angle (radians) and translation distance between two transforms of the same frames.
  Scalar rotation_angle_to(const RigidTransform& other) const {
    return Eigen::AngleAxis<Scalar>(rotation_.transpose() * other.rotation_).angle();
  }
  Scalar translation_distance_to(const RigidTransform& other) const {
    return (translation_ - other.translation_).norm();
  }

  template <typename Other>
  RigidTransform<Other> cast() const {
    return RigidTransform<Other>(rotation_.template cast<Other>(), translation_.template cast<Other>(),
                                 RigidTransform<Other>::default_tolerance());
  }

  static constexpr Scalar default_tolerance() {
    // Calibrations printed to 6 decimals are orthonormal to ~1e-6; 1e-5 accepts them.
    return std::is_same_v<Scalar, float> ? Scalar(1e-4) : Scalar(1e-5);
  }

  /// The rotation nearest to `approximate` (SVD, Frobenius norm), for matrices printed with few
  /// decimals; throws InvalidArgument when it is farther than `tolerance` from orthonormal or a
  /// reflection, since then it is not a rounded rotation but something else.
  static RigidTransform from_approximate_rotation(const Matrix3& approximate, const Vector3& translation,
                                                  Scalar tolerance = Scalar(1e-2)) {
    require(approximate.allFinite(), "rotation", "must be finite");
    const Eigen::JacobiSVD<Matrix3> svd(approximate, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Matrix3 nearest = svd.matrixU() * svd.matrixV().transpose();
    require((nearest - approximate).norm() <= tolerance, "rotation", "is ", (nearest - approximate).norm(),
            " from the nearest rotation (more than rounding)");
    return RigidTransform(nearest, translation);
  }

 private:
  Matrix3 rotation_;
  Vector3 translation_;
};

using RigidTransformd = RigidTransform<double>;
using RigidTransformf = RigidTransform<float>;

}  // namespace rigsense::geometry
