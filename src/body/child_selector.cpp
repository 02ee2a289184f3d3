#include "rigsense/body/child_selector.hpp"

#include <algorithm>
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
                                  int identified_child_id, const std::vector<int>& live_ids) {
  bool child_seen = false;
  for (const auto& p : people) child_seen |= p.id == child_id_;
  const bool child_live =
      child_seen || std::find(live_ids.begin(), live_ids.end(), child_id_) != live_ids.end();
  if (child_id_ >= 0 && child_live && !child_seen) {
    challenger_id_ = -1;  // hidden: nobody else becomes the child meanwhile
    return {child_id_, "the child is not seen now (its track is kept)"};
  }
  if (people.empty()) {
    challenger_id_ = -1;
    if (!child_live) child_id_ = -1;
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
    rule = choice >= 0 ? "seat" : "nobody in the seat";
  } else if (choice < 0 && table_centre_in_world) {
    choice = nearest_to(*table_centre_in_world, true, [](const TrackedPerson&) { return true; });
    rule = "table";
  } else if (choice < 0) {
    choice = nearest_to(Eigen::Vector3d::Zero(), false, [](const TrackedPerson&) { return true; });
    rule = "origin";
  }
  if (!child_seen) {
    // No child yet, or its track ended: the rules' choice at once (none for an empty seat).
    child_id_ = choice;
    challenger_id_ = -1;
    return {child_id_, rule};
  }
  if (choice < 0 || choice == child_id_ || rule == "face identity") {
    // The rules agree, have no other candidate (the child has left its seat: still the child), or
    // a face says so: no waiting.
    if (choice >= 0) child_id_ = choice;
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
