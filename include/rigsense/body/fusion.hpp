#pragma once
// Fusion of the skeletons of several sensors into the world frame (thesis §2.4 and §6: Caon et al.
// weight joints by tracking state; a secondary sensor substitutes joints the primary does not
// track; here both, plus rejection of joints that disagree):
//  1. time alignment: each sensor's stream is sampled at the fusion instant, interpolating between
//     the frames around it when they are at most `max_interpolation_gap_s` apart, else taking the
//     nearest frame within `max_time_offset_s`;
//  2. every body is moved into the world, x_in_world = world_from_sensor * x_in_sensor;
//  3. association: bodies of different sensors whose centres are within
//     `association_max_distance_m` are the same person (greedy by distance, one body per sensor);
//  4. joint-wise fusion: the weighted mean of the usable joints, weight = state weight × confidence;
//     the joint farthest from the mean of the others is rejected while that distance exceeds
//     `disagreement_m` (with two that disagree, the lower weight goes, then the later sensor);
//     a joint only one sensor tracks is substituted from it. Per joint, the fused skeleton says
//     which sensors were used and which were rejected.
#include <algorithm>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/body/features.hpp"
#include "rigsense/geometry/rig.hpp"
#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::body {

struct FusionOptions {
  double tracked_weight = 1.0;
  double inferred_weight = 0.25;            ///< inferred joints count a quarter of tracked ones
  double disagreement_m = 0.20;             ///< joints farther than this from the others are rejected
  double association_max_distance_m = 0.6;  ///< body centres closer than this are one person
  double max_time_offset_s = 0.07;          ///< nearest-frame alignment tolerance
  double max_interpolation_gap_s = 0.25;    ///< interpolate between frames at most this far apart

  void check() const {
    require(std::isfinite(tracked_weight) && tracked_weight > 0, "tracked_weight", "must be > 0, got ",
            tracked_weight);
    require(std::isfinite(inferred_weight) && inferred_weight >= 0, "inferred_weight", "must be >= 0, got ",
            inferred_weight);
    require(std::isfinite(disagreement_m) && disagreement_m > 0, "disagreement_m", "must be > 0, got ",
            disagreement_m);
    require(std::isfinite(association_max_distance_m) && association_max_distance_m > 0,
            "association_max_distance_m", "must be > 0, got ", association_max_distance_m);
    require(std::isfinite(max_time_offset_s) && max_time_offset_s >= 0, "max_time_offset_s",
            "must be >= 0, got ", max_time_offset_s);
    require(std::isfinite(max_interpolation_gap_s) && max_interpolation_gap_s >= 0, "max_interpolation_gap_s",
            "must be >= 0, got ", max_interpolation_gap_s);
  }
};

/// One sensor's view of one body, already in the world frame.
struct BodyView {
  int sensor = 0;  ///< index of the sensor (bit in the provenance masks; < 32)
  Skeleton skeleton_in_world;
};

struct FusedSkeleton {
  Skeleton skeleton;                            ///< in the world frame
  std::vector<std::uint32_t> used_sensors;      ///< per joint: bit s set when sensor s contributed
  std::vector<std::uint32_t> rejected_sensors;  ///< per joint: bit s set when s disagreed
  std::vector<int> source_body_ids;             ///< per sensor index: its body id, -1 if it did not see it
  int substituted_joints = 0;                   ///< joints only one sensor had
  int rejected_joints = 0;                      ///< joint observations rejected as disagreeing
};

inline double state_weight(TrackingState state, const FusionOptions& o) {
  switch (state) {
    case TrackingState::tracked:
      return o.tracked_weight;
    case TrackingState::inferred:
      return o.inferred_weight;
    default:
      return 0;
  }
}

/// Fuses views of one person (all of one joint set) joint by joint. `sensor_count` sizes the
/// provenance (the largest sensor index + 1 at least).
inline FusedSkeleton fuse_views(const std::vector<BodyView>& views, int sensor_count,
                                const FusionOptions& options = {}) {
  options.check();
  require(!views.empty(), "views", "must not be empty");
  require(sensor_count >= 1 && sensor_count <= 32, "sensor_count", "must be in [1, 32], got ", sensor_count);
  const JointSet set = views.front().skeleton_in_world.joint_set;
  double time_sum = 0;
  FusedSkeleton out;
  out.source_body_ids.assign(std::size_t(sensor_count), -1);
  for (const BodyView& view : views) {
    require(view.skeleton_in_world.joint_set == set, "views", "mix joint sets (convert() them first)");
    require(view.sensor >= 0 && view.sensor < sensor_count, "views", "sensor index ", view.sensor,
            " outside [0, ", sensor_count, ")");
    view.skeleton_in_world.check("views");
    out.source_body_ids[std::size_t(view.sensor)] = view.skeleton_in_world.body_id;
    time_sum += view.skeleton_in_world.timestamp_s;
  }
  const int joints = joint_count(set);
  out.skeleton = Skeleton(set, time_sum / double(views.size()), views.front().skeleton_in_world.body_id);
  out.used_sensors.assign(std::size_t(joints), 0);
  out.rejected_sensors.assign(std::size_t(joints), 0);

  struct Candidate {
    Eigen::Vector3d position;
    double weight;
    double confidence;
    TrackingState state;
    int sensor;
  };
  std::vector<Candidate> candidates;
  for (int j = 0; j < joints; ++j) {
    candidates.clear();
    for (const BodyView& view : views) {
      const Skeleton& s = view.skeleton_in_world;
      if (!s.usable(j)) continue;
      const double weight = state_weight(s.states[std::size_t(j)], options) * s.confidence(j);
      if (weight > 0)
        candidates.push_back({s.position(j), weight, s.confidence(j), s.states[std::size_t(j)], view.sensor});
    }
    if (candidates.empty()) continue;
    // Reject the one farthest from the weighted mean of the others while it disagrees.
    while (candidates.size() >= 2) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double weight_sum = 0;
      for (const Candidate& c : candidates) sum += c.weight * c.position, weight_sum += c.weight;
      std::size_t worst = 0;
      double worst_distance = -1;
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        const Candidate& c = candidates[i];
        const Eigen::Vector3d others = (sum - c.weight * c.position) / (weight_sum - c.weight);
        const double distance = (c.position - others).norm();
        const Candidate& w = candidates[worst];
        const bool farther = distance > worst_distance + 1e-12;
        const bool tie = std::abs(distance - worst_distance) <= 1e-12;
        if (farther || (tie && (c.weight < w.weight || (c.weight == w.weight && c.sensor > w.sensor)))) {
          worst = i;
          worst_distance = distance;
        }
      }
      if (worst_distance <= options.disagreement_m) break;
      out.rejected_sensors[std::size_t(j)] |= 1u << candidates[worst].sensor;
      ++out.rejected_joints;
      candidates.erase(candidates.begin() + long(worst));
    }
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double weight_sum = 0, confidence_sum = 0;
    bool any_tracked = false;
    for (const Candidate& c : candidates) {
      sum += c.weight * c.position;
      weight_sum += c.weight;
      confidence_sum += c.weight * c.confidence;
      any_tracked = any_tracked || c.state == TrackingState::tracked;
      out.used_sensors[std::size_t(j)] |= 1u << c.sensor;
    }
    if (candidates.size() == 1) ++out.substituted_joints;
    out.skeleton.set(j, sum / weight_sum, any_tracked ? TrackingState::tracked : TrackingState::inferred,
                     std::clamp(confidence_sum / weight_sum, 0.0, 1.0));
  }
  return out;
}

/// Groups the views of one instant into persons: greedy by centre distance, at most one view of
/// each sensor per person. Views without a body centre are left out. Returns indices into `views`.
inline std::vector<std::vector<int>> associate_views(const std::vector<BodyView>& views,
                                                     const FusionOptions& options = {}) {
  options.check();
  struct Group {
    std::vector<int> members;
    std::uint32_t sensors = 0;
    Eigen::Vector3d centre_sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d centre() const { return centre_sum / double(members.size()); }
  };
  std::vector<Group> groups;
  std::vector<std::optional<Eigen::Vector3d>> centres;
  int max_sensor = 0;
  for (const BodyView& v : views) {
    centres.push_back(body_centre(v.skeleton_in_world));
    max_sensor = std::max(max_sensor, v.sensor);
  }
  for (int sensor = 0; sensor <= max_sensor; ++sensor) {
    struct Pair {
      double distance;
      int view, group;
    };
    std::vector<Pair> pairs;
    std::vector<int> mine;
    for (int i = 0; i < int(views.size()); ++i) {
      if (views[std::size_t(i)].sensor != sensor || !centres[std::size_t(i)]) continue;
      mine.push_back(i);
      for (int g = 0; g < int(groups.size()); ++g) {
        if (groups[std::size_t(g)].sensors & (1u << sensor)) continue;
        const double d = (*centres[std::size_t(i)] - groups[std::size_t(g)].centre()).norm();
        if (d <= options.association_max_distance_m) pairs.push_back({d, i, g});
      }
    }
    std::sort(pairs.begin(), pairs.end(),
              [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
    std::vector<std::uint8_t> view_done(views.size(), 0), group_done(groups.size(), 0);
    for (const Pair& p : pairs) {
      if (view_done[std::size_t(p.view)] || group_done[std::size_t(p.group)]) continue;
      view_done[std::size_t(p.view)] = group_done[std::size_t(p.group)] = 1;
      Group& g = groups[std::size_t(p.group)];
      g.members.push_back(p.view);
      g.sensors |= 1u << sensor;
      g.centre_sum += *centres[std::size_t(p.view)];
    }
    for (int i : mine) {
      if (view_done[std::size_t(i)]) continue;
      Group g;
      g.members.push_back(i);
      g.sensors = 1u << sensor;
      g.centre_sum = *centres[std::size_t(i)];
      groups.push_back(g);
    }
  }
  std::vector<std::vector<int>> out;
  for (const Group& g : groups) out.push_back(g.members);
  return out;
}

/// What one sensor reported at one instant (all its bodies, in the sensor frame).
struct SensorFrame {
  double timestamp_s = 0;
  std::vector<Skeleton> bodies;
};

/// One sensor's time-ordered stream, sampled at arbitrary instants (interpolation or nearest).
class SkeletonStream {
 public:
  /// Appends a frame; returns false and counts it when its timestamp is not after the last one
  /// (a clock going backwards) or not finite.
  bool push(SensorFrame frame) {
    if (!std::isfinite(frame.timestamp_s) ||
        (!frames_.empty() && frame.timestamp_s <= frames_.back().timestamp_s)) {
      ++out_of_order_dropped_;
      return false;
    }
    for (Skeleton& body : frame.bodies) body.timestamp_s = frame.timestamp_s;
    frames_.push_back(std::move(frame));
    return true;
  }
  /// The bodies at `time_s`, or nullopt when no frame is close enough.
  std::optional<std::vector<Skeleton>> at(double time_s, const FusionOptions& options) const {
    if (frames_.empty()) return std::nullopt;
    const auto after = std::lower_bound(frames_.begin(), frames_.end(), time_s,
                                        [](const SensorFrame& f, double t) { return f.timestamp_s < t; });
    if (after != frames_.end() && after->timestamp_s == time_s) return after->bodies;
    const SensorFrame* next = after == frames_.end() ? nullptr : &*after;
    const SensorFrame* previous = after == frames_.begin() ? nullptr : &*(after - 1);
    if (previous && next && next->timestamp_s - previous->timestamp_s <= options.max_interpolation_gap_s) {
      return interpolate(*previous, *next, time_s, options);
    }
    const SensorFrame* nearest = previous;
    if (!nearest || (next && next->timestamp_s - time_s < time_s - previous->timestamp_s)) nearest = next;
    if (std::abs(nearest->timestamp_s - time_s) > options.max_time_offset_s) return std::nullopt;
    std::vector<Skeleton> bodies = nearest->bodies;
    for (Skeleton& b : bodies) b.timestamp_s = time_s;
    return bodies;
  }
  /// Forgets frames older than `time_s` except the last one before it (still needed to interpolate).
  void drop_before(double time_s) {
    while (frames_.size() >= 2 && frames_[1].timestamp_s <= time_s) frames_.pop_front();
  }
  std::size_t size() const { return frames_.size(); }
  int out_of_order_dropped() const { return out_of_order_dropped_; }

 private:
  /// Bodies matched by body id; a joint usable in both is interpolated linearly, one usable in only
  /// one frame is taken from it when that frame is within max_time_offset_s.
  static std::vector<Skeleton> interpolate(const SensorFrame& a, const SensorFrame& b, double time_s,
                                           const FusionOptions& options) {
    const double span = b.timestamp_s - a.timestamp_s;
    const double f = (time_s - a.timestamp_s) / span;
    const bool a_close = time_s - a.timestamp_s <= options.max_time_offset_s;
    const bool b_close = b.timestamp_s - time_s <= options.max_time_offset_s;
    std::vector<Skeleton> out;
    for (const Skeleton& body_a : a.bodies) {
      const Skeleton* body_b = nullptr;
      for (const Skeleton& candidate : b.bodies) {
        if (candidate.body_id == body_a.body_id && candidate.joint_set == body_a.joint_set)
          body_b = &candidate;
      }
      if (!body_b) {
        if (a_close) out.push_back(body_a), out.back().timestamp_s = time_s;
        continue;
      }
      Skeleton s(body_a.joint_set, time_s, body_a.body_id);
      for (int j = 0; j < s.size(); ++j) {
        const bool in_a = body_a.usable(j), in_b = body_b->usable(j);
        if (in_a && in_b) {
          s.set(j, (1 - f) * body_a.position(j) + f * body_b->position(j),
                std::min(body_a.states[std::size_t(j)], body_b->states[std::size_t(j)]),
                (1 - f) * body_a.confidence(j) + f * body_b->confidence(j));
        } else if (in_a && a_close) {
          s.set(j, body_a.position(j), body_a.states[std::size_t(j)], body_a.confidence(j));
        } else if (in_b && b_close) {
          s.set(j, body_b->position(j), body_b->states[std::size_t(j)], body_b->confidence(j));
        }
      }
      out.push_back(std::move(s));
    }
    if (b_close) {
      for (const Skeleton& body_b : b.bodies) {
        const bool matched = std::any_of(a.bodies.begin(), a.bodies.end(), [&](const Skeleton& x) {
          return x.body_id == body_b.body_id && x.joint_set == body_b.joint_set;
        });
        if (!matched) out.push_back(body_b), out.back().timestamp_s = time_s;
      }
    }
    return out;
  }
  std::deque<SensorFrame> frames_;
  int out_of_order_dropped_ = 0;
};

/// The fuser of one rig: sensor s of the list has world_from_sensor[s].
class SkeletonFuser {
 public:
  explicit SkeletonFuser(std::vector<geometry::RigidTransformd> world_from_sensor,
                         const FusionOptions& options = {})
      : world_from_sensor_(std::move(world_from_sensor)), options_((options.check(), options)) {
    require(!world_from_sensor_.empty() && world_from_sensor_.size() <= 32, "world_from_sensor",
            "needs 1 to 32 sensors, got ", world_from_sensor_.size());
  }
  /// The sensors named by `sensor_ids`, in that order, from the rig file.
  static SkeletonFuser from_rig(const geometry::Rig& rig, const std::vector<std::string>& sensor_ids,
                                const FusionOptions& options = {}) {
    std::vector<geometry::RigidTransformd> poses;
    for (const std::string& id : sensor_ids) poses.push_back(rig.sensor(id).world_from_sensor);
    return SkeletonFuser(std::move(poses), options);
  }

  int sensor_count() const { return int(world_from_sensor_.size()); }
  const FusionOptions& options() const { return options_; }

  /// Fuses one instant: bodies_per_sensor[s] are sensor s's bodies in its own frame. Bodies are
  /// converted to `target` (default: the joint set of the first body) first. Persons come out in the order of
  /// their first sensor's bodies.
  std::vector<FusedSkeleton> fuse(const std::vector<std::vector<Skeleton>>& bodies_per_sensor,
                                  std::optional<JointSet> target = std::nullopt) const {
    require(int(bodies_per_sensor.size()) == sensor_count(), "bodies_per_sensor", "has ",
            bodies_per_sensor.size(), " entries for ", sensor_count(), " sensors");
    for (const auto& bodies : bodies_per_sensor) {
      if (!target && !bodies.empty()) target = bodies.front().joint_set;
    }
    const JointSet joint_set = target.value_or(JointSet::kinect_v2);
    std::vector<BodyView> views;
    for (int s = 0; s < sensor_count(); ++s) {
      for (const Skeleton& body : bodies_per_sensor[std::size_t(s)]) {
        BodyView view{s, body.joint_set == joint_set ? body : convert(body, joint_set)};
        view.skeleton_in_world.check("bodies_per_sensor");
        view.skeleton_in_world.positions_m =
            world_from_sensor_[std::size_t(s)].apply(view.skeleton_in_world.positions_m);
        views.push_back(std::move(view));
      }
    }
    std::vector<FusedSkeleton> out;
    for (const std::vector<int>& group : associate_views(views, options_)) {
      std::vector<BodyView> members;
      for (int i : group) members.push_back(views[std::size_t(i)]);
      out.push_back(fuse_views(members, sensor_count(), options_));
    }
    return out;
  }

  /// Fuses the streams at each of `times_s`: every stream is sampled (SkeletonStream::at) and the
  /// instant fused; an instant no stream covers gives an empty list.
  std::vector<std::vector<FusedSkeleton>> fuse_streams(
      const std::vector<SkeletonStream>& streams, const std::vector<double>& times_s,
      std::optional<JointSet> joint_set = std::nullopt) const {
    require(int(streams.size()) == sensor_count(), "streams", "has ", streams.size(), " entries for ",
            sensor_count(), " sensors");
    std::vector<std::vector<FusedSkeleton>> out;
    out.reserve(times_s.size());
    for (double t : times_s) {
      require(std::isfinite(t), "times_s", "must be finite");
      std::vector<std::vector<Skeleton>> bodies(streams.size());
      for (std::size_t s = 0; s < streams.size(); ++s) {
        if (auto sampled = streams[s].at(t, options_)) bodies[s] = std::move(*sampled);
      }
      auto fused = fuse(bodies, joint_set);
      for (FusedSkeleton& f : fused) f.skeleton.timestamp_s = t;
      out.push_back(std::move(fused));
    }
    return out;
  }

 private:
  std::vector<geometry::RigidTransformd> world_from_sensor_;
  FusionOptions options_;
};

}  // namespace rigsense::body
