#include "rigsense/rig/skeleton_primitives.hpp"

#include <cmath>

#include "rigsense/body/features.hpp"

namespace rigsense::rig {
namespace {
const char* const kSkeletonPrimitives[] = {"getArmAngle",        "getBody",  "getBodyPose", "getHands",
                                           "identifyTrajectory", "trackHand"};

void append(std::vector<double>& out, const std::optional<Eigen::Vector3d>& p) {
  for (int k = 0; k < 3; ++k) out.push_back(p ? (*p)[k] : std::nan(""));
}
}  // namespace

body::Skeleton to_body_skeleton(const world::Skeleton& skeleton, double timestamp_s) {
  body::Skeleton out(body::JointSet::upper_body, timestamp_s);
  if (!skeleton.tracked) return out;
  for (int j = 0; j < world::kJointCount; ++j) {
    if (skeleton.joints[std::size_t(j)].allFinite()) out.set(j, skeleton.joints[std::size_t(j)]);
  }
  return out;
}

void write_skeleton_primitives(const body::Skeleton& s, double timestamp_s,
                               const std::vector<std::string>& sensors, body::WaveDetector& waving,
                               const Eigen::Vector3d& world_up, PrimitiveBoard& board) {
  if (s.usable_count() == 0) {
    invalidate_skeleton_primitives(timestamp_s, "no tracked skeleton", sensors, board);
    return;
  }
  auto entry = [&](std::vector<double> vector, bool valid) {
    BoardEntry e;
    e.vector = std::move(vector);
    e.timestamp_s = timestamp_s;
    e.valid = valid;
    e.sensors = sensors;
    return e;
  };
  const auto angles = body::arm_angles_deg(s, world_up);
  board.write("getArmAngle",
              entry({angles.begin(), angles.end()}, std::isfinite(angles[0]) || std::isfinite(angles[2])));
  const auto centre = body::body_centre(s);
  std::vector<double> body_vector;
  append(body_vector, centre);
  board.write("getBody", entry(body_vector, centre.has_value()));
  const body::Positions pose = body::body_pose(s);
  std::vector<double> pose_vector(pose.data(), pose.data() + pose.size());
  board.write("getBodyPose", entry(pose_vector, true));
  const auto hands = body::hands(s);
  std::vector<double> hands_vector;
  append(hands_vector, hands[0]);
  append(hands_vector, hands[1]);
  board.write("getHands", entry(hands_vector, hands[0] || hands[1]));
  const bool waving_now = waving.push(s);
  board.write("identifyTrajectory", entry({waving_now ? 1.0 : 0.0}, true));
  std::vector<double> hand_vector;
  append(hand_vector, hands[1]);
  board.write("trackHand", entry(hand_vector, hands[1].has_value()));
}

void invalidate_skeleton_primitives(double timestamp_s, const std::string& why,
                                    const std::vector<std::string>& sensors, PrimitiveBoard& board) {
  for (const char* function : kSkeletonPrimitives) {
    BoardEntry e;
    e.timestamp_s = timestamp_s;
    e.valid = false;
    e.note = why;
    e.sensors = sensors;
    board.write(function, e);
  }
}

}  // namespace rigsense::rig
