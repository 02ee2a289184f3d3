#pragma once
// Time spent per category (thesis §6.7, Fig. 23): the time between a frame and the next is added to
// the category of the first frame, unless the gap exceeds `max_gap_s` (2 s in the thesis: the
// person was not tracked, the interval is not counted). Unlike the thesis, which differences the
// timestamps within each category's own list (so a short stay elsewhere is counted to the category
// around it), each interval goes to the category the person was in at its start.
// Frames whose timestamp goes backwards are skipped and counted; equal timestamps add nothing.
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>

#include "rigsense/core/errors.hpp"

namespace rigsense::body {

struct TimeAccountingOptions {
  double max_gap_s = 2.0;
  void check() const {
    require(std::isfinite(max_gap_s) && max_gap_s > 0, "max_gap_s", "must be > 0, got ", max_gap_s);
  }
};

class TimeAccounting {
 public:
  explicit TimeAccounting(const TimeAccountingOptions& options = {}) : options_((options.check(), options)) {}

  /// Adds a frame in `category` at `timestamp_s`; returns false (and counts it) when the clock went
  /// backwards or the timestamp is not finite. An empty category ends the current interval without
  /// counting it (e.g. a frame with no person).
  bool add(double timestamp_s, const std::string& category) {
    if (!std::isfinite(timestamp_s) || (last_time_s_ && timestamp_s < *last_time_s_)) {
      ++out_of_order_frames_;
      return false;
    }
    if (last_time_s_ && !last_category_.empty()) {
      const double gap = timestamp_s - *last_time_s_;
      if (gap > options_.max_gap_s) {
        ++gaps_dropped_;
        dropped_s_ += gap;
      } else {
        seconds_[last_category_] += gap;
      }
    }
    if (!category.empty()) seconds_.try_emplace(category, 0.0);
    last_time_s_ = timestamp_s;
    last_category_ = category;
    ++frames_;
    return true;
  }

  /// Seconds per category (every category seen, zero if it never lasted).
  const std::map<std::string, double>& seconds() const { return seconds_; }
  double seconds_in(const std::string& category) const {
    const auto it = seconds_.find(category);
    return it == seconds_.end() ? 0.0 : it->second;
  }
  double total_s() const {
    double total = 0;
    for (const auto& [name, s] : seconds_) total += s;
    return total;
  }
  /// Shares of total_s() per category (all zero when nothing was counted).
  std::map<std::string, double> fractions() const {
    std::map<std::string, double> out;
    const double total = total_s();
    for (const auto& [name, s] : seconds_) out[name] = total > 0 ? s / total : 0.0;
    return out;
  }
  int frames() const { return frames_; }
  int gaps_dropped() const { return gaps_dropped_; }
  double dropped_s() const { return dropped_s_; }
  int out_of_order_frames() const { return out_of_order_frames_; }

 private:
  TimeAccountingOptions options_;
  std::map<std::string, double> seconds_;
  std::optional<double> last_time_s_;
  std::string last_category_;
  int frames_ = 0, gaps_dropped_ = 0, out_of_order_frames_ = 0;
  double dropped_s_ = 0;
};

}  // namespace rigsense::body
