#pragma once
// Weighted Gaussian components and the mixture reduction steps of the GM-PHD filter
// (Vo and Ma 2006, Table II "pruning and merging"):
//   prune: drop components with w <= T;
//   merge: repeatedly take the heaviest remaining component j, merge every remaining i with
//          (m_i - m_j)' P^-1 (m_i - m_j) <= U into one (weights summed, means and covariances
//          weight-averaged);
//   cap:   keep the J_max heaviest.
// Two merge styles, both in use: "paper" (Table II: P = P_i^-1 of each candidate, merged
// covariance includes the spread of the means) and "toolbox" (Vo's gaus_merge.m: P_j^-1 of the
// heaviest, no spread term), which the numpy oracle defaults to.
//
// The merge is not all-pairs: components are sorted by their first state coordinate once, and
// each merge only tests the candidates inside the slab |x_i - x_j| <= sqrt(U P_00) (a Mahalanobis
// ball of radius U never reaches further along one axis), found by binary search; the same bound
// on the second coordinate is tested before the full quadratic form. Typical cost
// O(n log n + n k), k the components in a slab.
#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

namespace rigsense::tracking {

using TrackLabel = std::uint64_t;  ///< 0 = none; labels are handed out from 1 upwards

enum class MergeStyle { toolbox, paper };

template <int N, typename Scalar = double>
struct GaussianComponent {
  using State = Eigen::Matrix<Scalar, N, 1>;
  using Covariance = Eigen::Matrix<Scalar, N, N>;
  Scalar weight = 0;
  State mean = State::Zero();
  Covariance cov = Covariance::Identity();
  TrackLabel label = 0;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

template <int N, typename Scalar>
using ComponentList =
    std::vector<GaussianComponent<N, Scalar>, Eigen::aligned_allocator<GaussianComponent<N, Scalar>>>;

/// Removes the components with weight <= threshold (keeps the order of the others).
template <int N, typename Scalar>
void prune_components(ComponentList<N, Scalar>& components, Scalar threshold) {
  components.erase(std::remove_if(components.begin(), components.end(),
                                  [threshold](const auto& c) { return !(c.weight > threshold); }),
                   components.end());
}

/// Keeps the `max_components` heaviest (heaviest first).
template <int N, typename Scalar>
void cap_components(ComponentList<N, Scalar>& components, int max_components) {
  if (int(components.size()) <= max_components) return;
  std::partial_sort(components.begin(), components.begin() + max_components, components.end(),
                    [](const auto& a, const auto& b) { return a.weight > b.weight; });
  components.resize(max_components);
}

/// Which label a merged component carries.
enum class MergedLabel {
  heaviest,  ///< the heaviest member's (report 001: "associated with the highest weight")
  oldest,    ///< the smallest (oldest) member label: a birth or a clutter-made copy that merges
             ///< back into a track never takes the track's identity away
};

/// Greedy heaviest-first merge (see the header comment). Output is heaviest-first in merge
/// order, like the oracle.
template <int N, typename Scalar>
ComponentList<N, Scalar> merge_components(const ComponentList<N, Scalar>& in, Scalar threshold,
                                          MergeStyle style, MergedLabel label_rule = MergedLabel::heaviest) {
  using Component = GaussianComponent<N, Scalar>;
  using State = typename Component::State;
  using Covariance = typename Component::Covariance;
  const int n = int(in.size());
  ComponentList<N, Scalar> out;
  if (n == 0) return out;
  out.reserve(n);

  std::vector<int> by_weight(n), by_x(n);
  std::iota(by_weight.begin(), by_weight.end(), 0);
  std::iota(by_x.begin(), by_x.end(), 0);
  std::stable_sort(by_weight.begin(), by_weight.end(),
                   [&](int a, int b) { return in[a].weight > in[b].weight; });
  std::sort(by_x.begin(), by_x.end(), [&](int a, int b) { return in[a].mean(0) < in[b].mean(0); });
  std::vector<Scalar> sorted_x(n);
  for (int r = 0; r < n; ++r) sorted_x[r] = in[by_x[r]].mean(0);

  std::vector<Covariance, Eigen::aligned_allocator<Covariance>> inverses;
  // paper style: the slab (and the second-axis test) must cover every candidate's own P_i
  Scalar widest_variance = 0, widest_variance_1 = 0;
  if (style == MergeStyle::paper) {
    inverses.resize(n);
    for (int i = 0; i < n; ++i) {
      inverses[i] = in[i].cov.inverse();
      widest_variance = std::max(widest_variance, in[i].cov(0, 0));
      widest_variance_1 = std::max(widest_variance_1, in[i].cov(N > 1 ? 1 : 0, N > 1 ? 1 : 0));
    }
  }
  constexpr int second = N > 1 ? 1 : 0;
  std::vector<char> used(n, 0);
  std::vector<int> members;
  for (const int j : by_weight) {
    if (used[j]) continue;
    const Component& heaviest = in[j];
    const Covariance heaviest_inverse =
        style == MergeStyle::toolbox ? Covariance(heaviest.cov.inverse()) : Covariance::Zero();
    const Scalar reach =
        std::sqrt(threshold * (style == MergeStyle::toolbox ? heaviest.cov(0, 0) : widest_variance));
    // the same bound on the second axis: a cheap test before the full quadratic form
    const Scalar reach_1 = std::sqrt(
        threshold * (style == MergeStyle::toolbox ? heaviest.cov(second, second) : widest_variance_1));
    const Scalar x = heaviest.mean(0), y = heaviest.mean(second);
    const auto first = std::lower_bound(sorted_x.begin(), sorted_x.end(), x - reach) - sorted_x.begin();
    const auto last = std::upper_bound(sorted_x.begin(), sorted_x.end(), x + reach) - sorted_x.begin();
    members.clear();
    for (auto r = first; r < last; ++r) {
      const int i = by_x[r];
      if (used[i] || std::abs(in[i].mean(second) - y) > reach_1) continue;
      const State d = in[i].mean - heaviest.mean;
      const Scalar d2 = style == MergeStyle::toolbox ? d.dot(heaviest_inverse * d) : d.dot(inverses[i] * d);
      if (d2 <= threshold || i == j) members.push_back(i);
    }
    Component merged;
    merged.label = heaviest.label;
    merged.weight = 0;
    merged.mean.setZero();
    merged.cov.setZero();
    for (const int i : members) {
      merged.weight += in[i].weight;
      merged.mean += in[i].weight * in[i].mean;
      merged.cov += in[i].weight * in[i].cov;
      used[i] = 1;
      if (label_rule == MergedLabel::oldest && in[i].label != 0 && in[i].label < merged.label)
        merged.label = in[i].label;
    }
    merged.mean /= merged.weight;
    if (style == MergeStyle::paper) {
      for (const int i : members) {
        const State d = merged.mean - in[i].mean;
        merged.cov += in[i].weight * (d * d.transpose());
      }
    }
    merged.cov /= merged.weight;
    out.push_back(merged);
  }
  return out;
}

}  // namespace rigsense::tracking
