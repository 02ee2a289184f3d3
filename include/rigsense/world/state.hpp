#pragma once
// The world state: report 001 §2's global buffer V1-V29 as typed, timestamped entries in one
// world frame (include/rigsense/world/entries.hpp). Writers (one thread per module) change it
// through update(); readers take snapshot()s: immutable copies published by swapping a pointer,
// so a reader never sees half an update and never waits for a writer's work (only for the
// pointer copy), and writers do not wait for readers.
//
// What is not here: V1 (capture handles) and V3 (images) stay with the sources of the runner;
// V9/V10 are folded into the object and point entries; V14/V15 (eye kernels) are the eye kernel's
// configuration, not state.
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/world/entries.hpp"

namespace rigsense::world {

/// One consistent view of every entry.
struct WorldSnapshot {
  std::uint64_t sequence = 0;  ///< number of updates published before this snapshot

  Timed<int> selected_camera;                          ///< V2: 0 middle, 1 left, 2 right (report 001 §4.2)
  Timed<Eyes> eyes;                                    ///< V4
  Timed<HeadPose> head_pose;                           ///< V5
  Timed<std::vector<Eigen::Vector3d>> faces_in_world;  ///< V6 (V18: face_source says which camera)
  Timed<Gaze> gaze;                                    ///< V7
  std::vector<SensorPose> sensor_poses;                ///< V8
  Timed<Eigen::Vector3d> head_in_world;                ///< V11
  Timed<Hands> hands;                                  ///< V12
  Timed<FaceLandmarks> face_landmarks;                 ///< V13
  Timed<Eigen::Vector3d> robot_head_in_world;          ///< V16
  Timed<SoundDirection> sound;                         ///< V17
  Timed<int> face_source;                              ///< V18: the camera the face was seen by
  Timed<TablePoints> table;                            ///< V19
  Timed<Skeleton> skeleton;                            ///< V20 (world frame)
  Timed<std::vector<TrackedObject>> objects;           ///< V21, V22, V25
  Timed<int> face_id;                                  ///< V23
  Timed<int> expression_id;                            ///< V24: 0 neutral, 1 happy, 2 sad, 3 angry, 4 fearful
  std::vector<ObjectHistory> object_histories;         ///< V26, one per object id seen
  Timed<int> voice_id;                                 ///< V27
  Timed<Speech> speech;                                ///< V28
  std::deque<SkeletonSample> skeleton_history;         ///< V29, oldest first
  Timed<std::vector<Person>> people;                   ///< V30: everyone tracked, the child marked

  /// The history of an object id (nullptr when never seen).
  const ObjectHistory* history_of(int object_id) const;
  /// Where the child's head is (world frame) by the skeletons, as of `now_s`: the child's skeleton
  /// (V20) while a sensor sees it; while none does (the therapist leaning in front of the Kinect),
  /// where the people tracker last saw it (V30 keeps a hidden child's track where it was last seen,
  /// unseen_s counting); none when neither entry is within `fresh_s` of now_s or has a head.
  std::optional<Eigen::Vector3d> child_head_in_world(double now_s, double fresh_s = 0.5) const;
};

struct WorldStateOptions {
  std::size_t object_history_length = 600;    ///< samples kept per object id (V26)
  std::size_t skeleton_history_length = 300;  ///< skeletons kept (V29)
  /// Throws InvalidArgument naming the field.
  void check() const;
};

class WorldState {
 public:
  explicit WorldState(const WorldStateOptions& options = {});

  /// The latest published state; holding it keeps it alive and unchanged.
  std::shared_ptr<const WorldSnapshot> snapshot() const;

  /// Applies `modify` to a copy of the latest state and publishes it as one update. Writers are
  /// serialised among themselves; readers keep reading the previous snapshot meanwhile.
  void update(const std::function<void(WorldSnapshot&)>& modify);

  // Typed writers, one per entry (each is one update).
  void set_selected_camera(double timestamp_s, int camera);
  void set_eyes(double timestamp_s, const Eyes& eyes);
  void set_head_pose(double timestamp_s, const HeadPose& pose);
  void set_faces(double timestamp_s, const std::vector<Eigen::Vector3d>& faces_in_world,
                 int face_source = -1);
  void set_gaze(double timestamp_s, const Gaze& gaze);
  void set_sensor_poses(const std::vector<SensorPose>& poses);
  void set_head(double timestamp_s, const Eigen::Vector3d& head_in_world);
  void set_hands(double timestamp_s, const Hands& hands);
  void set_face_landmarks(double timestamp_s, const FaceLandmarks& landmarks);
  void set_robot_head(double timestamp_s, const Eigen::Vector3d& robot_head_in_world);
  void set_sound(double timestamp_s, const SoundDirection& sound);
  void set_table(double timestamp_s, const TablePoints& table);
  /// Also appends to the skeleton history (V29) and sets the hands (V12) from the hand joints.
  void set_skeleton(double timestamp_s, const Skeleton& skeleton_in_world);
  /// Also appends every object to its id's history (V26).
  void set_objects(double timestamp_s, const std::vector<TrackedObject>& objects);
  void set_face_id(double timestamp_s, int face_id);
  void set_expression_id(double timestamp_s, int expression_id);
  void set_voice_id(double timestamp_s, int voice_id);
  void set_speech(double timestamp_s, const Speech& speech);
  /// V30; at most one person may be the child.
  void set_people(double timestamp_s, const std::vector<Person>& people);
  /// Marks an entry as holding nothing at this time (e.g. no face found): name as in docs/world.md
  /// ("selected_camera", "eyes", "head_pose", "faces", "gaze", "head", "hands", "sound", "skeleton",
  /// "objects", "face_id", "expression_id", "voice_id", "speech", "robot_head", "table", "landmarks",
  /// "people").
  void invalidate(const std::string& entry, double timestamp_s);

  const WorldStateOptions& options() const { return options_; }

 private:
  WorldStateOptions options_;
  mutable std::mutex publish_mutex_;  ///< guards only the pointer swap/copy
  std::mutex writer_mutex_;           ///< serialises writers' copy-modify-publish
  std::shared_ptr<const WorldSnapshot> current_;
};

}  // namespace rigsense::world
