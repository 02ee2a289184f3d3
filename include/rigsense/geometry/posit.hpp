#pragma once
// POSIT: DeMenthon and Davis, "Model-Based Object Pose in 25 Lines of Code", IJCV 15, 1995
// (report 001 §3.1: head pose from facial landmarks and a 3-D face model; OpenCV 4 dropped it).
// With M_0 the reference model point, x_i, y_i normalised image coordinates (f = 1) and
// B = pinv([M_i - M_0]_{i>=1}) the object matrix, iterate from eps_i = 0:
//   I = B (x_i (1 + eps_i) - x_0),  J = B (y_i (1 + eps_i) - y_0)           (POS: eqs 5-6)
//   s = sqrt(|I| |J|),  i = I/|I|,  j = J/|J|,  k = i x j / |i x j|,  Z_0 = 1/s
//   eps_i = (M_i - M_0) . k / Z_0                                          (POSIT update)
// until the eps stop changing. The rows i, j, k are then projected onto the nearest rotation
// (the paper leaves them slightly non-orthogonal) and t = Z_0 (x_0, y_0, 1) - R M_0.
// POSIT converges to the scaled-orthographic fixed point, not the ML pose: for the best
// accuracy refine its result with refine_pose() (pnp_refine.hpp).
#include "rigsense/geometry/pose.hpp"

namespace rigsense::geometry {

struct PositOptions {
  int max_iterations = 100;
  double epsilon_tolerance = 1e-8;  ///< stop when max_i |eps_i change| falls below
  int reference_index = 0;          ///< which model point is M_0
  /// Smallest over largest eigenvalue of the model's scatter below which it is coplanar
  /// (POSIT's object matrix is then singular).
  double coplanar_eigenvalue_ratio = 1e-8;

  void check() const {
    require(max_iterations >= 1 && max_iterations <= 100000, "max_iterations", "must be in [1, 100000], got ",
            max_iterations);
    require(epsilon_tolerance > 0, "epsilon_tolerance", "must be positive, got ", epsilon_tolerance);
    require(reference_index >= 0, "reference_index", "must not be negative, got ", reference_index);
    require(coplanar_eigenvalue_ratio >= 0 && coplanar_eigenvalue_ratio < 1, "coplanar_eigenvalue_ratio",
            "must be in [0, 1), got ", coplanar_eigenvalue_ratio);
  }
};

/// POSIT from >= 4 non-coplanar model points (e.g. a 3-D face model in metres) and their pixels.
/// success = false for a coplanar model, no convergence, or points behind the camera.
template <typename Scalar>
PoseResult<Scalar> posit(const PointsRef<Scalar>& points_model, const PixelsRef<Scalar>& pixels,
                         const Intrinsics<Scalar>& intrinsics, const PositOptions& options = {});

}  // namespace rigsense::geometry

#include "rigsense/geometry/detail/posit_impl.hpp"

// The float and double instances: compiled once into rigsense_base (src/geometry/pose_solvers_*.cpp),
// extern for whatever links it (RIGSENSE_PREBUILT_POSE_SOLVERS), implicit for header-only users.
#define RIGSENSE_INSTANCE_POSIT(S)                                                                \
  template PoseResult<S> posit<S>(const PointsRef<S>&, const PixelsRef<S>&, const Intrinsics<S>&, \
                                  const PositOptions&)
#ifdef RIGSENSE_PREBUILT_POSE_SOLVERS
namespace rigsense::geometry {
extern RIGSENSE_INSTANCE_POSIT(float);
extern RIGSENSE_INSTANCE_POSIT(double);
}  // namespace rigsense::geometry
#endif
