#include "rigsense/rig/skeleton_conversion.hpp"

#include <cmath>

namespace rigsense::rig {

body::Skeleton to_body_skeleton(const world::Skeleton& skeleton, double timestamp_s) {
  body::Skeleton out(body::JointSet::upper_body, timestamp_s);
  if (!skeleton.tracked) return out;
  for (int j = 0; j < world::kJointCount; ++j) {
    if (skeleton.joints[std::size_t(j)].allFinite()) out.set(j, skeleton.joints[std::size_t(j)]);
  }
  return out;
}

world::Skeleton to_world_skeleton(const body::Skeleton& skeleton) {
  world::Skeleton out;
  for (int j = 0; j < world::kJointCount; ++j) {
    out.joints[std::size_t(j)] = j < skeleton.size() && skeleton.usable(j)
                                     ? skeleton.position(j)
                                     : Eigen::Vector3d::Constant(std::nan(""));
  }
  out.tracked = skeleton.usable_count() > 0;
  return out;
}

}  // namespace rigsense::rig
