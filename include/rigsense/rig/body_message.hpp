#pragma once
// The message an external body tracker sends the runner (the thesis's architecture: one tracking
// PC per Kinect, each publishing the bodies its SDK sees). ZeroMQ PUB -> the runner's SUB, two
// parts [topic, JSON payload], topic "/rigsense/bodies/<sensor id>". docs/runner.md ("External
// body trackers") is the reference; in short:
//   {"sensor": "kinect0",            the rig file's sensor id
//    "time_s": 1766524800.125,       capture time on the sender's wall clock (Unix seconds)
//    "device_time_s": 812.4,         optional: the device's own timestamp, passed through
//    "sequence": 17,                 optional: the sender's counter (a gap counts lost messages)
//    "joint_set": "kinect_v1",       kinect_v1 | kinect_v2 | azure_kinect | upper_body
//    "bodies": [{"id": 3, "tracking": "tracked",
//                "joints": {"ShoulderLeft": [x, y, z, confidence], ...}}]}
// Joints are named by the SDK of the joint set (joint_sets.hpp), in metres in the sensor frame;
// confidence in [0, 1] is optional (1 when absent): >= 0.5 tracked, (0, 0.5) inferred, 0 not.
//
// A fault in the message's frame (no sensor, no time, an unknown joint set, bodies not a list) makes
// the whole message malformed: parse_body_message throws InvalidArgument naming the field. A fault
// inside one body or joint (an unknown joint name, three numbers missing, NaN, a confidence of 2)
// drops that joint or body only; the message is kept and says what it dropped (`dropped`, `note`).
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "rigsense/body/skeleton.hpp"

namespace rigsense::rig {

inline constexpr std::string_view kBodyTopicPrefix = "/rigsense/bodies/";

/// The topic a tracker for `sensor_id` publishes on.
inline std::string body_topic(const std::string& sensor_id) {
  return std::string(kBodyTopicPrefix) + sensor_id;
}

struct TrackedBody {
  int id = 0;  ///< the tracker's body id, stable while it tracks that person
  body::TrackingState tracking = body::TrackingState::tracked;
  body::Skeleton skeleton_in_sensor;  ///< in the message's joint set, metres, sensor frame
};

struct BodyMessage {
  std::string sensor;
  double time_s = 0;  ///< sender's wall clock
  double device_time_s = std::numeric_limits<double>::quiet_NaN();
  std::int64_t sequence = -1;  ///< -1: the sender does not count
  body::JointSet joint_set = body::JointSet::kinect_v1;
  std::vector<TrackedBody> bodies;
  int dropped = 0;   ///< joints and bodies left out because they were malformed
  std::string note;  ///< the first of those, e.g. "bodies[0].joints.Elbow: unknown joint of kinect_v1"
};

/// Parses a payload; throws InvalidArgument ("body message: <field>: ...") when the message itself
/// is malformed. Never throws anything else.
BodyMessage parse_body_message(std::string_view payload);

/// The JSON payload of a message (what a C++ sender publishes; the inverse of parse_body_message
/// for every body and usable joint).
std::string body_message_json(const BodyMessage& message);

/// The tracker's tracking state as the message spells it ("not_tracked", "inferred", "tracked").
const char* tracking_state_name(body::TrackingState state);

}  // namespace rigsense::rig
