#pragma once
// Which tracked person is the child (issue 26 part 3). A therapy session always has a therapist
// beside the child (report 000; the DREAM dataset); every child-centred primitive must refer to the
// child. The rules, first that applies:
//   1. a face identity: the person the face module has identified as the child (the caller passes
//      that person's id in `identified_child_id`);
//   2. the child's seat: the person whose torso is inside the seat region of the config (world
//      frame), the one nearest its centre when several are;
//   3. the table: the person nearest the table's centre (horizontally, about `up`): the child sits
//      at the table with the toys, the therapist beside or behind;
//   4. nothing known of the room: the person nearest the world origin (the front Kinect, which in
//      report 001's rig faces the child).
// The child stays the child while its track lives, seen or not: hidden behind the therapist, it is
// not seen, and nobody else becomes the child (the caller publishes the child's primitives as
// invalid meanwhile); it changes only when another person has been the rules' choice for
// `switch_after_s` without a break (two people at nearly the same distance must not swap the child
// every frame), or when its track ends. With a seat region, nobody outside it is ever chosen by
// the seat rule: an empty seat gives no child rather than the nearest adult.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/body/person_tracker.hpp"

namespace rigsense::body {

struct ChildSelectorOptions {
  std::optional<Eigen::AlignedBox3d> seat_in_world;  ///< the child's seat region (metres, world)
  Eigen::Vector3d up_in_world = Eigen::Vector3d::UnitY();
  double switch_after_s = 1.0;
  void check() const;
};

struct ChildChoice {
  int child_id = -1;  ///< -1: nobody tracked
  std::string rule;   ///< "face identity", "seat", "table", "origin", or why there is none
};

/// The person a face seen at `face_in_world` belongs to: the one whose head joint (else torso) is
/// nearest it, within `max_distance_m`; -1 when nobody's is. How a face identity (an LBP model's
/// label, seen by a camera) names a tracked body (seen by a Kinect) for rule 1.
int person_with_face(const std::vector<TrackedPerson>& people, const Eigen::Vector3d& face_in_world,
                     double max_distance_m = 0.3);

class ChildSelector {
 public:
  explicit ChildSelector(const ChildSelectorOptions& options = {});
  /// `people`: the people seen now (PersonTracker::update's result); `table_centre_in_world`: the
  /// table's centre when known; `identified_child_id`: the person a face model says is the child;
  /// `live_ids`: the ids of every live track, seen or not (PersonTracker::tracks()), so a child who
  /// is hidden keeps being the child.
  ChildChoice update(double timestamp_s, const std::vector<TrackedPerson>& people,
                     const std::optional<Eigen::Vector3d>& table_centre_in_world = std::nullopt,
                     int identified_child_id = -1, const std::vector<int>& live_ids = {});
  int child_id() const { return child_id_; }

 private:
  ChildSelectorOptions options_;
  int child_id_ = -1;
  int challenger_id_ = -1;
  double challenger_since_s_ = 0;
};

}  // namespace rigsense::body
