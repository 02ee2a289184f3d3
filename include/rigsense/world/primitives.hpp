#pragma once
// The 25 perception primitives of report 001 Table 2.1 (F1-F25) as functions over a world
// snapshot. Each returns a typed result whose encode() gives the vector layout of report 001 §4.4
// (positions in metres, angles in degrees: the layouts' edge is the one place degrees appear).
// A result with success = false encodes as an empty vector ("no data is output", §4.4), except
// the layouts that carry a state, which encode state 0.
// docs/primitives.md maps every primitive to its inputs, its layout and the kernel behind it.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/audio/sound_side.hpp"
#include "rigsense/world/state.hpp"

namespace rigsense::world {

// --- result types -------------------------------------------------------------------------------

/// A point or a direction, layout [x, y, z].
struct PointResult {
  bool success = false;
  double timestamp_s = 0;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  std::vector<double> encode() const;
};

/// F1 layout [state]: 1 mutual gaze, 0 not (or unknown).
struct MutualGazeResult {
  bool success = false;  ///< gaze and robot head were both known
  double timestamp_s = 0;
  bool mutual_gaze = false;
  double angle_to_robot_rad = 0;  ///< between the gaze ray and the ray to the robot head
  std::vector<double> encode() const;
};

/// F2 layout [left_elevation, left_azimuth, right_elevation, right_azimuth] in degrees.
/// Elevation: angle of the upper arm (shoulder->elbow) from hanging straight down (0) through
/// horizontal (90) to straight up (180). Azimuth: in the horizontal plane, from pointing out to
/// the side (0) towards the front of the body (+90).
struct ArmAngleResult {
  bool success = false;
  double timestamp_s = 0;
  double left_elevation_rad = 0, left_azimuth_rad = 0, right_elevation_rad = 0, right_azimuth_rad = 0;
  std::vector<double> encode() const;
};

/// F4 layout: 30 values, the 10 joints in Joint order.
struct BodyPoseResult {
  bool success = false;
  double timestamp_s = 0;
  Skeleton skeleton_in_world;
  std::vector<double> encode() const;
};

/// F6 layout [left.x, left.y, left.z, right.x, right.y, right.z]; F9 the same for hands.
struct PairResult {
  bool success = false;
  double timestamp_s = 0;
  Eigen::Vector3d left = Eigen::Vector3d::Zero(), right = Eigen::Vector3d::Zero();
  std::vector<double> encode() const;
};

/// F7 / F14 layout [N, p1.x, p1.y, p1.z, ..., pN.x, pN.y, pN.z].
struct PointsResult {
  bool success = false;
  double timestamp_s = 0;
  std::vector<Eigen::Vector3d> points;
  std::vector<int> ids;  ///< F14: the object ids of the points
  std::vector<double> encode() const;
};

/// F13 layout [o1.x, o1.y, o1.z, o1.state, o2.x, o2.y, o2.z, o2.state]: o1 the object on the
/// child's left side of the table (smaller world x), o2 on the right.
struct TableObjectsResult {
  bool success = false;
  double timestamp_s = 0;
  std::optional<TrackedObject> left, right;
  std::vector<double> encode() const;
};

/// F15 layout [vertical_distance] (metres, positive above the table).
struct DistanceResult {
  bool success = false;
  double timestamp_s = 0;
  double distance_m = 0;
  std::vector<double> encode() const;
};

/// The side of a sound is the audio module's (one type for the kernel and the primitive).
using audio::SoundSide;
using audio::to_string;

/// F16 layout [horizontal_sound_direction, vertical_sound_direction] in degrees.
struct SoundDirectionResult {
  bool success = false;  ///< a sound louder than the threshold was heard
  double timestamp_s = 0;
  double horizontal_rad = 0, vertical_rad = 0;
  SoundSide side = SoundSide::middle;
  std::vector<double> encode() const;
};

/// F17 [faceID], F18 [ExpressionID], F19 [objectID], F21 [ID].
struct IdResult {
  bool success = false;
  double timestamp_s = 0;
  int id = -1;
  std::vector<double> encode() const;
};

/// F20 layout [state]: 1 the hand is waving, 0 not (report 001 §4.4 words it the other way round
/// once; rigsense uses 1 = the event, as F1 does).
struct TrajectoryResult {
  bool success = false;  ///< enough skeleton history to decide
  double timestamp_s = 0;
  bool waving = false;
  std::vector<double> encode() const;
};

/// F22: the recognised sentence (a YARP Bottle in the seed); layout [speech_id].
struct SpeechResult {
  bool success = false;
  double timestamp_s = 0;
  int id = -1;
  std::string text;
  std::vector<double> encode() const;
};

/// F24: the hand's position, layout [x, y, z], plus its trajectory (oldest first).
struct HandTrackResult {
  bool success = false;
  double timestamp_s = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::vector<ObjectSample> trajectory;
  std::vector<double> encode() const;
};

/// A plane n . x = offset (n unit) in the world frame.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  double offset = 0;
  static Plane through(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                       const Eigen::Vector3d& up_in_world = Eigen::Vector3d::UnitY());
  double signed_distance(const Eigen::Vector3d& x) const { return normal.dot(x) - offset; }
};

/// An axis-aligned box in the world frame (F14's "region").
struct Region {
  Eigen::Vector3d min_in_world = Eigen::Vector3d::Constant(-1e9);
  Eigen::Vector3d max_in_world = Eigen::Vector3d::Constant(1e9);
  bool contains(const Eigen::Vector3d& x) const;
};

enum class Hand { left, right };

// --- options ------------------------------------------------------------------------------------

struct PrimitiveOptions {
  Eigen::Vector3d up_in_world = Eigen::Vector3d::UnitY();  ///< the world frame's "up" (y up)
  double mutual_gaze_max_angle_rad = 10.0 * 3.14159265358979323846 / 180.0;  ///< F1
  /// F1, DREAM's rule (ObjectFile.xml's GazeRadius): > 0: mutual gaze when the gaze ray passes
  /// within this distance of the robot head (in front of the eyes), instead of the angle.
  double mutual_gaze_radius_m = 0;
  double sound_threshold_db = -50;                                            ///< F16 default threshold
  double sound_middle_half_width_rad = 5.0 * 3.14159265358979323846 / 180.0;  ///< F16 side band
  double lift_threshold_m = 0.03;         ///< F8: this far above its rest height = picked up
  double identify_max_distance_m = 0.10;  ///< F19: nearest object within this distance
  double waving_window_s = 2.0;           ///< F20: how much skeleton history is looked at
  double waving_min_amplitude_m = 0.15;   ///< F20: peak-to-peak sideways hand motion
  int waving_min_reversals = 2;           ///< F20: sideways direction changes within the window
  /// Throws InvalidArgument naming the field.
  void check() const;
};

// --- the primitives (report 001 Table 2.1) ------------------------------------------------------

/// F1 checkMutualGaze (V7 gaze, V8, V16 robot head): is the gaze within the angle of the robot head?
MutualGazeResult check_mutual_gaze(const WorldSnapshot& s, const PrimitiveOptions& o = {});
/// F2 getArmAngle (V20).
ArmAngleResult get_arm_angle(const WorldSnapshot& s, const PrimitiveOptions& o = {});
/// F3 getBody (V20): body centre, the mean of the shoulder centre and the two shoulders.
PointResult get_body(const WorldSnapshot& s);
/// F4 getBodyPose (V20).
BodyPoseResult get_body_pose(const WorldSnapshot& s);
/// F5 getEyeGaze (V4, V7, V8, V13): unit gaze direction in the world (origin: between the eyes).
PointResult get_eye_gaze(const WorldSnapshot& s);
/// F6 getEyes (V4).
PairResult get_eyes(const WorldSnapshot& s);
/// F7 getFaces: one point per person: the heads of the people tracked (V30), the child's first;
/// without people, the faces of V6.
PointsResult get_faces(const WorldSnapshot& s);
/// F8 getGripLocation (V21, V22, V26): where the object was when it was last picked up (its last
/// resting position before it rose more than lift_threshold_m above its lowest position in the
/// history). Any object if id < 0.
PointResult get_grip_location(const WorldSnapshot& s, int object_id = -1, const PrimitiveOptions& o = {});
/// F9 getHands (V20 hand joints; V12 when no skeleton).
PairResult get_hands(const WorldSnapshot& s);
/// F10 getHead (V11; the skeleton's head joint when V11 is not valid).
PointResult get_head(const WorldSnapshot& s);
/// F11 getHeadGaze with a surface (V5, V11, V19): where the head-gaze ray meets `plane` (the table
/// plane when none is given). success = false when the ray runs parallel or away from it.
PointResult get_head_gaze_on_plane(const WorldSnapshot& s, const std::optional<Plane>& plane = std::nullopt,
                                   const PrimitiveOptions& o = {});
/// F12 getHeadGaze (V5): unit head direction in the world.
PointResult get_head_gaze(const WorldSnapshot& s);
/// F13 getObjects (V21, V22): the left and right objects on the table.
TableObjectsResult get_objects(const WorldSnapshot& s);
/// F14 getObjects in a region (V19, V21, V22).
PointsResult get_objects_in_region(const WorldSnapshot& s, const Region& region);
/// F15 getObjectTableDistance (V19, V21): height of a point above the table plane.
DistanceResult get_object_table_distance(const WorldSnapshot& s, const Eigen::Vector3d& location_in_world,
                                         const PrimitiveOptions& o = {});
/// F16 getSoundDirection (V8, V17): direction of the loudest sound above `threshold_db`.
SoundDirectionResult get_sound_direction(const WorldSnapshot& s,
                                         std::optional<double> threshold_db = std::nullopt,
                                         const PrimitiveOptions& o = {});
/// F17 identifyFace (V11, V23).
IdResult identify_face(const WorldSnapshot& s);
/// F18 identifyFaceExpression (V11, V23, V24).
IdResult identify_face_expression(const WorldSnapshot& s);
/// F19 identifyObject (V21, V25): id of the object nearest to a location (within identify_max_distance_m).
IdResult identify_object(const WorldSnapshot& s, const Eigen::Vector3d& location_in_world,
                         const PrimitiveOptions& o = {});
/// F20 identifyTrajectory (V29): is a hand waving (raised above its elbow, moving sideways and back)?
TrajectoryResult identify_trajectory(const WorldSnapshot& s, const PrimitiveOptions& o = {});
/// F21 identifyVoice (V27).
IdResult identify_voice(const WorldSnapshot& s);
/// F22 recognizeSpeech (V28).
SpeechResult recognize_speech(const WorldSnapshot& s);
/// F23 trackFace (V6, V8, V18): the tracked face (the first face; its source camera is V18).
PointResult track_face(const WorldSnapshot& s);
/// F24 trackHand (V29).
HandTrackResult track_hand(const WorldSnapshot& s, Hand hand);
/// F25 trackObject (V21, V22): position of one object id.
PointResult track_object(const WorldSnapshot& s, int object_id);

/// Left / middle / right of a horizontal sound angle (report 001 §3.5: middle within +-5 deg);
/// audio::classify_sound_side in radians, positive = the child's right.
SoundSide sound_side(double horizontal_rad, double middle_half_width_rad);

/// Arm angles of one skeleton (F2's definition), for callers that hold a skeleton, not a snapshot.
ArmAngleResult arm_angles(const Skeleton& skeleton_in_world, const Eigen::Vector3d& up_in_world);

}  // namespace rigsense::world
