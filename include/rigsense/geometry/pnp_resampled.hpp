#pragma once
// EPnP with resampling, exactly as report 001 §5.2.1 and report 000 §2.2.2 describe it:
//   loop: EPnP on the current pairs (all of them at first); reproject every pair with that pose;
//         count the pairs whose error exceeds threshold_px;
//         if that count <= max_outlier_fraction * N (the reports' 40 %): stop, output the pose;
//         else draw a random subset_fraction * N of the N pairs (their 60 %) and loop again,
//         at most max_loops times.
// The reports give no pixel threshold and no loop limit; the defaults below (8 px, 100 loops)
// are this project's. It keeps its row as the documented mode, but it cannot work at the
// outlier rates it was meant for: a random 60 % subset of 20 pairs with 6 outliers is clean with
// probability C(14,12)/C(20,12) < 0.1 %, and at 50 % outliers the stop test (<= 40 % outliers)
// cannot be met by the true pose at all. Use solve_pnp_robust() (pnp_robust.hpp) instead;
// docs/geometry-pose.md has the measured success rates of both.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "rigsense/geometry/epnp.hpp"

namespace rigsense::geometry {

struct ResampledPnPOptions {
  double threshold_px = 8.0;          ///< a pair is an outlier above this reprojection error
  double max_outlier_fraction = 0.4;  ///< stop when outliers <= this fraction of all pairs
  double subset_fraction = 0.6;       ///< each resample draws this fraction of all pairs
  int max_loops = 100;                ///< "a predefined number" of loops in the reports
  uint64_t seed = 0;
  EPnPOptions epnp;

  void check() const {
    require(std::isfinite(threshold_px) && threshold_px > 0, "threshold_px", "must be positive, got ",
            threshold_px);
    require(max_outlier_fraction >= 0 && max_outlier_fraction < 1, "max_outlier_fraction",
            "must be in [0, 1), got ", max_outlier_fraction);
    require(subset_fraction > 0 && subset_fraction <= 1, "subset_fraction", "must be in (0, 1], got ",
            subset_fraction);
    require(max_loops >= 1, "max_loops", "must be at least 1, got ", max_loops);
    epnp.check();
  }
};

/// success = true only when a loop met the stop test; on the loop limit the pose with the
/// fewest outliers seen is returned with success = false. `iterations` counts loops.
template <typename Scalar>
PoseResult<Scalar> solve_pnp_resampled(const PointsRef<Scalar>& points_world, const PixelsRef<Scalar>& pixels,
                                       const Intrinsics<Scalar>& intrinsics,
                                       const ResampledPnPOptions& options = {}) {
  options.check();
  check_pnp_input<Scalar>(points_world, pixels, intrinsics, 4);
  const int n = int(points_world.rows());
  const int subset_size = std::max(4, int(std::lround(options.subset_fraction * n)));
  const Scalar threshold = Scalar(options.threshold_px);
  const int max_outliers = int(std::floor(options.max_outlier_fraction * n));
  PnPPoints<Scalar> all_points = points_world;
  PnPPixels<Scalar> all_normalised(n, 2);
  for (int i = 0; i < n; ++i) {
    all_normalised.row(i) = normalised_from_pixel(intrinsics, pixels(i, 0), pixels(i, 1)).transpose();
  }
  std::mt19937_64 rng(options.seed);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::vector<Scalar> subset_points, subset_normalised;

  PoseResult<Scalar> best;
  int best_outliers = n + 1;
  int current_size = n;  // the first loop uses every pair
  for (int loop = 1; loop <= options.max_loops; ++loop) {
    subset_points.clear();
    subset_normalised.clear();
    for (int k = 0; k < current_size; ++k) {
      const int i = order[k];
      for (int c = 0; c < 3; ++c) subset_points.push_back(all_points(i, c));
      subset_normalised.push_back(all_normalised(i, 0));
      subset_normalised.push_back(all_normalised(i, 1));
    }
    RigidTransform<Scalar> cam_from_world;
    if (detail::epnp_normalised(subset_points.data(), subset_normalised.data(), current_size, options.epnp,
                                cam_from_world)) {
      PoseResult<Scalar> candidate;
      candidate.pose.cam_from_world = cam_from_world;
      score_pose<Scalar>(candidate, points_world, pixels, intrinsics, threshold);
      const int outliers = n - candidate.num_inliers;
      if (outliers < best_outliers) {
        best = std::move(candidate);
        best_outliers = outliers;
      }
      best.iterations = loop;
      if (outliers <= max_outliers) {
        best.success = true;
        best.message.clear();
        return best;
      }
    }
    best.iterations = loop;
    // Too many outliers: a random subset_fraction of all pairs for the next loop.
    std::shuffle(order.begin(), order.end(), rng);
    current_size = subset_size;
  }
  best.success = false;
  if (best.inlier_mask.size() != n) {  // EPnP failed in every loop (degenerate pairs)
    best.inlier_mask = PnPMask::Constant(n, false);
    best.reprojection_errors_px.setConstant(n, std::numeric_limits<Scalar>::infinity());
  }
  best.message = "EPnP with resampling reached its loop limit (" + std::to_string(options.max_loops) +
                 ") with more than " + std::to_string(max_outliers) + " outliers";
  return best;
}

}  // namespace rigsense::geometry

// The float and double instances: compiled once into rigsense_base (src/geometry/pose_solvers_*.cpp),
// extern for whatever links it (RIGSENSE_PREBUILT_POSE_SOLVERS), implicit for header-only users.
#define RIGSENSE_INSTANCE_PNP_RESAMPLED(S)                                                \
  template PoseResult<S> solve_pnp_resampled<S>(const PointsRef<S>&, const PixelsRef<S>&, \
                                                const Intrinsics<S>&, const ResampledPnPOptions&)
#ifdef RIGSENSE_PREBUILT_POSE_SOLVERS
namespace rigsense::geometry {
extern RIGSENSE_INSTANCE_PNP_RESAMPLED(float);
extern RIGSENSE_INSTANCE_PNP_RESAMPLED(double);
}  // namespace rigsense::geometry
#endif
