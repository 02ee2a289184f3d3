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

}  // namespace rigsense::rig
