// F1-F25 over one world snapshot for the runner (include/rigsense/rig/primitive_evaluation.hpp).
#include "rigsense/rig/primitive_evaluation.hpp"

#include <algorithm>
#include <cmath>

namespace rigsense::rig {
namespace {

using namespace rigsense::world;

template <typename Result>
EvaluatedPrimitive evaluated(const char* function, const Result& r, std::vector<std::string> inputs) {
  EvaluatedPrimitive e;
  e.function = function;
  e.success = r.success;
  e.timestamp_s = r.timestamp_s;
  e.vector = r.encode();
  e.inputs = std::move(inputs);
  return e;
}

/// The object with the lowest id (F15, F25), if any.
const TrackedObject* first_object(const WorldSnapshot& s) {
  if (!s.objects.valid || s.objects.value.empty()) return nullptr;
  return &*std::min_element(s.objects.value.begin(), s.objects.value.end(),
                            [](const TrackedObject& a, const TrackedObject& b) { return a.id < b.id; });
}

/// F14's region: around the table top (its three points' centre +-1 m across, 0.05 m below to
/// 0.3 m above), or everything when the table is unknown.
Region table_region(const WorldSnapshot& s, const Eigen::Vector3d& up) {
  Region region;
  if (!s.table.valid) return region;
  const TablePoints& t = s.table.value;
  const Eigen::Vector3d centre = (t.p0 + t.p1 + t.p2) / 3.0;
  const double height = centre.dot(up.normalized());
  for (int k = 0; k < 3; ++k) {
    if (std::abs(up.normalized()[k]) > 0.9) {  // the vertical axis (y in the world frame)
      region.min_in_world[k] = height - 0.05;
      region.max_in_world[k] = height + 0.3;
    } else {
      region.min_in_world[k] = centre[k] - 1.0;
      region.max_in_world[k] = centre[k] + 1.0;
    }
  }
  return region;
}

}  // namespace

std::vector<EvaluatedPrimitive> evaluate_primitives(const WorldSnapshot& s,
                                                    const PublishedPrimitiveArguments& a) {
  const PrimitiveOptions& o = a.options;
  std::vector<EvaluatedPrimitive> out;
  out.reserve(26);
  out.push_back(evaluated("checkMutualGaze", check_mutual_gaze(s, o), {"gaze", "robot_head"}));
  out.push_back(evaluated("getArmAngle", get_arm_angle(s, o), {"skeleton"}));
  out.push_back(evaluated("getBody", get_body(s), {"skeleton"}));
  out.push_back(evaluated("getBodyPose", get_body_pose(s), {"skeleton"}));
  out.push_back(evaluated("getEyeGaze", get_eye_gaze(s), {"gaze"}));
  out.push_back(evaluated("getEyes", get_eyes(s), {"eyes"}));
  out.push_back(evaluated("getFaces", get_faces(s), {"faces"}));
  out.push_back(evaluated("getGripLocation", get_grip_location(s, -1, o), {"objects"}));
  out.push_back(evaluated("getHands", get_hands(s), {"skeleton"}));
  out.push_back(evaluated("getHead", get_head(s), {"head"}));
  out.push_back(
      evaluated("getHeadGaze1", get_head_gaze_on_plane(s, std::nullopt, o), {"head_pose", "table"}));
  out.push_back(evaluated("getHeadGaze2", get_head_gaze(s), {"head_pose"}));
  out.push_back(evaluated("getObjects1", get_objects(s), {"objects"}));
  out.push_back(evaluated("getObjects2", get_objects_in_region(s, table_region(s, o.up_in_world)),
                          {"objects", "table"}));
  const TrackedObject* first = first_object(s);
  DistanceResult distance;
  if (first) distance = get_object_table_distance(s, first->position_in_world, o);
  out.push_back(evaluated("getObjectTableDistance", distance, {"objects", "table"}));
  out.push_back(evaluated("getSoundDirection", get_sound_direction(s, a.sound_threshold_db, o), {"sound"}));
  if (!out.back().success && s.sound.valid) out.back().note = "below the sound_level threshold";
  out.push_back(evaluated("identifyFace", identify_face(s), {"face_id"}));
  out.push_back(evaluated("identifyFaceExpression", identify_face_expression(s), {"expression_id"}));
  IdResult object_in_hand;
  const Eigen::Vector3d right_hand = s.skeleton.value[Joint::right_hand];
  if (s.skeleton.valid && right_hand.allFinite()) object_in_hand = identify_object(s, right_hand, o);
  out.push_back(evaluated("identifyObject", object_in_hand, {"objects", "skeleton"}));
  out.push_back(evaluated("identifyTrajectory", identify_trajectory(s, o), {"skeleton"}));
  out.push_back(evaluated("identifyVoice", identify_voice(s), {"voice_id"}));
  const SpeechResult speech = recognize_speech(s);
  out.push_back(evaluated("recognizeSpeech", speech, {"speech"}));
  out.back().text = speech.text;
  out.push_back(evaluated("trackFace", track_face(s), {"faces"}));
  out.push_back(evaluated("trackHand", track_hand(s, a.tracked_hand), {"skeleton"}));
  PointResult tracked_object;
  if (first) tracked_object = track_object(s, first->id);
  out.push_back(evaluated("trackObject", tracked_object, {"objects"}));
  EvaluatedPrimitive camera;
  camera.function = "selectedCamera";
  camera.success = s.selected_camera.valid;
  camera.timestamp_s = s.selected_camera.timestamp_s;
  camera.vector = {double(s.selected_camera.value)};
  camera.inputs = {"selected_camera"};
  out.push_back(std::move(camera));
  return out;
}

}  // namespace rigsense::rig
