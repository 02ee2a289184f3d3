#pragma once
// The entries of the world state: what report 001 §2's global buffer (V1-V29) holds, as plain
// data in the world frame (metres, radians). Kernels write them, the primitives read them; none
// of these types depends on a kernel's header.
//
// World frame (docs/world.md): the front Kinect's skeleton space, as report 001 Table 5.1 uses it:
// x to the child's right (the sensor's left), y up, z out of the sensor towards the child.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "rigsense/geometry/rigid_transform.hpp"
#include "rigsense/world/skeleton.hpp"

namespace rigsense::world {

/// An entry with the time it describes (session clock, seconds) and whether it holds a value.
template <typename T>
struct Timed {
  T value{};
  double timestamp_s = 0;
  bool valid = false;
};

/// V4: eye centres (pupils) in the world frame.
struct Eyes {
  Eigen::Vector3d left_in_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d right_in_world = Eigen::Vector3d::Zero();
};

/// V5: head pose. The head frame is a camera at the head looking where the face points:
/// x to the child's right, y down (towards the chin), z forward (out of the nose).
struct HeadPose {
  geometry::RigidTransformd world_from_head;
  Eigen::Vector3d forward_in_world() const { return world_from_head.rotation().col(2); }
};

/// V7: eye gaze, a ray in the world frame (origin between the eyes, unit direction).
struct Gaze {
  Eigen::Vector3d origin_in_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_in_world = Eigen::Vector3d::UnitZ();
};

/// V8: the rig's transforms, one per sensor.
struct SensorPose {
  std::string sensor;
  geometry::RigidTransformd world_from_sensor;
};

/// V12: hand positions in the world frame.
struct Hands {
  Eigen::Vector3d left_in_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d right_in_world = Eigen::Vector3d::Zero();
};

/// V13: facial landmarks of the selected camera's image, pixels (u, v).
struct FaceLandmarks {
  int camera = -1;
  std::vector<Eigen::Vector2d> points_px;
};

/// V17: direction of the loudest sound, from the front Kinect. horizontal: positive towards the
/// child's right (world +x, the Kinect SDK's sign); vertical: positive up.
struct SoundDirection {
  double horizontal_rad = 0;
  double vertical_rad = 0;
  double level_db = -120;  ///< loudness of the sound, dB relative to full scale (0 = loudest)
  double confidence = 0;   ///< [0, 1]
};

/// V19: three points on the table top (the "desk point vector"), world frame.
struct TablePoints {
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero(), p2 = Eigen::Vector3d::Zero();
};

/// V30 (beyond report 001's V1-V29, which hold one child): a person in the room, tracked with a
/// stable id; one of them is the child (body::ChildSelector), whose skeleton is also V20.
struct Person {
  int id = 0;
  bool is_child = false;
  Skeleton skeleton_in_world;  ///< the latest one a sensor saw
  /// 0 while a sensor sees this person's body; else how long ago one last did (the person is hidden
  /// and its track kept: the child behind the therapist stays in V30, where it was last seen, until
  /// its track ends).
  double unseen_s = 0;
};

/// V21/V22/V25: one tracked object (toy) with its id.
struct TrackedObject {
  int id = -1;
  Eigen::Vector3d position_in_world = Eigen::Vector3d::Zero();
};

/// V26: one past position of an object.
struct ObjectSample {
  double timestamp_s = 0;
  Eigen::Vector3d position_in_world = Eigen::Vector3d::Zero();
};

/// V26: the history of one object id.
struct ObjectHistory {
  int id = -1;
  std::vector<ObjectSample> samples;  ///< oldest first
};

/// V29: one past skeleton (world frame).
struct SkeletonSample {
  double timestamp_s = 0;
  Skeleton skeleton_in_world;
};

/// V28: a recognised utterance.
struct Speech {
  int id = -1;       ///< index of the sentence in the recogniser's dictionary
  std::string text;  ///< what was recognised
};

}  // namespace rigsense::world
