// Module 4 of report 001 Fig. 2.1, for a room with several people: the skeletons of every Kinect,
// moved into the world (x_in_world = world_from_sensor * x_in_sensor, the rig file's pose), then
// grouped, fused, tracked and the child told apart by PeopleStage (people_stage.hpp). The world
// state gets everyone (V30) and the child's skeleton (V20; its history V29 and the hands V12 follow
// from it), so every child-centred primitive refers to the child. Skeletons come from the
// sensors' skeleton streams (a tracker, a replay) and from the body_pose module (the pose network
// on a Kinect's colour + depth).
#include <algorithm>
#include <cmath>
#include <limits>

#include "people_stage.hpp"
#include "rigsense/rig/module.hpp"
#include "rigsense/rig/skeleton_conversion.hpp"

namespace rigsense::rig {
namespace {

class SkeletonModule final : public Module {
 public:
  std::string name() const override { return "skeleton"; }

  void process(const FrameSet& set, bool, ModuleContext& context) override {
    if (!stage_) stage_.emplace(context.people, context.world_up);
    std::vector<body::BodyView> views;
    std::vector<std::string> sensors;
    std::vector<const Frame*> frames;  // the sensors' own skeletons, then those body_pose made from images
    for (const auto& [key, frame] : set.frames) {
      if (frame.stream == StreamKind::skeleton) frames.push_back(&frame);
    }
    // Bodies from images alone (body_pose beside the sets: from a frame or more before this set)
    // are taken at their newest frame's time, so V20 and V30 say how old they are.
    double update_time_s = set.timestamp_s;
    if (frames.empty()) {
      double newest_s = -std::numeric_limits<double>::infinity();
      for (const Frame& frame : context.skeletons_from_images)
        newest_s = std::max(newest_s, frame.capture_time_s);
      if (std::isfinite(newest_s)) update_time_s = std::min(newest_s, set.timestamp_s);
    }
    for (const Frame& frame : context.skeletons_from_images) frames.push_back(&frame);
    for (const Frame* frame_pointer : frames) {
      const Frame& frame = *frame_pointer;
      const int sensor = int(sensors.size());
      sensors.push_back(frame.sensor_id);
      if (frame.corrupt) continue;
      const auto& world_from_sensor = context.rig.sensor(frame.sensor_id).world_from_sensor;
      const auto add = [&](const world::Skeleton& in_sensor) {
        if (!in_sensor.tracked) return;
        world::Skeleton in_world = in_sensor;
        for (auto& joint : in_world.joints) joint = world_from_sensor * joint;
        views.push_back({sensor, to_body_skeleton(in_world, frame.capture_time_s)});
      };
      if (frame.bodies_in_sensor.empty()) {
        add(frame.skeleton_in_sensor);
      } else {
        for (const auto& b : frame.bodies_in_sensor) add(b);
      }
    }
    if (sensors.empty()) return;  // no skeleton stream in this set: keep the last state
    stage_->update(
        update_time_s, views, sensors, table_centre(context),
        [&](const std::vector<body::TrackedPerson>& people) {
          return face_identified_child(set, people, context);
        },
        context.world, context.sources);
  }
  double tracking_confidence() const override { return stage_ ? stage_->confidence() : 1.0; }
  std::map<std::string, std::string> status() const override {
    return stage_ ? stage_->status() : std::map<std::string, std::string>{{"people", "0"}, {"child", "none"}};
  }

 private:
  /// The person the face module identified as the child (V23 = the config's child_face_id, seen
  /// where V11 puts the selected camera's face within the last second, as of the set before), or -1.
  static int face_identified_child(const FrameSet& set, const std::vector<body::TrackedPerson>& people,
                                   const ModuleContext& context) {
    if (!context.people.child_face_id || people.empty()) return -1;
    // The face modules' entries as they were before this set (their lane may run beside this one).
    const auto snapshot = context.world_before_set();
    const auto& id = snapshot->face_id;
    const auto& head = snapshot->head_in_world;
    if (!id.valid || id.value != *context.people.child_face_id || !head.valid) return -1;
    if (std::abs(set.timestamp_s - id.timestamp_s) > 1.0 || std::abs(head.timestamp_s - id.timestamp_s) > 0.5)
      return -1;
    return body::person_with_face(people, head.value);
  }

  /// The table's centre: the config's, else the mean of the objects on it (the toys), when tracked.
  static std::optional<Eigen::Vector3d> table_centre(const ModuleContext& context) {
    if (context.people.table_centre_in_world) return context.people.table_centre_in_world;
    const auto snapshot = context.world.snapshot();
    if (!snapshot->objects.valid || snapshot->objects.value.empty()) return std::nullopt;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& o : snapshot->objects.value) sum += o.position_in_world;
    return Eigen::Vector3d(sum / double(snapshot->objects.value.size()));
  }

  std::optional<PeopleStage> stage_;
};

}  // namespace

std::unique_ptr<Module> make_skeleton_module() { return std::make_unique<SkeletonModule>(); }

}  // namespace rigsense::rig
