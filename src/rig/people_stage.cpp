#include "people_stage.hpp"

#include <algorithm>
#include <sstream>

#include "rigsense/rig/skeleton_conversion.hpp"

namespace rigsense::rig {
namespace {

body::ChildSelectorOptions child_options(const PeopleOptions& options, const Eigen::Vector3d& up_in_world) {
  body::ChildSelectorOptions child;
  child.seat_in_world = options.child_seat_in_world;
  child.up_in_world = up_in_world;
  child.switch_after_s = options.child_switch_after_s;
  return child;
}

}  // namespace

PeopleStage::PeopleStage(const PeopleOptions& options, const Eigen::Vector3d& up_in_world)
    : tracker_(options.tracker), selector_(child_options(options, up_in_world)) {}

bool PeopleStage::update(double timestamp_s, const std::vector<body::BodyView>& views,
                         const std::vector<std::string>& sensors,
                         const std::optional<Eigen::Vector3d>& table_centre_in_world,
                         const FaceIdentifiedChild& face_child, world::WorldState& world,
                         EntrySources& sources) {
  if (timestamp_s < last_timestamp_s_) return false;
  last_timestamp_s_ = timestamp_s;
  std::vector<body::Skeleton> people_now;
  if (!views.empty()) {
    for (const auto& group : body::associate_views(views)) {
      std::vector<body::BodyView> members;
      for (const int i : group) members.push_back(views[std::size_t(i)]);
      people_now.push_back(members.size() == 1 ? members.front().skeleton_in_world
                                               : body::fuse_views(members, int(sensors.size())).skeleton);
    }
  }
  const std::vector<body::TrackedPerson> people = tracker_.update(timestamp_s, people_now);
  std::vector<int> live_ids;
  for (const auto& t : tracker_.tracks()) {
    if (t.confirmed) live_ids.push_back(t.id);
  }
  const int identified = face_child ? face_child(people) : -1;
  const body::ChildChoice choice =
      selector_.update(timestamp_s, people, table_centre_in_world, identified, live_ids);
  std::vector<world::Person> persons;
  const body::TrackedPerson* child = nullptr;
  const auto add_person = [&](const body::TrackedPerson& p) {
    world::Person person{p.id, p.id == choice.child_id, to_world_skeleton(p.skeleton_in_world),
                         std::max(0.0, timestamp_s - p.last_seen_s)};
    person.skeleton_in_world.id = p.id;
    persons.push_back(person);
  };
  for (const auto& p : people) {
    add_person(p);
    if (p.id == choice.child_id) child = &p;
  }
  // The child hidden now (behind the therapist) is still in the room: V30 keeps it where it was
  // last seen, marked by its unseen_s, while its track lives; its skeleton primitives go
  // invalid below, as nothing measures its joints now.
  const body::TrackedPerson* hidden_child = nullptr;
  if (!child && choice.child_id >= 0) {
    hidden_child = tracker_.find(choice.child_id);
    if (hidden_child) add_person(*hidden_child);
  }
  people_count_ = int(people.size());
  child_id_ = child || hidden_child ? choice.child_id : -1;
  child_hidden_ = hidden_child != nullptr;
  child_rule_ = choice.rule;
  if (persons.empty()) {
    world.invalidate("people", timestamp_s);
    sources.set("people", sensors, "nobody tracked");
  } else {
    world.set_people(timestamp_s, persons);
    sources.set("people", sensors);
  }
  if (!child) {
    // The child is not seen (hidden behind someone, or not found yet): its primitives go invalid
    // rather than carry another person's skeleton.
    world.invalidate("skeleton", timestamp_s);
    sources.set("skeleton", sensors,
                views.empty() ? "no tracked skeleton"
                              : (choice.child_id >= 0 ? "the child is not seen now" : choice.rule));
    confidence_ = 0;
    return true;
  }
  world::Skeleton child_skeleton = to_world_skeleton(child->skeleton_in_world);
  child_skeleton.id = child->id;
  world.set_skeleton(timestamp_s, child_skeleton);
  sources.set("skeleton", sensors);
  confidence_ = 1;
  return true;
}

std::map<std::string, std::string> PeopleStage::status() const {
  std::ostringstream child;
  if (child_id_ >= 0) {
    child << "person " << child_id_ << " (" << child_rule_ << (child_hidden_ ? ", hidden now" : "") << ")";
  } else {
    child << "none";
  }
  return {{"people", std::to_string(people_count_)}, {"child", child.str()}};
}

}  // namespace rigsense::rig
