#pragma once
// The person the synthetic source shows: the 10 upper-body joints (world::Joint order) of someone
// walking back and forth along the world x axis, 2.5 m in front of the world origin, waving the
// right hand for 3 s out of every 8. Tests of the fuser compare against it, so it is a pure
// function of time.
#include <cmath>

#include "rigsense/world/skeleton.hpp"

namespace rigsense::rig {

inline world::Skeleton synthetic_person_in_world(double time_s) {
  using world::Joint;
  // World frame of the Kinect convention: x right, y up, z away from the front sensor.
  const double x = 1.0 * std::sin(2 * M_PI * time_s / 10.0);
  const Eigen::Vector3d shoulder_centre(x, 0.5, 2.5);
  const double wave = std::sin(2 * M_PI * time_s / 1.5) * (std::fmod(time_s, 8.0) < 3.0 ? 1.0 : 0.0);
  world::Skeleton s;
  s.tracked = true;
  s[Joint::shoulder_centre] = shoulder_centre;
  s[Joint::head] = shoulder_centre + Eigen::Vector3d(0, 0.2, 0);
  s[Joint::left_shoulder] = shoulder_centre + Eigen::Vector3d(-0.18, -0.02, 0);
  s[Joint::left_elbow] = shoulder_centre + Eigen::Vector3d(-0.22, -0.28, 0);
  s[Joint::left_wrist] = shoulder_centre + Eigen::Vector3d(-0.24, -0.5, 0);
  s[Joint::left_hand] = shoulder_centre + Eigen::Vector3d(-0.25, -0.58, 0);
  s[Joint::right_shoulder] = shoulder_centre + Eigen::Vector3d(0.18, -0.02, 0);
  s[Joint::right_elbow] = shoulder_centre + Eigen::Vector3d(0.3, 0.1, 0);
  s[Joint::right_wrist] = shoulder_centre + Eigen::Vector3d(0.32 + 0.12 * wave, 0.35, 0);
  s[Joint::right_hand] = shoulder_centre + Eigen::Vector3d(0.33 + 0.15 * wave, 0.43, 0);
  return s;
}

/// The k-th other person (k >= 1) a synthetic source shows beside the first: an adult seated
/// 1.9 m + 0.7 (k - 1) m to the first's right (never nearer than 0.9 m to them), swaying a little,
/// hands in the lap. Further from the world origin than the first, so the child rules pick the first.
inline world::Skeleton synthetic_adult_in_world(double time_s, int k) {
  using world::Joint;
  const double sway = 0.05 * std::sin(2 * M_PI * time_s / 4.0 + k);
  const Eigen::Vector3d shoulder_centre(1.9 + 0.7 * (k - 1) + sway, 0.75, 2.6);
  world::Skeleton s;
  s.tracked = true;
  s.id = k + 1;
  s[Joint::shoulder_centre] = shoulder_centre;
  s[Joint::head] = shoulder_centre + Eigen::Vector3d(0, 0.25, 0);
  for (const double side : {-1.0, 1.0}) {
    const bool left = side < 0;
    s[left ? Joint::left_shoulder : Joint::right_shoulder] =
        shoulder_centre + Eigen::Vector3d(0.2 * side, -0.03, 0);
    s[left ? Joint::left_elbow : Joint::right_elbow] =
        shoulder_centre + Eigen::Vector3d(0.24 * side, -0.3, -0.05);
    s[left ? Joint::left_wrist : Joint::right_wrist] =
        shoulder_centre + Eigen::Vector3d(0.15 * side, -0.4, -0.3);
    s[left ? Joint::left_hand : Joint::right_hand] =
        shoulder_centre + Eigen::Vector3d(0.12 * side, -0.42, -0.38);
  }
  return s;
}

}  // namespace rigsense::rig
