#pragma once
// EPnP: Lepetit, Moreno-Noguer, Fua, "EPnP: An Accurate O(n) Solution to the PnP Problem",
// IJCV 81(2), 2009 (report 001 §5.2, ref [13]). Every world point is a barycentric combination
// of four control points, X_i = sum_j alpha_ij c_j (three for a planar scene); the camera-frame
// control points are the null space of the 2n x 12 system M x = 0 (eq 7), found as
//   x = sum_{k=1..N} beta_k v_k,   v_k the eigenvectors of the 12 x 12 M^T M (eq 8),
// with the betas from the six control-point distances ||c_a - c_b||^2 (eqs 9-13). The solutions
// for N = 1..4 are each polished by Gauss-Newton on the betas (§3.4) and the one with the
// smallest reprojection error wins; R, t then come from the control points by Procrustes.
//
// Cost: O(n) for the barycentric coordinates and M^T M, which is accumulated in closed form
// (sum_i alpha alpha^T (x) [[1,0,-x],[0,1,-y],[-x,-y,x^2+y^2]]) without forming M; the
// Procrustes step is done on the control points alone, which for PCA-aligned control points is
// exactly the least-squares fit over all points (sum_i alpha_ij alpha_ik = n delta_jk).
// Under noise the answer depends on the control points' placement, i.e. on each PCA axis's
// sign, which an eigen-solver returns arbitrarily: rigsense fixes it (EPnPOptions), and with
// OpenCV's signs it reproduces OpenCV's EPNP (docs/geometry-pose.md, "Why ours and OpenCV's EPnP differ").
#include <string>

#include "rigsense/geometry/pose.hpp"

namespace rigsense::geometry {

struct EPnPOptions {
  bool gauss_newton = true;         ///< polish each N = 1..4 solution's betas (paper §3.4)
  int gauss_newton_iterations = 5;  ///< as in the authors' code and OpenCV
  /// Smallest over largest PCA eigenvalue of the points below which the scene is planar and
  /// three control points are used (paper §3.5).
  double planar_eigenvalue_ratio = 1e-8;
  /// Middle over largest PCA eigenvalue below which the points are collinear (no pose).
  double collinear_eigenvalue_ratio = 1e-10;
  /// Bit j set: control point j+1 goes on the negative side of PCA axis j (largest spread first).
  /// Under noise EPnP's answer depends on this placement; the eigen-solver's sign is arbitrary
  /// (rigsense fixes it: each axis's largest component positive). With the right bits our EPnP
  /// reproduces OpenCV's EPNP to 1e-6 deg (tests/cpp/geometry/test_epnp.cpp, docs/geometry-pose.md).
  int control_point_signs = 0;

  void check() const {
    require(gauss_newton_iterations >= 0 && gauss_newton_iterations <= 100, "gauss_newton_iterations",
            "must be in [0, 100], got ", gauss_newton_iterations);
    require(planar_eigenvalue_ratio >= 0 && planar_eigenvalue_ratio < 1, "planar_eigenvalue_ratio",
            "must be in [0, 1), got ", planar_eigenvalue_ratio);
    require(collinear_eigenvalue_ratio >= 0 && collinear_eigenvalue_ratio < 1, "collinear_eigenvalue_ratio",
            "must be in [0, 1), got ", collinear_eigenvalue_ratio);
    require(control_point_signs >= 0 && control_point_signs < 8, "control_point_signs",
            "must be a 3-bit mask in [0, 7], got ", control_point_signs);
  }
};

/// EPnP on all pairs (n >= 4; non-planar or planar). Bad input (count, NaN, K) throws
/// InvalidArgument; a degenerate configuration (coincident or collinear points, no solution in
/// front of the camera) is success = false with a message. The result's inlier mask marks every
/// pair in front of the camera; its errors are every pair's pixel error.
template <typename Scalar>
PoseResult<Scalar> epnp(const PointsRef<Scalar>& points_world, const PixelsRef<Scalar>& pixels,
                        const Intrinsics<Scalar>& intrinsics, const EPnPOptions& options = {});

namespace detail {
/// The kernel on normalised coordinates (x/z, y/z): `points` n x 3 and `normalised` n x 2, both
/// row-major contiguous, n >= 4. Returns false (and why) for degenerate input; no allocation
/// beyond O(n) scratch. Used by the robust estimators on their subsets.
template <typename Scalar>
bool epnp_normalised(const Scalar* points, const Scalar* normalised, int n, const EPnPOptions& options,
                     RigidTransform<Scalar>& cam_from_world, std::string* why = nullptr);
}  // namespace detail

}  // namespace rigsense::geometry

#include "rigsense/geometry/detail/epnp_impl.hpp"

// The float and double instances: compiled once into rigsense_base (src/geometry/pose_solvers_*.cpp),
// extern for whatever links it (RIGSENSE_PREBUILT_POSE_SOLVERS), implicit for header-only users.
#define RIGSENSE_INSTANCE_EPNP(S)                                                                \
  template PoseResult<S> epnp<S>(const PointsRef<S>&, const PixelsRef<S>&, const Intrinsics<S>&, \
                                 const EPnPOptions&)
#ifdef RIGSENSE_PREBUILT_POSE_SOLVERS
namespace rigsense::geometry {
extern RIGSENSE_INSTANCE_EPNP(float);
extern RIGSENSE_INSTANCE_EPNP(double);
}  // namespace rigsense::geometry
#endif
