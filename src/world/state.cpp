#include "rigsense/world/state.hpp"

#include <cmath>

namespace rigsense::world {

const ObjectHistory* WorldSnapshot::history_of(int object_id) const {
  for (const auto& h : object_histories) {
    if (h.id == object_id) return &h;
  }
  return nullptr;
}

std::optional<Eigen::Vector3d> WorldSnapshot::child_head_in_world(double now_s, double fresh_s) const {
  const auto fresh = [&](double t) { return std::abs(t - now_s) <= fresh_s; };
  if (skeleton.valid && skeleton.value.tracked && skeleton.value[Joint::head].allFinite() &&
      fresh(skeleton.timestamp_s))
    return skeleton.value[Joint::head];
  if (!people.valid || !fresh(people.timestamp_s)) return std::nullopt;
  for (const auto& person : people.value) {
    const Eigen::Vector3d& head = person.skeleton_in_world[Joint::head];
    if (person.is_child && head.allFinite()) return head;
  }
  return std::nullopt;
}

void WorldStateOptions::check() const {
  require(object_history_length >= 1, "object_history_length", "must be at least 1, got ",
          object_history_length);
  require(skeleton_history_length >= 1, "skeleton_history_length", "must be at least 1, got ",
          skeleton_history_length);
}

WorldState::WorldState(const WorldStateOptions& options)
    : options_(options), current_(std::make_shared<const WorldSnapshot>()) {
  options_.check();
}

std::shared_ptr<const WorldSnapshot> WorldState::snapshot() const {
  std::lock_guard<std::mutex> lock(publish_mutex_);
  return current_;
}

void WorldState::update(const std::function<void(WorldSnapshot&)>& modify) {
  std::lock_guard<std::mutex> writer(writer_mutex_);
  // Only writers replace current_, and they hold writer_mutex_: reading it here needs no publish lock.
  auto next = std::make_shared<WorldSnapshot>(*current_);
  modify(*next);
  next->sequence = current_->sequence + 1;
  std::shared_ptr<const WorldSnapshot> published = std::move(next);
  std::lock_guard<std::mutex> lock(publish_mutex_);
  current_.swap(published);
  // `published` (the old state) is released after the lock, outside the readers' critical section.
}

namespace {
template <typename T>
void put(Timed<T>& entry, double timestamp_s, const T& value) {
  require(std::isfinite(timestamp_s), "timestamp_s", "must be finite, got ", timestamp_s);
  entry.value = value;
  entry.timestamp_s = timestamp_s;
  entry.valid = true;
}
template <typename T>
void clear(Timed<T>& entry, double timestamp_s) {
  entry.timestamp_s = timestamp_s;
  entry.valid = false;
}
void require_finite_vector(const Eigen::Vector3d& v, const char* argument) {
  require(v.allFinite(), argument, "must be finite");
}
}  // namespace

void WorldState::set_selected_camera(double t, int camera) {
  require(camera >= 0, "camera", "must be >= 0, got ", camera);
  update([&](WorldSnapshot& s) { put(s.selected_camera, t, camera); });
}
void WorldState::set_eyes(double t, const Eyes& eyes) {
  require_finite_vector(eyes.left_in_world, "eyes.left_in_world");
  require_finite_vector(eyes.right_in_world, "eyes.right_in_world");
  update([&](WorldSnapshot& s) { put(s.eyes, t, eyes); });
}
void WorldState::set_head_pose(double t, const HeadPose& pose) {
  update([&](WorldSnapshot& s) { put(s.head_pose, t, pose); });
}
void WorldState::set_faces(double t, const std::vector<Eigen::Vector3d>& faces, int face_source) {
  for (const auto& f : faces) require_finite_vector(f, "faces_in_world");
  update([&](WorldSnapshot& s) {
    put(s.faces_in_world, t, faces);
    if (face_source >= 0) put(s.face_source, t, face_source);
  });
}
void WorldState::set_gaze(double t, const Gaze& gaze) {
  require_finite_vector(gaze.origin_in_world, "gaze.origin_in_world");
  require(gaze.direction_in_world.allFinite() && gaze.direction_in_world.norm() > 1e-9,
          "gaze.direction_in_world", "must be finite and non-zero");
  Gaze unit = gaze;
  unit.direction_in_world.normalize();
  update([&](WorldSnapshot& s) { put(s.gaze, t, unit); });
}
void WorldState::set_sensor_poses(const std::vector<SensorPose>& poses) {
  update([&](WorldSnapshot& s) { s.sensor_poses = poses; });
}
void WorldState::set_head(double t, const Eigen::Vector3d& head) {
  require_finite_vector(head, "head_in_world");
  update([&](WorldSnapshot& s) { put(s.head_in_world, t, head); });
}
void WorldState::set_hands(double t, const Hands& hands) {
  update([&](WorldSnapshot& s) { put(s.hands, t, hands); });
}
void WorldState::set_face_landmarks(double t, const FaceLandmarks& landmarks) {
  update([&](WorldSnapshot& s) { put(s.face_landmarks, t, landmarks); });
}
void WorldState::set_robot_head(double t, const Eigen::Vector3d& robot_head) {
  require_finite_vector(robot_head, "robot_head_in_world");
  update([&](WorldSnapshot& s) { put(s.robot_head_in_world, t, robot_head); });
}
void WorldState::set_sound(double t, const SoundDirection& sound) {
  require(std::isfinite(sound.horizontal_rad) && std::isfinite(sound.vertical_rad), "sound",
          "angles must be finite");
  update([&](WorldSnapshot& s) { put(s.sound, t, sound); });
}
void WorldState::set_table(double t, const TablePoints& table) {
  const Eigen::Vector3d normal = (table.p1 - table.p0).cross(table.p2 - table.p0);
  require(normal.allFinite() && normal.norm() > 1e-9, "table", "the three points must not be collinear");
  update([&](WorldSnapshot& s) { put(s.table, t, table); });
}
void WorldState::set_skeleton(double t, const Skeleton& skeleton) {
  const std::size_t keep = options_.skeleton_history_length;
  update([&](WorldSnapshot& s) {
    put(s.skeleton, t, skeleton);
    if (!skeleton.tracked) return;
    put(s.hands, t, Hands{skeleton[Joint::left_hand], skeleton[Joint::right_hand]});
    s.skeleton_history.push_back({t, skeleton});
    while (s.skeleton_history.size() > keep) s.skeleton_history.pop_front();
  });
}
void WorldState::set_objects(double t, const std::vector<TrackedObject>& objects) {
  for (const auto& o : objects) require_finite_vector(o.position_in_world, "objects.position_in_world");
  const std::size_t keep = options_.object_history_length;
  update([&](WorldSnapshot& s) {
    put(s.objects, t, objects);
    for (const auto& o : objects) {
      ObjectHistory* history = nullptr;
      for (auto& h : s.object_histories) {
        if (h.id == o.id) history = &h;
      }
      if (!history) {
        s.object_histories.push_back({o.id, {}});
        history = &s.object_histories.back();
      }
      history->samples.push_back({t, o.position_in_world});
      if (history->samples.size() > keep) {
        history->samples.erase(history->samples.begin(),
                               history->samples.begin() + std::ptrdiff_t(history->samples.size() - keep));
      }
    }
  });
}
void WorldState::set_face_id(double t, int id) {
  update([&](WorldSnapshot& s) { put(s.face_id, t, id); });
}
void WorldState::set_expression_id(double t, int id) {
  update([&](WorldSnapshot& s) { put(s.expression_id, t, id); });
}
void WorldState::set_voice_id(double t, int id) {
  update([&](WorldSnapshot& s) { put(s.voice_id, t, id); });
}
void WorldState::set_speech(double t, const Speech& speech) {
  update([&](WorldSnapshot& s) { put(s.speech, t, speech); });
}

void WorldState::set_people(double t, const std::vector<Person>& people) {
  int children = 0;
  for (const auto& p : people) children += p.is_child ? 1 : 0;
  require(children <= 1, "people", "at most one person is the child, got ", children);
  update([&](WorldSnapshot& s) { put(s.people, t, people); });
}

void WorldState::invalidate(const std::string& entry, double t) {
  const std::vector<std::pair<std::string, std::function<void(WorldSnapshot&)>>> entries = {
      {"selected_camera", [t](WorldSnapshot& s) { clear(s.selected_camera, t); }},
      {"eyes", [t](WorldSnapshot& s) { clear(s.eyes, t); }},
      {"head_pose", [t](WorldSnapshot& s) { clear(s.head_pose, t); }},
      {"faces", [t](WorldSnapshot& s) { clear(s.faces_in_world, t); }},
      {"gaze", [t](WorldSnapshot& s) { clear(s.gaze, t); }},
      {"head", [t](WorldSnapshot& s) { clear(s.head_in_world, t); }},
      {"hands", [t](WorldSnapshot& s) { clear(s.hands, t); }},
      {"landmarks", [t](WorldSnapshot& s) { clear(s.face_landmarks, t); }},
      {"robot_head", [t](WorldSnapshot& s) { clear(s.robot_head_in_world, t); }},
      {"sound", [t](WorldSnapshot& s) { clear(s.sound, t); }},
      {"table", [t](WorldSnapshot& s) { clear(s.table, t); }},
      {"skeleton", [t](WorldSnapshot& s) { clear(s.skeleton, t); }},
      {"objects", [t](WorldSnapshot& s) { clear(s.objects, t); }},
      {"face_id", [t](WorldSnapshot& s) { clear(s.face_id, t); }},
      {"expression_id", [t](WorldSnapshot& s) { clear(s.expression_id, t); }},
      {"voice_id", [t](WorldSnapshot& s) { clear(s.voice_id, t); }},
      {"speech", [t](WorldSnapshot& s) { clear(s.speech, t); }},
      {"people", [t](WorldSnapshot& s) { clear(s.people, t); }},
  };
  std::string known;
  for (const auto& [name, apply] : entries) {
    if (name == entry) {
      update(apply);
      return;
    }
    known += (known.empty() ? "" : ", ") + name;
  }
  throw InvalidArgument("entry: unknown entry '" + entry + "' (known: " + known + ")");
}

}  // namespace rigsense::world
