#pragma once
// Report 001 eq 5-4: a 2-D facial point seen by one camera, lifted to 3-D by borrowing the depth
// of a reference point whose world position is known (the head centre):
//   P_C = cam_from_world * P_W                       (the reference in the camera frame)
//   X'_C / (u - u0) = Y'_C / (v - v0) = Z'_PC / f,  Z'_C = Z'_PC = P_C.z
//   x_in_world = world_from_cam * X'_C
#include <Eigen/Core>
#include <optional>

#include "rigsense/geometry/camera.hpp"
#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::geometry {

/// The world point of `pixel` at the depth (camera z) of `reference_in_world`; nullopt when the
/// reference is on or behind the camera plane (no depth to borrow) or the pixel cannot be
/// undistorted.
template <typename Scalar>
std::optional<Eigen::Matrix<Scalar, 3, 1>> point_at_reference_depth(
    const Eigen::Matrix<Scalar, 2, 1>& pixel, const PinholeCamera<Scalar>& camera,
    const RigidTransform<Scalar>& world_from_cam, const Eigen::Matrix<Scalar, 3, 1>& reference_in_world) {
  require(pixel.allFinite(), "pixel", "must be finite");
  require(reference_in_world.allFinite(), "reference_in_world", "must be finite");
  const Eigen::Matrix<Scalar, 3, 1> reference_in_cam = world_from_cam.inverse() * reference_in_world;
  if (!(reference_in_cam.z() > 0)) return std::nullopt;
  const Eigen::Matrix<Scalar, 3, 1> x_in_cam = camera.unproject(pixel, reference_in_cam.z());
  if (!x_in_cam.allFinite()) return std::nullopt;
  return world_from_cam * x_in_cam;
}

}  // namespace rigsense::geometry
