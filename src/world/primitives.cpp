// F1-F25 over a world snapshot (include/rigsense/world/primitives.hpp, docs/primitives.md).
#include "rigsense/world/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rigsense::world {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

void append(std::vector<double>& out, const Eigen::Vector3d& v) {
  // One at a time: insert(end(), {x, y, z}) into an empty vector draws GCC 12's false
  // -Wstringop-overflow.
  for (int k = 0; k < 3; ++k) out.push_back(v[k]);
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a x b| and a . b is accurate near 0 and pi, where acos is not.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

template <typename T>
PointResult point(const Timed<T>& entry, const Eigen::Vector3d& value) {
  return {entry.valid, entry.timestamp_s, value};
}

std::optional<Plane> table_plane(const WorldSnapshot& s, const PrimitiveOptions& o) {
  if (!s.table.valid) return std::nullopt;
  return Plane::through(s.table.value.p0, s.table.value.p1, s.table.value.p2, o.up_in_world);
}

}  // namespace

// --- encodings ----------------------------------------------------------------------------------

std::vector<double> PointResult::encode() const {
  if (!success) return {};
  return {value.x(), value.y(), value.z()};
}
std::vector<double> MutualGazeResult::encode() const { return {success && mutual_gaze ? 1.0 : 0.0}; }
std::vector<double> ArmAngleResult::encode() const {
  if (!success) return {};
  return {left_elevation_rad * kDegPerRad, left_azimuth_rad * kDegPerRad, right_elevation_rad * kDegPerRad,
          right_azimuth_rad * kDegPerRad};
}
std::vector<double> BodyPoseResult::encode() const {
  std::vector<double> out;
  if (!success) return out;
  for (const auto& j : skeleton_in_world.joints) append(out, j);
  return out;
}
std::vector<double> PairResult::encode() const {
  std::vector<double> out;
  if (!success) return out;
  append(out, left);
  append(out, right);
  return out;
}
std::vector<double> PointsResult::encode() const {
  if (!success) return {};
  std::vector<double> out{double(points.size())};
  for (const auto& p : points) append(out, p);
  return out;
}
std::vector<double> TableObjectsResult::encode() const {
  std::vector<double> out;
  for (const auto& o : {left, right}) {
    append(out, o ? o->position_in_world : Eigen::Vector3d::Zero());
    out.push_back(o ? 1.0 : 0.0);
  }
  return out;
}
std::vector<double> DistanceResult::encode() const {
  if (!success) return {};
  return {distance_m};
}
std::vector<double> SoundDirectionResult::encode() const {
  if (!success) return {};
  return {horizontal_rad * kDegPerRad, vertical_rad * kDegPerRad};
}
std::vector<double> IdResult::encode() const {
  if (!success) return {};
  return {double(id)};
}
std::vector<double> TrajectoryResult::encode() const { return {success && waving ? 1.0 : 0.0}; }
std::vector<double> SpeechResult::encode() const {
  if (!success) return {};
  return {double(id)};
}
std::vector<double> HandTrackResult::encode() const {
  if (!success) return {};
  return {position.x(), position.y(), position.z()};
}

Plane Plane::through(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                     const Eigen::Vector3d& up_in_world) {
  Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);
  require(n.allFinite() && n.norm() > 1e-12, "plane", "the three points must not be collinear");
  n.normalize();
  if (n.dot(up_in_world) < 0) n = -n;  // distances positive above the surface
  return {n, n.dot(p0)};
}

bool Region::contains(const Eigen::Vector3d& x) const {
  return (x.array() >= min_in_world.array()).all() && (x.array() <= max_in_world.array()).all();
}

void PrimitiveOptions::check() const {
  require(up_in_world.allFinite() && up_in_world.norm() > 1e-9, "up_in_world",
          "must be a finite non-zero vector");
  require(mutual_gaze_max_angle_rad > 0 && mutual_gaze_max_angle_rad < 3.2, "mutual_gaze_max_angle_rad",
          "must be in (0, pi), got ", mutual_gaze_max_angle_rad);
  require(std::isfinite(mutual_gaze_radius_m) && mutual_gaze_radius_m >= 0, "mutual_gaze_radius_m",
          "must be >= 0 (0: the angle rule), got ", mutual_gaze_radius_m);
  require(std::isfinite(sound_threshold_db), "sound_threshold_db", "must be finite");
  require(sound_middle_half_width_rad >= 0, "sound_middle_half_width_rad", "must be >= 0");
  require(lift_threshold_m > 0, "lift_threshold_m", "must be > 0, got ", lift_threshold_m);
  require(identify_max_distance_m > 0, "identify_max_distance_m", "must be > 0");
  require(waving_window_s > 0, "waving_window_s", "must be > 0");
  require(waving_min_amplitude_m > 0, "waving_min_amplitude_m", "must be > 0");
  require(waving_min_reversals >= 1, "waving_min_reversals", "must be >= 1");
}

SoundSide sound_side(double horizontal_rad, double middle_half_width_rad) {
  constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
  return audio::classify_sound_side(horizontal_rad * kDegPerRad, middle_half_width_rad * kDegPerRad);
}

ArmAngleResult arm_angles(const Skeleton& k, const Eigen::Vector3d& up_in_world) {
  ArmAngleResult r;
  if (!k.tracked) return r;
  const Eigen::Vector3d up = up_in_world.normalized();
  // Body axes: "right" from the left to the right shoulder, made horizontal; forward = up x right.
  Eigen::Vector3d right = k[Joint::right_shoulder] - k[Joint::left_shoulder];
  right -= right.dot(up) * up;
  if (right.norm() < 1e-6) return r;
  right.normalize();
  const Eigen::Vector3d forward = up.cross(right);
  auto one_arm = [&](Joint shoulder, Joint elbow, const Eigen::Vector3d& outward, double& elevation,
                     double& azimuth) {
    const Eigen::Vector3d arm = k[elbow] - k[shoulder];
    elevation = angle_between(arm, -up);
    azimuth = std::atan2(arm.dot(forward), arm.dot(outward));
    return arm.norm() > 1e-6;
  };
  const bool left_ok =
      one_arm(Joint::left_shoulder, Joint::left_elbow, -right, r.left_elevation_rad, r.left_azimuth_rad);
  const bool right_ok =
      one_arm(Joint::right_shoulder, Joint::right_elbow, right, r.right_elevation_rad, r.right_azimuth_rad);
  r.success = left_ok && right_ok;
  return r;
}

// --- F1-F25 -------------------------------------------------------------------------------------

MutualGazeResult check_mutual_gaze(const WorldSnapshot& s, const PrimitiveOptions& o) {
  MutualGazeResult r;
  if (!s.gaze.valid || !s.robot_head_in_world.valid) return r;
  r.success = true;
  r.timestamp_s = s.gaze.timestamp_s;
  const Eigen::Vector3d to_robot = s.robot_head_in_world.value - s.gaze.value.origin_in_world;
  r.angle_to_robot_rad = angle_between(s.gaze.value.direction_in_world, to_robot);
  if (o.mutual_gaze_radius_m > 0) {
    // the ray's closest approach to the robot head, which must lie ahead of the eyes
    const Eigen::Vector3d d = s.gaze.value.direction_in_world.normalized();
    const double along = to_robot.dot(d);
    r.mutual_gaze = along > 0 && (to_robot - along * d).norm() <= o.mutual_gaze_radius_m;
  } else {
    r.mutual_gaze = r.angle_to_robot_rad <= o.mutual_gaze_max_angle_rad;
  }
  return r;
}

ArmAngleResult get_arm_angle(const WorldSnapshot& s, const PrimitiveOptions& o) {
  if (!s.skeleton.valid) return {};
  ArmAngleResult r = arm_angles(s.skeleton.value, o.up_in_world);
  r.timestamp_s = s.skeleton.timestamp_s;
  return r;
}

PointResult get_body(const WorldSnapshot& s) {
  const Skeleton& k = s.skeleton.value;
  const Eigen::Vector3d centre =
      (k[Joint::shoulder_centre] + k[Joint::left_shoulder] + k[Joint::right_shoulder]) / 3.0;
  return {s.skeleton.valid && k.tracked, s.skeleton.timestamp_s, centre};
}

BodyPoseResult get_body_pose(const WorldSnapshot& s) {
  return {s.skeleton.valid && s.skeleton.value.tracked, s.skeleton.timestamp_s, s.skeleton.value};
}

PointResult get_eye_gaze(const WorldSnapshot& s) { return point(s.gaze, s.gaze.value.direction_in_world); }

PairResult get_eyes(const WorldSnapshot& s) {
  return {s.eyes.valid, s.eyes.timestamp_s, s.eyes.value.left_in_world, s.eyes.value.right_in_world};
}

PointsResult get_faces(const WorldSnapshot& s) {
  PointsResult r;
  // One entry per person in the room: with people tracked (V30), each one's head, the child's
  // first; otherwise the faces the cameras see (V6, one per person, the selected camera's first).
  if (s.people.valid && !s.people.value.empty()) {
    for (const bool child : {true, false}) {
      for (const auto& p : s.people.value) {
        const Eigen::Vector3d& head = p.skeleton_in_world[Joint::head];
        if (p.is_child == child && p.skeleton_in_world.tracked && head.allFinite()) r.points.push_back(head);
      }
    }
    if (!r.points.empty()) {
      r.success = true;
      r.timestamp_s = s.people.timestamp_s;
      return r;
    }
  }
  r.success = s.faces_in_world.valid;
  r.timestamp_s = s.faces_in_world.timestamp_s;
  if (r.success) r.points = s.faces_in_world.value;
  return r;
}

PointResult get_grip_location(const WorldSnapshot& s, int object_id, const PrimitiveOptions& o) {
  // Heights are taken relative to the lowest position in the object's own history (its rest on
  // the table), not to the table plane: trackers report different points of an object (its centre,
  // the centre of its top face), and the rest height absorbs that difference.
  const Eigen::Vector3d up = o.up_in_world.normalized();
  PointResult best;
  for (const auto& h : s.object_histories) {
    if ((object_id >= 0 && h.id != object_id) || h.samples.empty()) continue;
    double rest_height = std::numeric_limits<double>::infinity();
    for (const auto& x : h.samples) rest_height = std::min(rest_height, x.position_in_world.dot(up));
    auto lifted = [&](const Eigen::Vector3d& x) { return x.dot(up) - rest_height > o.lift_threshold_m; };
    for (std::size_t i = h.samples.size(); i-- > 1;) {
      if (lifted(h.samples[i].position_in_world) && !lifted(h.samples[i - 1].position_in_world)) {
        if (!best.success || h.samples[i - 1].timestamp_s > best.timestamp_s) {
          best = {true, h.samples[i - 1].timestamp_s, h.samples[i - 1].position_in_world};
        }
        break;
      }
    }
  }
  return best;
}

PairResult get_hands(const WorldSnapshot& s) {
  if (s.skeleton.valid && s.skeleton.value.tracked) {
    const Skeleton& k = s.skeleton.value;
    return {true, s.skeleton.timestamp_s, k[Joint::left_hand], k[Joint::right_hand]};
  }
  return {s.hands.valid, s.hands.timestamp_s, s.hands.value.left_in_world, s.hands.value.right_in_world};
}

PointResult get_head(const WorldSnapshot& s) {
  if (s.head_in_world.valid) return point(s.head_in_world, s.head_in_world.value);
  const bool tracked = s.skeleton.valid && s.skeleton.value.tracked;
  return {tracked, s.skeleton.timestamp_s, s.skeleton.value[Joint::head]};
}

PointResult get_head_gaze(const WorldSnapshot& s) {
  return point(s.head_pose, s.head_pose.value.forward_in_world());
}

PointResult get_head_gaze_on_plane(const WorldSnapshot& s, const std::optional<Plane>& plane_in,
                                   const PrimitiveOptions& o) {
  const PointResult head = get_head(s);
  const auto plane = plane_in ? plane_in : table_plane(s, o);
  if (!head.success || !s.head_pose.valid || !plane) return {};
  const Eigen::Vector3d direction = s.head_pose.value.forward_in_world();
  const double along = plane->normal.dot(direction);
  if (std::abs(along) < 1e-9) return {};
  const double distance = (plane->offset - plane->normal.dot(head.value)) / along;
  if (distance <= 0) return {};  // the surface is behind the head
  return {true, s.head_pose.timestamp_s, head.value + distance * direction};
}

TableObjectsResult get_objects(const WorldSnapshot& s) {
  TableObjectsResult r;
  r.success = s.objects.valid;
  r.timestamp_s = s.objects.timestamp_s;
  if (!r.success || s.objects.value.empty()) return r;
  std::vector<TrackedObject> sorted = s.objects.value;
  std::sort(sorted.begin(), sorted.end(), [](const TrackedObject& a, const TrackedObject& b) {
    return a.position_in_world.x() < b.position_in_world.x();
  });
  // Two or more: the leftmost and the rightmost. One: by the side of the table centre it is on.
  if (sorted.size() >= 2) {
    r.left = sorted.front();
    r.right = sorted.back();
  } else {
    double centre_x = 0;
    if (s.table.valid) centre_x = (s.table.value.p0.x() + s.table.value.p1.x() + s.table.value.p2.x()) / 3.0;
    (sorted.front().position_in_world.x() < centre_x ? r.left : r.right) = sorted.front();
  }
  return r;
}

PointsResult get_objects_in_region(const WorldSnapshot& s, const Region& region) {
  PointsResult r;
  r.success = s.objects.valid;
  r.timestamp_s = s.objects.timestamp_s;
  if (!r.success) return r;
  for (const auto& o : s.objects.value) {
    if (region.contains(o.position_in_world)) {
      r.points.push_back(o.position_in_world);
      r.ids.push_back(o.id);
    }
  }
  return r;
}

DistanceResult get_object_table_distance(const WorldSnapshot& s, const Eigen::Vector3d& location,
                                         const PrimitiveOptions& o) {
  const auto plane = table_plane(s, o);
  if (!plane || !location.allFinite()) return {};
  return {true, s.table.timestamp_s, plane->signed_distance(location)};
}

SoundDirectionResult get_sound_direction(const WorldSnapshot& s, std::optional<double> threshold_db,
                                         const PrimitiveOptions& o) {
  SoundDirectionResult r;
  if (!s.sound.valid || s.sound.value.level_db < threshold_db.value_or(o.sound_threshold_db)) return r;
  r.success = true;
  r.timestamp_s = s.sound.timestamp_s;
  r.horizontal_rad = s.sound.value.horizontal_rad;
  r.vertical_rad = s.sound.value.vertical_rad;
  r.side = sound_side(r.horizontal_rad, o.sound_middle_half_width_rad);
  return r;
}

IdResult identify_face(const WorldSnapshot& s) {
  return {s.face_id.valid, s.face_id.timestamp_s, s.face_id.value};
}

IdResult identify_face_expression(const WorldSnapshot& s) {
  return {s.expression_id.valid, s.expression_id.timestamp_s, s.expression_id.value};
}

IdResult identify_object(const WorldSnapshot& s, const Eigen::Vector3d& location, const PrimitiveOptions& o) {
  IdResult r;
  if (!s.objects.valid) return r;
  double nearest = o.identify_max_distance_m;
  for (const auto& object : s.objects.value) {
    const double d = (object.position_in_world - location).norm();
    if (d <= nearest) {
      nearest = d;
      r = {true, s.objects.timestamp_s, object.id};
    }
  }
  return r;
}

TrajectoryResult identify_trajectory(const WorldSnapshot& s, const PrimitiveOptions& o) {
  TrajectoryResult r;
  if (s.skeleton_history.size() < 3) return r;
  const double now = s.skeleton_history.back().timestamp_s;
  const Eigen::Vector3d up = o.up_in_world.normalized();
  r.timestamp_s = now;
  r.success = true;
  for (Hand hand : {Hand::left, Hand::right}) {
    const Joint hand_joint = hand == Hand::left ? Joint::left_hand : Joint::right_hand;
    const Joint elbow_joint = hand == Hand::left ? Joint::left_elbow : Joint::right_elbow;
    // Sideways position of the hand relative to the shoulder centre, while the hand is raised.
    std::vector<double> sideways;
    int raised = 0, total = 0;
    for (const auto& sample : s.skeleton_history) {
      if (sample.timestamp_s < now - o.waving_window_s) continue;
      const Skeleton& k = sample.skeleton_in_world;
      Eigen::Vector3d right = k[Joint::right_shoulder] - k[Joint::left_shoulder];
      right -= right.dot(up) * up;
      if (right.norm() < 1e-6) continue;
      right.normalize();
      ++total;
      if ((k[hand_joint] - k[elbow_joint]).dot(up) > 0) ++raised;
      sideways.push_back((k[hand_joint] - k[Joint::shoulder_centre]).dot(right));
    }
    if (total < 3 || raised < 0.7 * total) continue;
    const auto [low, high] = std::minmax_element(sideways.begin(), sideways.end());
    if (*high - *low < o.waving_min_amplitude_m) continue;
    // Direction reversals with hysteresis (a quarter of the amplitude) so jitter does not count.
    const double hysteresis = 0.25 * o.waving_min_amplitude_m;
    int reversals = 0, direction = 0;
    double high_since = sideways.front(), low_since = sideways.front();
    for (double x : sideways) {
      high_since = std::max(high_since, x);
      low_since = std::min(low_since, x);
      if (direction >= 0 && x < high_since - hysteresis) {
        reversals += direction > 0;
        direction = -1;
        low_since = x;
      } else if (direction <= 0 && x > low_since + hysteresis) {
        reversals += direction < 0;
        direction = 1;
        high_since = x;
      }
    }
    if (reversals >= o.waving_min_reversals) r.waving = true;
  }
  return r;
}

IdResult identify_voice(const WorldSnapshot& s) {
  return {s.voice_id.valid, s.voice_id.timestamp_s, s.voice_id.value};
}

SpeechResult recognize_speech(const WorldSnapshot& s) {
  return {s.speech.valid, s.speech.timestamp_s, s.speech.value.id, s.speech.value.text};
}

PointResult track_face(const WorldSnapshot& s) {
  const bool ok = s.faces_in_world.valid && !s.faces_in_world.value.empty();
  return {ok, s.faces_in_world.timestamp_s, ok ? s.faces_in_world.value.front() : Eigen::Vector3d::Zero()};
}

HandTrackResult track_hand(const WorldSnapshot& s, Hand hand) {
  HandTrackResult r;
  const Joint joint = hand == Hand::left ? Joint::left_hand : Joint::right_hand;
  for (const auto& sample : s.skeleton_history) {
    r.trajectory.push_back({sample.timestamp_s, sample.skeleton_in_world[joint]});
  }
  if (s.skeleton.valid && s.skeleton.value.tracked) {
    r.success = true;
    r.timestamp_s = s.skeleton.timestamp_s;
    r.position = s.skeleton.value[joint];
  }
  return r;
}

PointResult track_object(const WorldSnapshot& s, int object_id) {
  if (!s.objects.valid) return {};
  for (const auto& o : s.objects.value) {
    if (o.id == object_id) return {true, s.objects.timestamp_s, o.position_in_world};
  }
  return {};
}

}  // namespace rigsense::world
