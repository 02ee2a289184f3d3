#pragma once
// CLEAR MOT metrics for labelled tracks (Bernardin and Stiefelhagen, "Evaluating multiple object
// tracking performance: the CLEAR MOT metrics", EURASIP JIVP 2008, §2.1):
//   per frame, keep last frame's truth->track correspondences that are still within `threshold`,
//   match the rest by minimum-cost assignment on distance (pairs beyond threshold forbidden);
//   a truth object matched to a different track than the last time it was matched is a
//   mismatch (id switch);
//   MOTA = 1 - sum(misses + false positives + mismatches) / sum(truth objects),
//   MOTP = sum(distance of matches) / number of matches.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/tracking/assignment.hpp"

namespace rigsense::tracking {

struct ClearMot {
  long truth = 0, matches = 0, misses = 0, false_positives = 0, id_switches = 0;
  double distance_sum = 0;
  std::map<std::int64_t, int> id_switches_of_truth;  ///< per truth id

  double mota() const {
    return truth > 0 ? 1.0 - double(misses + false_positives + id_switches) / truth : 1.0;
  }
  double motp() const { return matches > 0 ? distance_sum / matches : 0.0; }
};

class ClearMotAccumulator {
 public:
  explicit ClearMotAccumulator(double threshold) : threshold_(threshold) {
    require(threshold > 0 && std::isfinite(threshold), "threshold", "must be positive and finite, got ",
            threshold);
  }

  using Points = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// One frame: truth ids and points (n x d), track ids and points (m x d).
  void add_frame(const std::vector<std::int64_t>& truth_ids, const Eigen::Ref<const Points>& truth_points,
                 const std::vector<std::int64_t>& track_ids, const Eigen::Ref<const Points>& track_points) {
    require(Eigen::Index(truth_ids.size()) == truth_points.rows(), "truth_points",
            "must have one row per truth id");
    require(Eigen::Index(track_ids.size()) == track_points.rows(), "track_points",
            "must have one row per track id");
    require(
        truth_points.rows() == 0 || track_points.rows() == 0 || truth_points.cols() == track_points.cols(),
        "track_points", "must have the dimension of truth_points");
    const int n = int(truth_ids.size()), m = int(track_ids.size());
    std::vector<int> track_of(n, -1);
    std::vector<char> track_used(m, 0);
    auto distance = [&](int i, int j) { return (truth_points.row(i) - track_points.row(j)).norm(); };
    // 1. keep last frame's correspondences that still hold
    for (int i = 0; i < n; ++i) {
      const auto last = current_.find(truth_ids[i]);
      if (last == current_.end()) continue;
      for (int j = 0; j < m; ++j) {
        if (!track_used[j] && track_ids[j] == last->second && distance(i, j) < threshold_) {
          track_of[i] = j;
          track_used[j] = 1;
          break;
        }
      }
    }
    // 2. assign the rest (forbidden pairs cost more than any allowed set of matches)
    std::vector<int> rows, cols;
    for (int i = 0; i < n; ++i)
      if (track_of[i] < 0) rows.push_back(i);
    for (int j = 0; j < m; ++j)
      if (!track_used[j]) cols.push_back(j);
    if (!rows.empty() && !cols.empty()) {
      const double forbidden = 1e6 * threshold_ * double(rows.size() + cols.size());
      Eigen::MatrixXd cost(rows.size(), cols.size());
      for (size_t a = 0; a < rows.size(); ++a)
        for (size_t b = 0; b < cols.size(); ++b) {
          const double d = distance(rows[a], cols[b]);
          cost(a, b) = d < threshold_ ? d : forbidden;
        }
      const Assignment assignment = min_cost_assignment(cost);
      for (size_t a = 0; a < rows.size(); ++a) {
        const int b = assignment.column_of_row[a];
        if (b < 0 || cost(a, b) >= forbidden) continue;
        track_of[rows[a]] = cols[b];
        track_used[cols[b]] = 1;
      }
    }
    // 3. count
    result_.truth += n;
    for (int i = 0; i < n; ++i) {
      if (track_of[i] < 0) {
        ++result_.misses;
        continue;
      }
      const std::int64_t id = truth_ids[i], track = track_ids[track_of[i]];
      ++result_.matches;
      result_.distance_sum += distance(i, track_of[i]);
      const auto last = last_matched_.find(id);
      if (last != last_matched_.end() && last->second != track) {
        ++result_.id_switches;
        ++result_.id_switches_of_truth[id];
      }
      last_matched_[id] = track;
    }
    for (int j = 0; j < m; ++j) result_.false_positives += track_used[j] ? 0 : 1;
    current_.clear();
    for (int i = 0; i < n; ++i)
      if (track_of[i] >= 0) current_[truth_ids[i]] = track_ids[track_of[i]];
  }

  const ClearMot& result() const { return result_; }

 private:
  double threshold_;
  ClearMot result_;
  std::map<std::int64_t, std::int64_t> current_;       // truth -> track in the last frame
  std::map<std::int64_t, std::int64_t> last_matched_;  // truth -> the track it was last matched to
};

}  // namespace rigsense::tracking
