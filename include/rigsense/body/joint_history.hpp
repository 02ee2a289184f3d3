#pragma once
// The history of one joint over the last seconds (report 001 V29 Skeleton_history_joint, F24
// trackHand): time-stamped positions, bounded by a time window, with the path length and the
// mean speed over the window. Frames without the joint or going back in time are not added.
#include <deque>
#include <utility>

#include "rigsense/body/skeleton.hpp"

namespace rigsense::body {

class JointHistory {
 public:
  struct Sample {
    double time_s;
    Eigen::Vector3d position_m;
  };

  JointHistory(Joint joint, double window_s) : joint_(joint), window_s_(window_s) {
    require(std::isfinite(window_s) && window_s > 0, "window_s", "must be > 0, got ", window_s);
  }

  /// Adds the joint of `s` if usable and not older than the last sample; returns whether it did.
  bool push(const Skeleton& s) {
    if (!s.usable(joint_) || !std::isfinite(s.timestamp_s)) return false;
    if (!samples_.empty() && s.timestamp_s < samples_.back().time_s) {
      ++out_of_order_frames_;
      return false;
    }
    samples_.push_back({s.timestamp_s, s.position(joint_)});
    while (samples_.front().time_s < s.timestamp_s - window_s_) samples_.pop_front();
    return true;
  }
  const std::deque<Sample>& samples() const { return samples_; }
  /// Sum of the distances between consecutive samples in the window (metres).
  double path_length_m() const {
    double length = 0;
    for (std::size_t i = 1; i < samples_.size(); ++i)
      length += (samples_[i].position_m - samples_[i - 1].position_m).norm();
    return length;
  }
  /// path_length_m over the time the window spans; 0 with fewer than two samples.
  double mean_speed_mps() const {
    if (samples_.size() < 2) return 0;
    const double span = samples_.back().time_s - samples_.front().time_s;
    return span > 0 ? path_length_m() / span : 0;
  }
  int out_of_order_frames() const { return out_of_order_frames_; }

 private:
  Joint joint_;
  double window_s_;
  std::deque<Sample> samples_;
  int out_of_order_frames_ = 0;
};

}  // namespace rigsense::body
