#pragma once
// One body at one instant: joint positions (metres, in the frame its owner names: a sensor's frame
// or the world), the Kinect tracking state of every joint and a confidence in [0, 1].
// A joint is usable when its state is not `not_tracked` and its position is finite; NaN positions
// are never used, whatever their state says (sanitize() makes that explicit and counts them).
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "rigsense/body/joint_sets.hpp"
#include "rigsense/core/errors.hpp"

namespace rigsense::body {

/// Kinect SDK tracking states (same numbers as NUI_SKELETON_POSITION_TRACKING_STATE / TrackingState).
enum class TrackingState : std::uint8_t { not_tracked = 0, inferred = 1, tracked = 2 };

using Positions = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct Skeleton {
  JointSet joint_set = JointSet::kinect_v1;
  double timestamp_s = 0;  ///< seconds in the clock of its source (see docs/body.md)
  int body_id = 0;         ///< the sensor's body/tracking id (unique within one sensor's frame)
  Positions positions_m;   ///< (joint_count, 3), one joint per row
  std::vector<TrackingState> states;
  Eigen::VectorXd confidence;  ///< per joint, in [0, 1]

  Skeleton() = default;
  /// All joints at NaN and not tracked.
  explicit Skeleton(JointSet set, double timestamp = 0, int id = 0)
      : joint_set(set),
        timestamp_s(timestamp),
        body_id(id),
        positions_m(Positions::Constant(joint_count(set), 3, std::nan(""))),
        states(std::size_t(joint_count(set)), TrackingState::not_tracked),
        confidence(Eigen::VectorXd::Zero(joint_count(set))) {}

  int size() const { return int(positions_m.rows()); }

  bool usable(int joint) const {
    return states[std::size_t(joint)] != TrackingState::not_tracked && positions_m.row(joint).allFinite();
  }
  /// Usable joint by canonical name; false when the set lacks it.
  bool usable(Joint joint) const {
    const int index = joint_index(joint_set, joint);
    return index >= 0 && usable(index);
  }
  Eigen::Vector3d position(int joint) const { return positions_m.row(joint).transpose(); }
  Eigen::Vector3d position(Joint joint) const { return position(require_joint(joint_set, joint)); }

  /// Sets a joint with its state and confidence.
  void set(int joint, const Eigen::Vector3d& position_m, TrackingState state = TrackingState::tracked,
           double joint_confidence = 1.0) {
    positions_m.row(joint) = position_m.transpose();
    states[std::size_t(joint)] = state;
    confidence(joint) = joint_confidence;
  }

  int usable_count() const {
    int n = 0;
    for (int j = 0; j < size(); ++j) n += usable(j) ? 1 : 0;
    return n;
  }

  /// Throws InvalidArgument unless the arrays agree with the joint set and confidences lie in [0, 1].
  void check(const char* argument = "skeleton") const {
    const int n = joint_count(joint_set);
    require(positions_m.rows() == n, argument, "has ", positions_m.rows(), " positions for ",
            joint_set_name(joint_set), " (", n, " joints)");
    require(int(states.size()) == n && confidence.size() == n, argument, "states/confidence must have ", n,
            " entries");
    require(std::isfinite(timestamp_s), argument, "timestamp_s must be finite, got ", timestamp_s);
    for (int j = 0; j < n; ++j) {
      require(!(confidence(j) < 0 || confidence(j) > 1), argument, "confidence of joint ", j,
              " must be in [0, 1], got ", confidence(j));
    }
  }

  /// Marks joints with non-finite positions as not tracked; returns how many it marked.
  int sanitize() {
    int marked = 0;
    for (int j = 0; j < size(); ++j) {
      if (!positions_m.row(j).allFinite() && states[std::size_t(j)] != TrackingState::not_tracked) {
        states[std::size_t(j)] = TrackingState::not_tracked;
        confidence(j) = 0;
        ++marked;
      }
    }
    return marked;
  }
};

/// From an (N, 3) position array: finite rows tracked with confidence 1, non-finite not tracked.
inline Skeleton skeleton_from_positions(JointSet set, const Eigen::Ref<const Positions>& positions_m,
                                        double timestamp_s = 0, int body_id = 0) {
  require(positions_m.rows() == joint_count(set), "joints", "must have ", joint_count(set), " rows for ",
          joint_set_name(set), ", got ", positions_m.rows());
  Skeleton out(set, timestamp_s, body_id);
  for (int j = 0; j < out.size(); ++j) {
    if (positions_m.row(j).allFinite()) out.set(j, positions_m.row(j).transpose());
  }
  return out;
}

/// The same body in another joint set: joints both sets have are copied; joints the target has and
/// the source lacks (Neck, thumbs from v1) are not tracked, except where a neighbour stands in
/// (documented in docs/body.md): v2 Neck <- v1 ShoulderCenter, inferred; hand tips/thumbs <- hands,
/// inferred.
inline Skeleton convert(const Skeleton& source, JointSet target) {
  Skeleton out(target, source.timestamp_s, source.body_id);
  for (int j = 0; j < out.size(); ++j) {
    const Joint joint = joint_at(target, j);
    int from = joint_index(source.joint_set, joint);
    bool stand_in = false;
    if (from < 0) {
      Joint substitute = Joint::count;
      if (joint == Joint::neck) substitute = Joint::spine_shoulder;
      if (joint == Joint::spine_shoulder) substitute = Joint::neck;
      if (joint == Joint::hand_tip_left || joint == Joint::thumb_left) substitute = Joint::hand_left;
      if (joint == Joint::hand_tip_right || joint == Joint::thumb_right) substitute = Joint::hand_right;
      if (substitute != Joint::count) from = joint_index(source.joint_set, substitute);
      stand_in = true;
    }
    if (from < 0) continue;
    TrackingState state = source.states[std::size_t(from)];
    if (stand_in && state == TrackingState::tracked) state = TrackingState::inferred;
    out.set(j, source.position(from), state, source.confidence(from));
  }
  return out;
}

}  // namespace rigsense::body
