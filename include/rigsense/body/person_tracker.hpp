#pragma once
// Several people over time: stable ids for the bodies of a room (issue 26 part 3). The input of
// each update is every person seen at one instant, already associated across sensors and in the
// world frame (SkeletonFuser::fuse does that); the tracker associates them with its tracks by a
// minimum-cost assignment on the distance between each track's predicted torso and each person's
// torso (gated), starts a track for each person left over, confirms it after `confirm_hits`
// updates in a row, and ends a track unseen for `forget_after_s`. Ids start at 1 and are never
// reused. The torso is the mean of the usable shoulder centre and shoulders (the head, then any
// joint, when none of them is): the body's most stable point, which arms and a turning head move
// least.
//
// The therapy room has a therapist beside the child (report 000), a flat carers and visitors (the
// thesis): ChildSelector (child_selector.hpp) then says which track is the child.
#include <Eigen/Core>
#include <vector>

#include "rigsense/body/skeleton.hpp"

namespace rigsense::body {

struct PersonTrackerOptions {
  double gate_m = 0.5;         ///< a track takes a person whose torso is at most this far from its prediction
  double max_speed_m_s = 1.5;  ///< the gate grows by this much per second a track goes unseen
  double max_gate_m = 1.2;     ///< ... up to this
  int confirm_hits = 3;        ///< a new track is reported after this many updates in a row with its person
  double forget_after_s =
      2.0;  ///< a confirmed track unseen this long ends (an unconfirmed one at its first miss)
  double velocity_smoothing = 0.5;  ///< weight of the newest velocity in its running mean, in (0, 1]

  void check() const;
};

struct TrackedPerson {
  int id = 0;                  ///< stable while tracked, from 1, never reused
  Skeleton skeleton_in_world;  ///< the latest one seen
  Eigen::Vector3d torso_in_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  double first_seen_s = 0, last_seen_s = 0;
  int hits = 0;            ///< updates with its person, in a row while unconfirmed
  bool confirmed = false;  ///< reported: confirm_hits reached
  bool seen = false;       ///< its person was in the last update
};

/// The point a person is tracked by (see above); NaN when no joint is usable.
Eigen::Vector3d torso_point(const Skeleton& skeleton);

class PersonTracker {
 public:
  explicit PersonTracker(const PersonTrackerOptions& options = {});

  /// One instant: every person seen, in the world frame (timestamps must not go backwards; a
  /// skeleton with no usable joint is ignored). Returns the confirmed tracks seen now, by id.
  std::vector<TrackedPerson> update(double timestamp_s, const std::vector<Skeleton>& people_in_world);

  /// Every live track: confirmed or not, seen now or coasting.
  const std::vector<TrackedPerson>& tracks() const { return tracks_; }
  /// The live confirmed track with this id, or nullptr.
  const TrackedPerson* find(int id) const;
  const PersonTrackerOptions& options() const { return options_; }

 private:
  PersonTrackerOptions options_;
  std::vector<TrackedPerson> tracks_;
  int next_id_ = 1;
  double last_timestamp_s_ = -1e300;
};

}  // namespace rigsense::body
