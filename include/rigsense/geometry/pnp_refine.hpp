#pragma once
// 6-DoF refinement of a camera pose by Levenberg-Marquardt on the pixel reprojection error,
//   min_{R,t} sum_i rho(|| pi(K (R X_i + t)) - u_i ||)          (rho: squared, Huber or Cauchy),
// the maximum-likelihood estimate under Gaussian pixel noise (what OpenCV's SOLVEPNP_ITERATIVE
// minimises). Steps are left-multiplied, T <- exp([omega, v]) T, with the analytic Jacobian
//   d x_cam / d omega = -[x_cam]_x,  d x_cam / d v = I,
//   d (u, v) / d x_cam = [[fx/z, s/z, -(fx x + s y)/z^2], [0, fy/z, -fy y/z^2]].
// Robust losses are iteratively reweighted (Huber w = min(1, c/r), Cauchy w = 1/(1 + (r/c)^2)).
#include <limits>

#include "rigsense/geometry/detail/procrustes.hpp"
#include "rigsense/geometry/pose.hpp"

namespace rigsense::geometry {

enum class RobustLoss { squared, huber, cauchy };

struct PoseRefinementOptions {
  int max_iterations = 50;
  RobustLoss loss = RobustLoss::squared;
  double loss_scale_px = 2.0;     ///< the Huber / Cauchy scale c (ignored by squared)
  double step_tolerance = 1e-12;  ///< stop when the step norm (rad, m) falls below
  double cost_tolerance = 1e-14;  ///< stop when the relative cost decrease falls below
  double initial_damping = 1e-3;  ///< Marquardt's lambda, relative to diag(J^T J)
  /// Pairs with a final error above this are not inliers in the result's mask (+inf: every
  /// pair that was used and lies in front of the camera).
  double inlier_threshold_px = std::numeric_limits<double>::infinity();

  void check() const {
    require(max_iterations >= 0 && max_iterations <= 10000, "max_iterations", "must be in [0, 10000], got ",
            max_iterations);
    require(std::isfinite(loss_scale_px) && loss_scale_px > 0, "loss_scale_px", "must be positive, got ",
            loss_scale_px);
    require(step_tolerance >= 0 && cost_tolerance >= 0, "step_tolerance",
            "tolerances must not be negative, got ", step_tolerance, " and ", cost_tolerance);
    require(std::isfinite(initial_damping) && initial_damping > 0, "initial_damping",
            "must be positive, got ", initial_damping);
    require(inlier_threshold_px > 0, "inlier_threshold_px", "must be positive, got ", inlier_threshold_px);
  }
};

/// Refines `initial` on the pairs where `use` is true (empty `use`: all pairs); needs at least 3
/// used pairs (6 unknowns, 2 equations each). success = false when the used points do not all
/// lie in front of the camera at the end, or the cost is not finite. `iterations` counts LM
/// steps tried.
template <typename Scalar>
PoseResult<Scalar> refine_pose(const Pose<Scalar>& initial, const PointsRef<Scalar>& points_world,
                               const PixelsRef<Scalar>& pixels, const Intrinsics<Scalar>& intrinsics,
                               const PoseRefinementOptions& options = {}, const PnPMask& use = PnPMask());

}  // namespace rigsense::geometry

#include "rigsense/geometry/detail/pnp_refine_impl.hpp"

// The float and double instances: compiled once into rigsense_base (src/geometry/pose_solvers_*.cpp),
// extern for whatever links it (RIGSENSE_PREBUILT_POSE_SOLVERS), implicit for header-only users.
#define RIGSENSE_INSTANCE_REFINE_POSE(S)                                                          \
  template PoseResult<S> refine_pose<S>(const Pose<S>&, const PointsRef<S>&, const PixelsRef<S>&, \
                                        const Intrinsics<S>&, const PoseRefinementOptions&, const PnPMask&)
#ifdef RIGSENSE_PREBUILT_POSE_SOLVERS
namespace rigsense::geometry {
extern RIGSENSE_INSTANCE_REFINE_POSE(float);
extern RIGSENSE_INSTANCE_REFINE_POSE(double);
}  // namespace rigsense::geometry
#endif
