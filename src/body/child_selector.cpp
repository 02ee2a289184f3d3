#include "rigsense/body/child_selector.hpp"

#include <cmath>
#include <limits>

namespace rigsense::body {

void ChildSelectorOptions::check() const {
  require(up_in_world.allFinite() && up_in_world.norm() > 0, "up_in_world", "must be a non-zero vector");
  require(std::isfinite(switch_after_s) && switch_after_s >= 0, "switch_after_s", "must be >= 0, got ",
          switch_after_s);
  if (seat_in_world) {
    require(seat_in_world->min().allFinite() && seat_in_world->max().allFinite() &&
                (seat_in_world->max().array() >= seat_in_world->min().array()).all(),
            "seat_in_world", "must be a finite box with min <= max");
  }
}

int person_with_face(const std::vector<TrackedPerson>& people, const Eigen::Vector3d& face_in_world,
                     double max_distance_m) {
  require(face_in_world.allFinite(), "face_in_world", "must be finite");
  int best_id = -1;
  double best = max_distance_m;
  for (const auto& p : people) {
    const Eigen::Vector3d head = p.skeleton_in_world.usable(Joint::head)
                                     ? p.skeleton_in_world.position(Joint::head)
                                     : p.torso_in_world;
    const double d = (head - face_in_world).norm();
    if (d <= best) best = d, best_id = p.id;
  }
  return best_id;
}

ChildSelector::ChildSelector(const ChildSelectorOptions& options) : options_((options.check(), options)) {}

ChildChoice ChildSelector::update(double timestamp_s, const std::vector<TrackedPerson>& people,
                                  const std::optional<Eigen::Vector3d>& table_centre_in_world,
                                  int identified_child_id) {
  if (people.empty()) {
    // The child keeps its id through a gap: the tracker keeps the track, and so do we.
    challenger_id_ = -1;
    return {child_id_, "nobody tracked now"};
  }
  // The rules' choice now.
  int choice = -1;
  std::string rule;
  for (const auto& p : people) {
    if (p.id == identified_child_id) choice = p.id, rule = "face identity";
  }
  const auto nearest_to = [&](const Eigen::Vector3d& point, bool horizontal, const auto& admit) {
    const Eigen::Vector3d up = options_.up_in_world.normalized();
    double best = std::numeric_limits<double>::infinity();
    int id = -1;
    for (const auto& p : people) {
      if (!admit(p)) continue;
      Eigen::Vector3d d = p.torso_in_world - point;
      if (horizontal) d -= d.dot(up) * up;
      if (d.norm() < best) best = d.norm(), id = p.id;
    }
    return id;
  };
  if (choice < 0 && options_.seat_in_world) {
    const auto& seat = *options_.seat_in_world;
    choice = nearest_to(seat.center(), false,
                        [&](const TrackedPerson& p) { return seat.contains(p.torso_in_world); });
    if (choice >= 0) rule = "seat";
  }
  if (choice < 0 && table_centre_in_world) {
    choice = nearest_to(*table_centre_in_world, true, [](const TrackedPerson&) { return true; });
    rule = "table";
  }
  if (choice < 0) {
    choice = nearest_to(Eigen::Vector3d::Zero(), false, [](const TrackedPerson&) { return true; });
    rule = "origin";
  }
  bool child_present = false;
  for (const auto& p : people) child_present |= p.id == child_id_;
  if (!child_present || choice == child_id_ || rule == "face identity") {
    // No child yet, the child is gone, the rules agree, or a face says so: no waiting.
    child_id_ = choice;
    challenger_id_ = -1;
    return {child_id_, rule};
  }
  if (choice != challenger_id_) {
    challenger_id_ = choice;
    challenger_since_s_ = timestamp_s;
  }
  if (timestamp_s - challenger_since_s_ >= options_.switch_after_s) {
    child_id_ = choice;
    challenger_id_ = -1;
    return {child_id_, rule};
  }
  return {child_id_,
          rule + " (another person for " + std::to_string(timestamp_s - challenger_since_s_) + " s; kept)"};
}

}  // namespace rigsense::body
