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

#include "module_registry.hpp"
#include "people_stage.hpp"
#include "rigsense/rig/module.hpp"
#include "rigsense/rig/skeleton_conversion.hpp"

namespace rigsense::rig {
namespace {

class SkeletonModule final : public Module {
 public:
  explicit SkeletonModule(SkeletonModuleOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "skeleton"; }

  void process(const FrameSet& set, bool, ModuleContext& context) override {
    if (!stage_) stage_.emplace(options_.people, context.world_up);
    std::vector<body::BodyView> views;
    std::vector<std::string> sensors;
    std::vector<const Frame*> frames;  // the sensors' own skeletons, then those body_pose made from images
    for (const auto& [key, frame] : set.frames) {
      if (frame.stream == world::StreamKind::skeleton) frames.push_back(&frame);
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
  int face_identified_child(const FrameSet& set, const std::vector<body::TrackedPerson>& people,
                            const ModuleContext& context) const {
    if (!options_.people.child_face_id || people.empty()) return -1;
    // The face modules' entries as they were before this set (their lane may run beside this one).
    const auto snapshot = context.world_before_set();
    const auto& id = snapshot->face_id;
    const auto& head = snapshot->head_in_world;
    if (!id.valid || id.value != *options_.people.child_face_id || !head.valid) return -1;
    if (std::abs(set.timestamp_s - id.timestamp_s) > 1.0 || std::abs(head.timestamp_s - id.timestamp_s) > 0.5)
      return -1;
    return body::person_with_face(people, head.value);
  }

  /// The table's centre: the config's, else the mean of the objects on it (the toys), when tracked.
  std::optional<Eigen::Vector3d> table_centre(const ModuleContext& context) const {
    if (options_.people.table_centre_in_world) return options_.people.table_centre_in_world;
    const auto snapshot = context.world.snapshot();
    if (!snapshot->objects.valid || snapshot->objects.value.empty()) return std::nullopt;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& o : snapshot->objects.value) sum += o.position_in_world;
    return Eigen::Vector3d(sum / double(snapshot->objects.value.size()));
  }

  const SkeletonModuleOptions options_;
  std::optional<PeopleStage> stage_;
};

Eigen::Vector3d people_point_from(const nlohmann::json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 3 || !value[0].is_number() || !value[1].is_number() ||
      !value[2].is_number())
    throw InvalidArgument(where + ": must be [x, y, z] in metres, world frame");
  return {value[0].get<double>(), value[1].get<double>(), value[2].get<double>()};
}

/// The "people" object: the person tracker's gates and the child's seat and table (people_options.hpp).
PeopleOptions people_from(const nlohmann::json& object) {
  ConfigObject o(object, "people");
  PeopleOptions p;
  if (o.has("seat")) {
    const nlohmann::json& value = o.raw("seat");
    if (!value.is_object() || !value.contains("min") || !value.contains("max") || value.size() != 2)
      throw InvalidArgument(
          "people.seat: must be {\"min\": [x, y, z], \"max\": [x, y, z]} (world frame, metres)");
    p.child_seat_in_world = Eigen::AlignedBox3d(people_point_from(value["min"], "people.seat.min"),
                                                people_point_from(value["max"], "people.seat.max"));
  }
  if (o.has("table_centre"))
    p.table_centre_in_world = people_point_from(o.raw("table_centre"), "people.table_centre");
  p.child_switch_after_s = o.number("child_switch_after_s", p.child_switch_after_s);
  if (o.has("child_face_id")) p.child_face_id = int(o.integer("child_face_id", 0));
  p.tracker.gate_m = o.number("gate_m", p.tracker.gate_m);
  p.tracker.max_gate_m = o.number("max_gate_m", p.tracker.max_gate_m);
  p.tracker.max_speed_m_s = o.number("max_speed_m_s", p.tracker.max_speed_m_s);
  p.tracker.confirm_hits = int(o.integer("confirm_hits", p.tracker.confirm_hits));
  p.tracker.forget_after_s = o.number("forget_after_s", p.tracker.forget_after_s);
  o.finish();
  return p;
}

}  // namespace

SkeletonModuleOptions SkeletonModuleOptions::parse(ConfigObject& top, const std::string&) {
  SkeletonModuleOptions o;
  if (top.has("people")) o.people = people_from(top.raw("people"));
  return o;
}

void SkeletonModuleOptions::check(const std::vector<std::string>&) const { people.check(); }

ModuleEntry skeleton_module_entry() {
  const PeopleOptions d;
  const auto n = [](double v) { return config_number_text(v); };
  return module_entry<SkeletonModuleOptions>(
      "Kinect skeletons to the world frame, fused across sensors (body kernels): F2 getArmAngle, F3 "
      "getBody, "
      "F4 getBodyPose, F9 getHands, F20 identifyTrajectory (waving), F24 trackHand",
      {{"people",
        "the skeleton module's people (docs/runner.md, \"Several people\"): {seat: {min: [x,y,z],\n"
        "max: [x,y,z]} the child's seat, world frame; table_centre: [x,y,z]; child_switch_after_s\n"
        "(" +
            n(d.child_switch_after_s) + "); child_face_id (the child's label in identity_model); gate_m (" +
            n(d.tracker.gate_m) + "), max_gate_m (" + n(d.tracker.max_gate_m) + "),\nmax_speed_m_s (" +
            n(d.tracker.max_speed_m_s) + "), confirm_hits (" + std::to_string(d.tracker.confirm_hits) +
            "), forget_after_s (" + n(d.tracker.forget_after_s) + ")}"}},
      [](const SkeletonModuleOptions& o) { return std::make_unique<SkeletonModule>(o); });
}

}  // namespace rigsense::rig
