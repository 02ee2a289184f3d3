// Module 4 of report 001 Fig. 2.1, for a room with several people: the skeletons of every Kinect,
// moved into the world (x_in_world = world_from_sensor * x_in_sensor, the rig file's pose); the
// views of one person from several sensors grouped (body::associate_views: by centre distance, one
// view per sensor) and fused joint by joint (body::fuse_views: weighted mean with rejection of
// disagreeing joints, thesis §2.4); the people tracked over time with stable ids
// (body::PersonTracker) and the child told apart (body::ChildSelector: seat, table, origin). The
// world state gets everyone (V30) and the child's skeleton (V20; its history V29 and the hands V12
// follow from it), so every child-centred primitive refers to the child. Skeletons come from the
// sensors' skeleton streams (a tracker, a replay) and from the body_pose module (the pose network
// on a Kinect's colour + depth).
#include <limits>
#include <sstream>

#include "rigsense/body/child_selector.hpp"
#include "rigsense/body/fusion.hpp"
#include "rigsense/body/person_tracker.hpp"
#include "rigsense/rig/module.hpp"
#include "rigsense/rig/skeleton_conversion.hpp"

namespace rigsense::rig {
namespace {

class SkeletonModule final : public Module {
 public:
  std::string name() const override { return "skeleton"; }

  void process(const FrameSet& set, bool, ModuleContext& context) override {
    if (!tracker_) {
      tracker_.emplace(context.people.tracker);
      body::ChildSelectorOptions child;
      child.seat_in_world = context.people.child_seat_in_world;
      child.up_in_world = context.world_up;
      child.switch_after_s = context.people.child_switch_after_s;
      selector_.emplace(child);
    }
    std::vector<body::BodyView> views;
    std::vector<std::string> sensors;
    std::vector<const Frame*> frames;  // the sensors' own skeletons, then those body_pose made from images
    for (const auto& [key, frame] : set.frames) {
      if (frame.stream == StreamKind::skeleton) frames.push_back(&frame);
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
    // The person tracker needs time to move forward; a set older than the last one (a source's
    // clock stepped back) is left out rather than breaking the tracks.
    if (set.timestamp_s < last_timestamp_s_) return;
    last_timestamp_s_ = set.timestamp_s;
    std::vector<body::Skeleton> people_now;
    if (!views.empty()) {
      for (const auto& group : body::associate_views(views)) {
        std::vector<body::BodyView> members;
        for (const int i : group) members.push_back(views[std::size_t(i)]);
        people_now.push_back(members.size() == 1 ? members.front().skeleton_in_world
                                                 : body::fuse_views(members, int(sensors.size())).skeleton);
      }
    }
    const std::vector<body::TrackedPerson> people = tracker_->update(set.timestamp_s, people_now);
    std::vector<int> live_ids;
    for (const auto& t : tracker_->tracks()) {
      if (t.confirmed) live_ids.push_back(t.id);
    }
    const body::ChildChoice choice = selector_->update(set.timestamp_s, people, table_centre(context),
                                                       face_identified_child(set, people, context), live_ids);
    std::vector<world::Person> persons;
    const body::TrackedPerson* child = nullptr;
    for (const auto& p : people) {
      world::Person person{p.id, p.id == choice.child_id, to_world_skeleton(p.skeleton_in_world)};
      person.skeleton_in_world.id = p.id;
      persons.push_back(person);
      if (person.is_child) child = &p;
    }
    people_count_ = int(people.size());
    child_id_ = child ? child->id : -1;
    child_rule_ = choice.rule;
    if (persons.empty()) {
      context.world.invalidate("people", set.timestamp_s);
      context.sources.set("people", sensors, "nobody tracked");
    } else {
      context.world.set_people(set.timestamp_s, persons);
      context.sources.set("people", sensors);
    }
    if (!child) {
      // The child is not seen (hidden behind someone, or not found yet): its primitives go invalid
      // rather than carry another person's skeleton.
      context.world.invalidate("skeleton", set.timestamp_s);
      context.sources.set("skeleton", sensors,
                          views.empty() ? "no tracked skeleton"
                                        : (choice.child_id >= 0 ? "the child is not seen now" : choice.rule));
      confidence_ = 0;
      return;
    }
    world::Skeleton child_skeleton = to_world_skeleton(child->skeleton_in_world);
    child_skeleton.id = child->id;
    context.world.set_skeleton(set.timestamp_s, child_skeleton);
    context.sources.set("skeleton", sensors);
    confidence_ = 1;
  }
  double tracking_confidence() const override { return confidence_; }
  std::map<std::string, std::string> status() const override {
    std::ostringstream child;
    if (child_id_ >= 0) {
      child << "person " << child_id_ << " (" << child_rule_ << ")";
    } else {
      child << "none";
    }
    return {{"people", std::to_string(people_count_)}, {"child", child.str()}};
  }

 private:
  /// The person the face module identified as the child (V23 = the config's child_face_id, seen
  /// where V11 puts the selected camera's face within the last second), or -1.
  static int face_identified_child(const FrameSet& set, const std::vector<body::TrackedPerson>& people,
                                   const ModuleContext& context) {
    if (!context.people.child_face_id || people.empty()) return -1;
    const auto snapshot = context.world.snapshot();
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

  std::optional<body::PersonTracker> tracker_;
  std::optional<body::ChildSelector> selector_;
  double confidence_ = 1;
  double last_timestamp_s_ = -std::numeric_limits<double>::infinity();
  int people_count_ = 0, child_id_ = -1;
  std::string child_rule_;
};

}  // namespace

std::unique_ptr<Module> make_skeleton_module() { return std::make_unique<SkeletonModule>(); }

}  // namespace rigsense::rig
