#pragma once
// The 10 upper-body joints of report 001 §3.2 / §4.4 (upJoints, getBodyPose), in the seed's order.
// Plain data: the body kernels (issue on skeletons) write these; the world state and the primitives
// read them without depending on those kernels' headers.
#include <Eigen/Core>
#include <array>
#include <string_view>

namespace rigsense::world {

enum class Joint : int {
  shoulder_centre = 0,
  head,
  left_shoulder,
  left_elbow,
  left_wrist,
  left_hand,
  right_shoulder,
  right_elbow,
  right_wrist,
  right_hand,
};
inline constexpr int kJointCount = 10;

/// Joint names as they appear in CSV headers (skeleton streams, ground truth).
inline constexpr std::array<std::string_view, kJointCount> kJointNames = {
    "shoulder_centre", "head",           "left_shoulder", "left_elbow",  "left_wrist",
    "left_hand",       "right_shoulder", "right_elbow",   "right_wrist", "right_hand"};

/// One skeleton: joint positions in one frame (metres), tracked or not.
struct Skeleton {
  std::array<Eigen::Vector3d, kJointCount> joints{};  ///< indexed by Joint
  bool tracked = false;
  /// Whose: a sensor's body id in a sensor frame, a person id (world::Person) in the world; -1 unknown.
  int id = -1;

  const Eigen::Vector3d& operator[](Joint joint) const { return joints[static_cast<int>(joint)]; }
  Eigen::Vector3d& operator[](Joint joint) { return joints[static_cast<int>(joint)]; }
};

}  // namespace rigsense::world
