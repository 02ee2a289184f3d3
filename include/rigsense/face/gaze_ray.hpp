#pragma once
// The gaze ray in the world (report 001 §3.1 and §5): its origin is the eye's 3D position (the
// pupil pixel at the depth measured there, back-projected by eq 5-2 and moved by the rig's
// world_from_cam, eq 5-3), its direction the head's rotation composed with the eye angles.
// Also where a ray meets a plane such as the table (F11/F12 getHeadGaze: the point on a flat
// surface the head or the eye looks at).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cmath>
#include <optional>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/gaze_angles.hpp"
#include "rigsense/geometry/camera.hpp"
#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::face {

struct Ray {
  Eigen::Vector3d origin_in_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_in_world = Eigen::Vector3d::UnitZ();  ///< unit length
};

/// A plane n · x = offset in the world frame (n unit length).
struct Plane {
  Eigen::Vector3d normal_in_world = Eigen::Vector3d::UnitZ();
  double offset_m = 0;

  /// Through three points (the desk points V19); throws when they are (nearly) collinear.
  static Plane through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    require(a.allFinite() && b.allFinite() && c.allFinite(), "points", "must be finite");
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double scale = std::max({(b - a).norm(), (c - a).norm(), 1e-12});
    require(n.norm() > 1e-9 * scale * scale, "points", "must not be collinear");
    Plane plane;
    plane.normal_in_world = n.normalized();
    plane.offset_m = plane.normal_in_world.dot(a);
    return plane;
  }
};

/// The gaze ray of one eye: pupil pixel + depth (metres along the optical axis) in `camera`,
/// `world_from_cam` the camera's pose in the rig, `world_from_head_rotation` the head's rotation
/// (head frame: z out of the face, y to the chin), `eye` the angles of eq 3-4.
/// Returns nullopt when the depth is not a positive finite number (no depth at the pupil).
inline std::optional<Ray> gaze_ray_in_world(const geometry::PinholeCamera<double>& camera,
                                            const geometry::RigidTransform<double>& world_from_cam,
                                            const cv::Point2d& pupil_px, double depth_m,
                                            const Eigen::Matrix3d& world_from_head_rotation,
                                            const EyeAngles& eye) {
  require(std::isfinite(pupil_px.x) && std::isfinite(pupil_px.y), "pupil_xy", "must be finite");
  if (!(std::isfinite(depth_m) && depth_m > 0)) return std::nullopt;
  const Eigen::Vector3d eye_in_cam = camera.unproject(Eigen::Vector2d(pupil_px.x, pupil_px.y), depth_m);
  if (!eye_in_cam.allFinite()) return std::nullopt;
  Ray ray;
  ray.origin_in_world = world_from_cam * eye_in_cam;
  ray.direction_in_world = gaze_direction_in_world(world_from_head_rotation, eye);
  return ray;
}

/// The head-gaze ray (F11/F12 without the eyes): from the head's position along its z axis.
inline Ray head_gaze_ray(const geometry::RigidTransform<double>& world_from_head) {
  return {world_from_head.translation(), world_from_head.rotation().col(2).normalized()};
}

/// Where `ray` meets `plane` in front of its origin; nullopt when it runs parallel to the plane
/// (within `min_cos` of grazing) or the plane is behind.
inline std::optional<Eigen::Vector3d> intersect_plane(const Ray& ray, const Plane& plane,
                                                      double min_cos = 1e-6) {
  require(ray.origin_in_world.allFinite() && ray.direction_in_world.allFinite() &&
              ray.direction_in_world.norm() > 0,
          "ray", "must be finite with a non-zero direction");
  require(
      plane.normal_in_world.allFinite() && plane.normal_in_world.norm() > 0 && std::isfinite(plane.offset_m),
      "plane", "must be finite with a non-zero normal");
  const Eigen::Vector3d d = ray.direction_in_world.normalized(), n = plane.normal_in_world.normalized();
  const double offset = plane.offset_m / plane.normal_in_world.norm();
  const double along = n.dot(d);
  if (std::abs(along) < min_cos) return std::nullopt;
  const double t = (offset - n.dot(ray.origin_in_world)) / along;
  if (!(t > 0)) return std::nullopt;
  return Eigen::Vector3d(ray.origin_in_world + t * d);
}

}  // namespace rigsense::face
