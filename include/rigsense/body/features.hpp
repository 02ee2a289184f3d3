#pragma once
// Per-frame body features (report 001 §3.2 and §4: getArmAngle F2, getBody F3, getBodyPose F4,
// getHands F9):
//  - the body frame: origin at the shoulder centre, x along the shoulders (person's left -> right,
//    made horizontal), y up, z = x × y ... chosen so that z points where the person faces;
//  - pairwise relative joint positions in the body frame divided by the shoulder width (report 001:
//    "normalized so that the motion is invariant to the initial body orientation and the body size");
//  - arm elevation and azimuth of the upper arms (shoulder -> elbow), degrees at this edge only:
//    elevation = asin(u·up / |u|) (-90 hanging down, 0 horizontal, +90 straight up);
//    azimuth = atan2(u·outward, u·forward) in the horizontal plane (0 forward, +90 out to the arm's
//    own side, ±180 backward), outward = -x for the left arm and +x for the right arm;
//  - the body centre (mean of the usable torso joints) and the hands.
// Functions return std::nullopt when a joint they need is not usable (an expected miss).
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "rigsense/body/skeleton.hpp"

namespace rigsense::body {

/// The up direction of the frame the skeletons are in (+y for Kinect camera space).
inline Eigen::Vector3d default_up() { return Eigen::Vector3d::UnitY(); }

struct BodyFrame {
  Eigen::Vector3d origin_m;  ///< the shoulder centre
  Eigen::Matrix3d axes;      ///< columns: lateral (left -> right), up, forward (where the body faces)
  double shoulder_width_m;   ///< |shoulder_right - shoulder_left|
  /// A point of the skeleton's frame in the body frame (unscaled).
  Eigen::Vector3d to_body(const Eigen::Vector3d& point) const {
    return axes.transpose() * (point - origin_m);
  }
};

/// Shoulder centre: the joint where the set has it, else the midpoint of the shoulders.
inline std::optional<Eigen::Vector3d> shoulder_centre(const Skeleton& s) {
  if (s.usable(Joint::spine_shoulder)) return s.position(Joint::spine_shoulder);
  if (s.usable(Joint::shoulder_left) && s.usable(Joint::shoulder_right)) {
    return 0.5 * (s.position(Joint::shoulder_left) + s.position(Joint::shoulder_right));
  }
  return std::nullopt;
}

/// The body frame, or nullopt without both shoulders (or with shoulders along `up`).
inline std::optional<BodyFrame> body_frame(const Skeleton& s, const Eigen::Vector3d& up = default_up()) {
  if (!s.usable(Joint::shoulder_left) || !s.usable(Joint::shoulder_right)) return std::nullopt;
  const Eigen::Vector3d up_unit = up.normalized();
  const Eigen::Vector3d across = s.position(Joint::shoulder_right) - s.position(Joint::shoulder_left);
  Eigen::Vector3d lateral = across - across.dot(up_unit) * up_unit;
  if (lateral.norm() < 1e-6) return std::nullopt;
  lateral.normalize();
  BodyFrame frame;
  frame.origin_m = *shoulder_centre(s);
  frame.axes.col(0) = lateral;
  frame.axes.col(1) = up_unit;
  // A person facing a Kinect (facing -z) has left -> right along +x: up × lateral = -z. Right-handed.
  frame.axes.col(2) = up_unit.cross(lateral);
  frame.shoulder_width_m = across.norm();
  return frame;
}

/// Report 001's feature: p_i - p_j for every pair i < j of the set's joints, in the body frame,
/// divided by the shoulder width; pairs with an unusable joint are NaN. Layout: (pairs, 3), pairs
/// in the order (0,1), (0,2), ..., (n-2, n-1).
inline std::optional<Positions> relative_positions(const Skeleton& s,
                                                   const Eigen::Vector3d& up = default_up()) {
  const auto frame = body_frame(s, up);
  if (!frame || frame->shoulder_width_m < 1e-6) return std::nullopt;
  const int n = s.size();
  Positions out(n * (n - 1) / 2, 3);
  const Eigen::Matrix3d rotation = frame->axes.transpose() / frame->shoulder_width_m;
  int row = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j, ++row) {
      if (s.usable(i) && s.usable(j)) {
        out.row(row) = (rotation * (s.positions_m.row(i) - s.positions_m.row(j)).transpose()).transpose();
      } else {
        out.row(row).setConstant(std::nan(""));
      }
    }
  }
  return out;
}

struct ArmAngle {
  double elevation_rad;
  double azimuth_rad;
};

/// Angles of the upper arm (shoulder -> elbow) of one side; nullopt without both and a body frame.
inline std::optional<ArmAngle> arm_angle(const Skeleton& s, bool left,
                                         const Eigen::Vector3d& up = default_up()) {
  const auto frame = body_frame(s, up);
  const Joint shoulder = left ? Joint::shoulder_left : Joint::shoulder_right;
  const Joint elbow = left ? Joint::elbow_left : Joint::elbow_right;
  if (!frame || !s.usable(shoulder) || !s.usable(elbow)) return std::nullopt;
  const Eigen::Vector3d u = frame->axes.transpose() * (s.position(elbow) - s.position(shoulder));
  const double length = u.norm();
  if (length < 1e-9) return std::nullopt;
  const double outward = left ? -u.x() : u.x();
  return ArmAngle{std::asin(std::clamp(u.y() / length, -1.0, 1.0)), std::atan2(outward, u.z())};
}

/// getArmAngle (F2) layout: [left_elevation, left_azimuth, right_elevation, right_azimuth] in
/// degrees; NaN for an arm whose joints are not usable.
inline std::array<double, 4> arm_angles_deg(const Skeleton& s, const Eigen::Vector3d& up = default_up()) {
  constexpr double kDeg = 180.0 / M_PI;
  std::array<double, 4> out;
  out.fill(std::nan(""));
  if (const auto l = arm_angle(s, true, up)) out[0] = l->elevation_rad * kDeg, out[1] = l->azimuth_rad * kDeg;
  if (const auto r = arm_angle(s, false, up))
    out[2] = r->elevation_rad * kDeg, out[3] = r->azimuth_rad * kDeg;
  return out;
}

/// getBody (F3): mean of the usable torso joints (spine base, spine mid, shoulder centre; the
/// shoulders when the set has no spine).
inline std::optional<Eigen::Vector3d> body_centre(const Skeleton& s) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (Joint joint : {Joint::spine_base, Joint::spine_mid, Joint::spine_shoulder}) {
    if (s.usable(joint)) sum += s.position(joint), ++n;
  }
  if (n == 0) {
    if (const auto c = shoulder_centre(s)) return c;
    return std::nullopt;
  }
  return Eigen::Vector3d(sum / n);
}

/// getHands (F9): [left, right]; nullopt for a hand that is not usable.
inline std::array<std::optional<Eigen::Vector3d>, 2> hands(const Skeleton& s) {
  std::array<std::optional<Eigen::Vector3d>, 2> out;
  if (s.usable(Joint::hand_left)) out[0] = s.position(Joint::hand_left);
  if (s.usable(Joint::hand_right)) out[1] = s.position(Joint::hand_right);
  return out;
}

/// Angle at joint b between b->a and b->c in radians (pi = straight); nullopt if one is unusable.
inline std::optional<double> joint_angle(const Skeleton& s, Joint a, Joint b, Joint c) {
  if (!s.usable(a) || !s.usable(b) || !s.usable(c)) return std::nullopt;
  const Eigen::Vector3d u = s.position(a) - s.position(b), v = s.position(c) - s.position(b);
  if (u.norm() < 1e-9 || v.norm() < 1e-9) return std::nullopt;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

/// getBodyPose (F4): the 10 upper-body joints in the report's order, (10, 3); NaN where missing.
inline Positions body_pose(const Skeleton& s) {
  const Skeleton upper = convert(s, JointSet::upper_body);
  Positions out = upper.positions_m;
  for (int j = 0; j < upper.size(); ++j) {
    if (!upper.usable(j)) out.row(j).setConstant(std::nan(""));
  }
  return out;
}

}  // namespace rigsense::body
