#pragma once
// Track management on top of a labelled GM-PHD mixture: turns the components with weight above
// the extraction threshold into tracks with stable identities.
//  - one estimate per label: when two extracted components share a label (a component updated
//    by two measurements), the heavier keeps it and the other is given a fresh one (Panta, Clark,
//    Vo 2009, "Data association and track management for the GM-PHD filter");
//  - confirmation: a label becomes a confirmed track after `confirm_frames` consecutive
//    extractions (clutter seldom chains that long), only confirmed tracks are reported;
//  - deletion: a confirmed track whose weight falls below the threshold (a missed detection,
//    an occlusion) is still reported at its predicted state for `max_coast_frames` frames while a
//    component with its label survives, then deleted.
#include <Eigen/Core>
#include <algorithm>
#include <unordered_map>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/tracking/gaussian_mixture.hpp"

namespace rigsense::tracking {

struct TrackOptions {
  int confirm_frames = 2;    ///< consecutive extractions before a label is reported
  int max_coast_frames = 2;  ///< frames a confirmed track is reported without an extraction
  /// A label whose weight reaches this is confirmed at once (a birth the model is sure of);
  /// above 1 (the default) turns this off.
  double confirm_weight = 2.0;
  /// Consecutive extractions a label needs when it was split off a duplicate (a component that
  /// shared its label with a heavier one: usually clutter next to a track, sometimes two
  /// targets parting).
  int split_confirm_frames = 2;

  void check() const {
    require(confirm_frames >= 1, "confirm_frames", "must be >= 1, got ", confirm_frames);
    require(max_coast_frames >= 0, "max_coast_frames", "must be >= 0, got ", max_coast_frames);
    require(split_confirm_frames >= 1, "split_confirm_frames", "must be >= 1, got ", split_confirm_frames);
    require(confirm_weight > 0, "confirm_weight", "must be positive, got ", confirm_weight);
  }
};

template <int N, typename Scalar = double>
struct TrackEstimate {
  TrackLabel id = 0;
  Eigen::Matrix<Scalar, N, 1> state;
  Scalar weight = 0;      ///< the weight of the component it was read from
  int frames_missed = 0;  ///< > 0 while coasting
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

template <int N, typename Scalar>
using EstimateList =
    std::vector<TrackEstimate<N, Scalar>, Eigen::aligned_allocator<TrackEstimate<N, Scalar>>>;

template <int N, typename Scalar = double>
class TrackManager {
 public:
  explicit TrackManager(const TrackOptions& options = {}) : options_(options) { options_.check(); }

  /// Relabels duplicate labels in `components` (using `next_label`), updates the track records
  /// and returns the confirmed tracks (extracted first, then coasting ones), ids ascending.
  EstimateList<N, Scalar> update(ComponentList<N, Scalar>& components, Scalar extract_threshold,
                                 TrackLabel& next_label) {
    std::vector<int> extracted;
    for (int i = 0; i < int(components.size()); ++i) {
      if (components[i].weight > extract_threshold) extracted.push_back(i);
    }
    std::sort(extracted.begin(), extracted.end(),
              [&](int a, int b) { return components[a].weight > components[b].weight; });
    // The heaviest component of every label (for coasting), before relabelling duplicates.
    std::unordered_map<TrackLabel, int> heaviest_of_label;
    for (int i = 0; i < int(components.size()); ++i) {
      auto [it, inserted] = heaviest_of_label.try_emplace(components[i].label, i);
      if (!inserted && components[i].weight > components[it->second].weight) it->second = i;
    }
    std::unordered_map<TrackLabel, char> seen;
    std::unordered_map<TrackLabel, char> split_off;  // labels handed to duplicates this frame
    for (const int i : extracted) {
      if (!seen.emplace(components[i].label, 1).second) {
        components[i].label = next_label++;
        split_off[components[i].label] = 1;
      }
      seen[components[i].label] = 1;
    }

    EstimateList<N, Scalar> out;
    std::unordered_map<TrackLabel, Record> next_records;
    for (const int i : extracted) {
      const auto& c = components[i];
      Record record;
      record.needed = options_.confirm_frames;
      const auto old = records_.find(c.label);
      if (old != records_.end()) record = old->second;
      if (split_off.count(c.label)) record.needed = options_.split_confirm_frames;
      record.hits += 1;
      record.misses = 0;
      record.confirmed =
          record.confirmed || record.hits >= record.needed || c.weight >= options_.confirm_weight;
      next_records[c.label] = record;
      if (record.confirmed) out.push_back(estimate_of(c, 0));
    }
    for (const auto& [label, record] : records_) {
      if (!record.confirmed || next_records.count(label)) continue;
      const auto it = heaviest_of_label.find(label);
      if (it == heaviest_of_label.end() || record.misses + 1 > options_.max_coast_frames) continue;
      Record coasting = record;
      coasting.misses += 1;
      next_records[label] = coasting;
      out.push_back(estimate_of(components[it->second], coasting.misses));
    }
    records_ = std::move(next_records);
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
    return out;
  }

  void reset() { records_.clear(); }

 private:
  struct Record {
    int hits = 0, misses = 0;
    int needed = 0;  ///< extractions before confirmation
    bool confirmed = false;
  };
  static TrackEstimate<N, Scalar> estimate_of(const GaussianComponent<N, Scalar>& c, int misses) {
    TrackEstimate<N, Scalar> e;
    e.id = c.label;
    e.state = c.mean;
    e.weight = c.weight;
    e.frames_missed = misses;
    return e;
  }

  TrackOptions options_;
  std::unordered_map<TrackLabel, Record> records_;
};

}  // namespace rigsense::tracking
