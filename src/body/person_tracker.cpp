#include "rigsense/body/person_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "rigsense/tracking/assignment.hpp"

namespace rigsense::body {

void PersonTrackerOptions::check() const {
  require(std::isfinite(gate_m) && gate_m > 0, "gate_m", "must be positive, got ", gate_m);
  require(std::isfinite(max_speed_m_s) && max_speed_m_s >= 0, "max_speed_m_s", "must be >= 0, got ",
          max_speed_m_s);
  require(std::isfinite(max_gate_m) && max_gate_m >= gate_m, "max_gate_m", "must be >= gate_m, got ",
          max_gate_m);
  require(confirm_hits >= 1, "confirm_hits", "must be >= 1, got ", confirm_hits);
  require(std::isfinite(forget_after_s) && forget_after_s > 0, "forget_after_s", "must be positive, got ",
          forget_after_s);
  require(velocity_smoothing > 0 && velocity_smoothing <= 1, "velocity_smoothing", "must be in (0, 1], got ",
          velocity_smoothing);
}

Eigen::Vector3d torso_point(const Skeleton& skeleton) {
  const auto mean_of = [&](std::initializer_list<Joint> joints) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (const Joint j : joints) {
      if (skeleton.usable(j)) sum += skeleton.position(j), ++n;
    }
    return n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Constant(std::nan(""));
  };
  Eigen::Vector3d torso = mean_of({Joint::spine_shoulder, Joint::shoulder_left, Joint::shoulder_right});
  if (!torso.allFinite()) torso = mean_of({Joint::neck, Joint::head});
  if (!torso.allFinite()) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (int j = 0; j < skeleton.size(); ++j) {
      if (skeleton.usable(j)) sum += skeleton.position(j), ++n;
    }
    if (n > 0) torso = sum / n;
  }
  return torso;
}

PersonTracker::PersonTracker(const PersonTrackerOptions& options) : options_((options.check(), options)) {}

const TrackedPerson* PersonTracker::find(int id) const {
  for (const auto& t : tracks_) {
    if (t.id == id && t.confirmed) return &t;
  }
  return nullptr;
}

std::vector<TrackedPerson> PersonTracker::update(double timestamp_s,
                                                 const std::vector<Skeleton>& people_in_world) {
  require(std::isfinite(timestamp_s), "timestamp_s", "must be finite, got ", timestamp_s);
  require(timestamp_s >= last_timestamp_s_, "timestamp_s", "went backwards: ", timestamp_s, " after ",
          last_timestamp_s_);
  last_timestamp_s_ = timestamp_s;
  std::vector<const Skeleton*> people;
  std::vector<Eigen::Vector3d> torsos;
  for (const Skeleton& s : people_in_world) {
    const Eigen::Vector3d torso = torso_point(s);
    if (!torso.allFinite()) continue;
    people.push_back(&s);
    torsos.push_back(torso);
  }
  const int n = int(tracks_.size()), m = int(people.size());
  // Costs: distance to the prediction; an unconfirmed track pays a little more, so where a
  // confirmed track and a new one both fit a person, the confirmed one keeps it.
  constexpr double kForbidden = 1e9;
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(n, m, kForbidden);
  for (int i = 0; i < n; ++i) {
    const TrackedPerson& t = tracks_[std::size_t(i)];
    const double dt = std::max(0.0, timestamp_s - t.last_seen_s);
    const double gate = std::min(options_.max_gate_m, options_.gate_m + options_.max_speed_m_s * dt);
    const Eigen::Vector3d predicted = t.torso_in_world + t.velocity_m_s * std::min(dt, 0.5);
    for (int j = 0; j < m; ++j) {
      const double d = (torsos[std::size_t(j)] - predicted).norm();
      if (d <= gate) cost(i, j) = d + (t.confirmed ? 0.0 : 0.05);
    }
  }
  std::vector<int> track_of_person(std::size_t(m), -1);
  if (n > 0 && m > 0) {
    const auto assignment = tracking::min_cost_assignment(cost);
    for (int i = 0; i < n; ++i) {
      const int j = assignment.column_of_row[std::size_t(i)];
      if (j >= 0 && cost(i, j) < kForbidden) track_of_person[std::size_t(j)] = i;
    }
  }
  for (auto& t : tracks_) t.seen = false;
  for (int j = 0; j < m; ++j) {
    const int i = track_of_person[std::size_t(j)];
    if (i < 0) continue;
    TrackedPerson& t = tracks_[std::size_t(i)];
    const double dt = timestamp_s - t.last_seen_s;
    if (dt > 1e-6) {
      const Eigen::Vector3d velocity = (torsos[std::size_t(j)] - t.torso_in_world) / dt;
      t.velocity_m_s =
          options_.velocity_smoothing * velocity + (1 - options_.velocity_smoothing) * t.velocity_m_s;
    }
    t.torso_in_world = torsos[std::size_t(j)];
    t.skeleton_in_world = *people[std::size_t(j)];
    t.last_seen_s = timestamp_s;
    t.seen = true;
    ++t.hits;
    if (t.hits >= options_.confirm_hits) t.confirmed = true;
  }
  // Ends: an unconfirmed track at its first miss (a flicker, not a person), a confirmed one after
  // forget_after_s unseen.
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const TrackedPerson& t) {
                                 if (t.seen) return false;
                                 return !t.confirmed || timestamp_s - t.last_seen_s > options_.forget_after_s;
                               }),
                tracks_.end());
  for (int j = 0; j < m; ++j) {
    if (track_of_person[std::size_t(j)] >= 0) continue;
    TrackedPerson t;
    t.id = next_id_++;
    t.skeleton_in_world = *people[std::size_t(j)];
    t.torso_in_world = torsos[std::size_t(j)];
    t.first_seen_s = t.last_seen_s = timestamp_s;
    t.hits = 1;
    t.confirmed = options_.confirm_hits <= 1;
    t.seen = true;
    tracks_.push_back(std::move(t));
  }
  std::vector<TrackedPerson> out;
  for (const auto& t : tracks_) {
    if (t.confirmed && t.seen) out.push_back(t);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

}  // namespace rigsense::body
