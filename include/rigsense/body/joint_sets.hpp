#pragma once
// The joint sets that exist: Kinect SDK v1 (20 joints, NUI_SKELETON_POSITION order), Kinect SDK
// v2 (25 joints, JointType order), the Azure Kinect Body Tracking SDK (32 joints, k4abt_joint_id_t
// order) and the reports' 10-joint upper body (report 001 §4, getBodyPose: shoulder centre, head,
// left shoulder/elbow/wrist/hand, right shoulder/elbow/wrist/hand).
// Every set is a list of canonical joints, so conversion between sets is a look-up by joint.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::body {

/// Canonical joints (the union of all sets). "left"/"right" are the person's own sides.
enum class Joint : int {
  spine_base,      ///< v1 HipCenter, v2 SpineBase
  spine_mid,       ///< v1 Spine, v2 SpineMid
  spine_shoulder,  ///< v1 ShoulderCenter, v2 SpineShoulder, upper body "shoulder centre"
  neck,            ///< v2 only
  head,
  shoulder_left,
  elbow_left,
  wrist_left,
  hand_left,
  shoulder_right,
  elbow_right,
  wrist_right,
  hand_right,
  hip_left,
  knee_left,
  ankle_left,
  foot_left,
  hip_right,
  knee_right,
  ankle_right,
  foot_right,
  hand_tip_left,   ///< v2 only
  thumb_left,      ///< v2 only
  hand_tip_right,  ///< v2 only
  thumb_right,     ///< v2 only
  spine_chest,     ///< Azure SPINE_CHEST (between spine_mid and the neck; no v1/v2 joint)
  clavicle_left,   ///< Azure only
  clavicle_right,  ///< Azure only
  nose,            ///< Azure only
  eye_left,        ///< Azure only
  ear_left,        ///< Azure only
  eye_right,       ///< Azure only
  ear_right,       ///< Azure only
  count
};

enum class JointSet : int { kinect_v1, kinect_v2, upper_body, azure_kinect };

namespace detail {
struct JointSetTable {
  const char* name;
  std::vector<Joint> joints;
  std::vector<const char*> sdk_names;
};

inline const JointSetTable& table(JointSet set) {
  using J = Joint;
  static const JointSetTable v1{
      "kinect_v1",
      {J::spine_base,  J::spine_mid,  J::spine_shoulder, J::head,           J::shoulder_left,
       J::elbow_left,  J::wrist_left, J::hand_left,      J::shoulder_right, J::elbow_right,
       J::wrist_right, J::hand_right, J::hip_left,       J::knee_left,      J::ankle_left,
       J::foot_left,   J::hip_right,  J::knee_right,     J::ankle_right,    J::foot_right},
      {"HipCenter", "Spine",         "ShoulderCenter", "Head",       "ShoulderLeft", "ElbowLeft", "WristLeft",
       "HandLeft",  "ShoulderRight", "ElbowRight",     "WristRight", "HandRight",    "HipLeft",   "KneeLeft",
       "AnkleLeft", "FootLeft",      "HipRight",       "KneeRight",  "AnkleRight",   "FootRight"}};
  static const JointSetTable v2{
      "kinect_v2",
      {J::spine_base,     J::spine_mid,     J::neck,       J::head,           J::shoulder_left,
       J::elbow_left,     J::wrist_left,    J::hand_left,  J::shoulder_right, J::elbow_right,
       J::wrist_right,    J::hand_right,    J::hip_left,   J::knee_left,      J::ankle_left,
       J::foot_left,      J::hip_right,     J::knee_right, J::ankle_right,    J::foot_right,
       J::spine_shoulder, J::hand_tip_left, J::thumb_left, J::hand_tip_right, J::thumb_right},
      {"SpineBase",     "SpineMid",    "Neck",      "Head",          "ShoulderLeft",
       "ElbowLeft",     "WristLeft",   "HandLeft",  "ShoulderRight", "ElbowRight",
       "WristRight",    "HandRight",   "HipLeft",   "KneeLeft",      "AnkleLeft",
       "FootLeft",      "HipRight",    "KneeRight", "AnkleRight",    "FootRight",
       "SpineShoulder", "HandTipLeft", "ThumbLeft", "HandTipRight",  "ThumbRight"}};
  // Azure Kinect Body Tracking SDK (K4ABT_JOINT_* without the prefix). It has no joint at the v1
  // ShoulderCenter / v2 SpineShoulder: convert() stands NECK in for it (inferred).
  static const JointSetTable azure{
      "azure_kinect",
      {J::spine_base,    J::spine_mid,      J::spine_chest,    J::neck,        J::clavicle_left,
       J::shoulder_left, J::elbow_left,     J::wrist_left,     J::hand_left,   J::hand_tip_left,
       J::thumb_left,    J::clavicle_right, J::shoulder_right, J::elbow_right, J::wrist_right,
       J::hand_right,    J::hand_tip_right, J::thumb_right,    J::hip_left,    J::knee_left,
       J::ankle_left,    J::foot_left,      J::hip_right,      J::knee_right,  J::ankle_right,
       J::foot_right,    J::head,           J::nose,           J::eye_left,    J::ear_left,
       J::eye_right,     J::ear_right},
      {"PELVIS",         "SPINE_NAVEL", "SPINE_CHEST", "NECK",         "CLAVICLE_LEFT", "SHOULDER_LEFT",
       "ELBOW_LEFT",     "WRIST_LEFT",  "HAND_LEFT",   "HANDTIP_LEFT", "THUMB_LEFT",    "CLAVICLE_RIGHT",
       "SHOULDER_RIGHT", "ELBOW_RIGHT", "WRIST_RIGHT", "HAND_RIGHT",   "HANDTIP_RIGHT", "THUMB_RIGHT",
       "HIP_LEFT",       "KNEE_LEFT",   "ANKLE_LEFT",  "FOOT_LEFT",    "HIP_RIGHT",     "KNEE_RIGHT",
       "ANKLE_RIGHT",    "FOOT_RIGHT",  "HEAD",        "NOSE",         "EYE_LEFT",      "EAR_LEFT",
       "EYE_RIGHT",      "EAR_RIGHT"}};
  static const JointSetTable upper{
      "upper_body",
      {J::spine_shoulder, J::head, J::shoulder_left, J::elbow_left, J::wrist_left, J::hand_left,
       J::shoulder_right, J::elbow_right, J::wrist_right, J::hand_right},
      {"ShoulderCenter", "Head", "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft", "ShoulderRight",
       "ElbowRight", "WristRight", "HandRight"}};
  switch (set) {
    case JointSet::kinect_v1:
      return v1;
    case JointSet::kinect_v2:
      return v2;
    case JointSet::upper_body:
      return upper;
    case JointSet::azure_kinect:
      return azure;
  }
  throw InvalidArgument("joint_set: unknown value " + std::to_string(int(set)));
}
}  // namespace detail

/// Number of joints in the set (20, 25, 10, 32).
inline int joint_count(JointSet set) { return int(detail::table(set).joints.size()); }

/// The set's name as the Python API spells it: "kinect_v1", "kinect_v2", "upper_body", "azure_kinect".
inline std::string joint_set_name(JointSet set) { return detail::table(set).name; }

/// Parses "kinect_v1" | "kinect_v2" | "upper_body" | "azure_kinect" (also "v1", "v2", "upper_body_10",
/// "azure");
/// throws InvalidArgument naming the value and the names there are.
inline JointSet joint_set_from_name(const std::string& name, const char* argument = "joint_set") {
  if (name == "kinect_v1" || name == "v1") return JointSet::kinect_v1;
  if (name == "kinect_v2" || name == "v2") return JointSet::kinect_v2;
  if (name == "upper_body" || name == "upper_body_10") return JointSet::upper_body;
  if (name == "azure_kinect" || name == "azure") return JointSet::azure_kinect;
  throw InvalidArgument(std::string(argument) + ": unknown joint set '" + name +
                        "' (known: kinect_v1, kinect_v2, upper_body, azure_kinect)");
}

/// The canonical joint at `index` of the set.
inline Joint joint_at(JointSet set, int index) {
  const auto& joints = detail::table(set).joints;
  require(index >= 0 && index < int(joints.size()), "index", "out of range for ", joint_set_name(set), ": ",
          index);
  return joints[std::size_t(index)];
}

/// The SDK's name of the joint at `index` ("HipCenter", "SpineBase", ...).
inline std::string joint_name(JointSet set, int index) {
  (void)joint_at(set, index);
  return detail::table(set).sdk_names[std::size_t(index)];
}

/// Index of `joint` in the set, or -1 when the set does not have it (e.g. Neck in Kinect v1).
inline int joint_index(JointSet set, Joint joint) {
  const auto& joints = detail::table(set).joints;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i] == joint) return int(i);
  }
  return -1;
}

/// Index of `joint`; throws InvalidArgument when the set lacks it (for joints a kernel needs).
inline int require_joint(JointSet set, Joint joint, const char* argument = "joint_set") {
  const int index = joint_index(set, joint);
  require(index >= 0, argument, joint_set_name(set), " lacks a joint this kernel needs (canonical index ",
          int(joint), ")");
  return index;
}

/// Index of the joint whose SDK name is `name` in the set, or -1.
inline int joint_index_by_name(JointSet set, std::string_view name) {
  const auto& names = detail::table(set).sdk_names;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (name == names[i]) return int(i);
  }
  return -1;
}

/// True when the set has the leg joints (hips, knees, ankles).
inline bool has_legs(JointSet set) { return joint_index(set, Joint::knee_left) >= 0; }

}  // namespace rigsense::body
