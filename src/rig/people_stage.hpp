#pragma once
// From every body seen now, in the world frame, to the world state's people (V30) and the child's
// skeleton (V20): the views of one person from several sensors are grouped
// (body::associate_views: by centre distance, one view per sensor) and fused joint by joint
// (body::fuse_views: weighted mean with rejection of disagreeing joints, thesis §2.4), the people
// are tracked over time with stable ids (body::PersonTracker) and the child is told apart
// (body::ChildSelector: face identity, seat, table, origin). The skeleton module does this with the
// Kinects of one machine, the fuser with the people its nodes send: one piece, so both rooms behave
// the same.
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/body/child_selector.hpp"
#include "rigsense/body/fusion.hpp"
#include "rigsense/body/person_tracker.hpp"
#include "rigsense/rig/people_options.hpp"
#include "rigsense/rig/primitive_evaluation.hpp"
#include "rigsense/world/state.hpp"

namespace rigsense::rig {

class PeopleStage {
 public:
  /// Given the people seen now, the id of the one a face model says is the child, or -1.
  using FaceIdentifiedChild = std::function<int(const std::vector<body::TrackedPerson>&)>;

  PeopleStage(const PeopleOptions& options, const Eigen::Vector3d& up_in_world);

  /// One instant: `views` are the bodies seen (world frame; BodyView::sensor indexes `sensors`),
  /// `sensors` every sensor that delivered (a sensor that saw nobody is still one that looked).
  /// Writes "people" and "skeleton" (the child's; invalid with the reason when the child is not
  /// seen) into `world` and `sources`. An instant older than the last is left out (a source's
  /// clock stepped back: the tracks must not break); returns whether it was used.
  bool update(double timestamp_s, const std::vector<body::BodyView>& views,
              const std::vector<std::string>& sensors,
              const std::optional<Eigen::Vector3d>& table_centre_in_world,
              const FaceIdentifiedChild& face_child, world::WorldState& world, EntrySources& sources);

  /// 1 while the child is seen, 0 otherwise (the module's tracking confidence).
  double confidence() const { return confidence_; }
  /// "people": how many are seen; "child": "person 3 (seat)", "person 3 (seat, hidden now)" or "none".
  std::map<std::string, std::string> status() const;

 private:
  body::PersonTracker tracker_;
  body::ChildSelector selector_;
  double last_timestamp_s_ = -std::numeric_limits<double>::infinity();
  double confidence_ = 1;
  int people_count_ = 0, child_id_ = -1;
  bool child_hidden_ = false;
  std::string child_rule_;
};

}  // namespace rigsense::rig
