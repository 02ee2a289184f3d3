#pragma once
// EPnP definitions (declared in rigsense/geometry/epnp.hpp). Equation numbers: Lepetit 2009.
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "rigsense/geometry/detail/point_spread.hpp"
#include "rigsense/geometry/detail/procrustes.hpp"
#include "rigsense/geometry/p3p.hpp"

namespace rigsense::geometry {
namespace detail {

/// Index of the product beta_k beta_l (k <= l) in the order b11 b12 b22 b13 b23 b33 b14 ...
constexpr int beta_product_index(int k, int l) { return l * (l + 1) / 2 + k; }

/// Sum of normalised reprojection distances of (R, t) (the authors' and OpenCV's criterion for
/// choosing among EPnP's solutions); a point behind the camera costs 1e6, so such a pose is
/// never preferred.
template <typename Scalar>
Scalar epnp_reprojection_cost(const Scalar* points, const Scalar* normalised, int n,
                              const Eigen::Matrix<Scalar, 3, 3>& R, const Eigen::Matrix<Scalar, 3, 1>& t) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  Scalar cost = 0;
  for (int i = 0; i < n; ++i) {
    const Vector3 p = R * Eigen::Map<const Vector3>(points + 3 * i) + t;
    if (!(p.z() > 0)) {
      cost += Scalar(1e6);
      continue;
    }
    const Scalar inv_z = 1 / p.z();
    const Scalar du = p.x() * inv_z - normalised[2 * i], dv = p.y() * inv_z - normalised[2 * i + 1];
    cost += std::sqrt(du * du + dv * dv);
  }
  return cost;
}

/// The EPnP solver for NC control points (4: general, 3: planar).
template <typename Scalar, int NC>
class EPnPKernel {
 public:
  static constexpr int kDim = 3 * NC;                  // unknowns: the camera control points
  static constexpr int kPairs = NC * (NC - 1) / 2;     // control-point distances
  static constexpr int kProducts = NC * (NC + 1) / 2;  // beta_k beta_l, k <= l
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Betas = Eigen::Matrix<Scalar, NC, 1>;
  // Dynamic-size matrices with the general case's maximum sizes (no heap), for both NC: the eigen-solver
  // and the LDLT are then instantiated once per scalar rather than once per NC and fixed size.
  // Those instances were most of this solver's compile time (Eigen's template instantiation:
  // 74 %): the float instances compile in 44 s instead of 90 s at -O1, side by side.
  static constexpr int kMaxSize = 12;  // kDim of the general case (NC = 4); kProducts <= 10
  static_assert(kDim <= kMaxSize && kProducts <= kMaxSize, "the shared type must hold every NC's matrices");
  using SmallMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxSize, kMaxSize>;
  using SmallVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, 0, kMaxSize, 1>;

  /// `axes` columns: PCA directions, largest spread first; `scales`: sqrt(eigenvalue / n).
  EPnPKernel(const Scalar* points, const Scalar* normalised, int n, const Vector3& centroid,
             const Matrix3& axes, const Vector3& scales)
      : points_(points), normalised_(normalised), n_(n) {
    control_world_[0] = centroid;
    for (int j = 1; j < NC; ++j) {
      axes_[j - 1] = axes.col(j - 1);
      scales_[j - 1] = scales(j - 1);
      control_world_[j] = centroid + scales(j - 1) * axes.col(j - 1);
    }
  }

  /// Solves; false when no finite solution exists. `cost` is the sum of normalised
  /// reprojection distances of the chosen solution.
  bool solve(const EPnPOptions& options, RigidTransform<Scalar>& cam_from_world, Scalar& cost) {
    accumulate_normal_matrix();
    const Eigen::SelfAdjointEigenSolver<SmallMatrix> eigen{SmallMatrix(normal_matrix_)};
    if (eigen.info() != Eigen::Success) return false;
    // Eigenvalues ascend: the first NC eigenvectors span the (approximate) null space.
    for (int k = 0; k < NC; ++k) kernel_[k] = eigen.eigenvectors().col(k);
    build_distance_system();

    cost = std::numeric_limits<Scalar>::infinity();
    bool found = false;
    for (int N = 1; N <= 4; ++N) {
      Betas betas;
      if (!initial_betas(N, betas)) continue;
      if (options.gauss_newton) refine_betas(betas, options.gauss_newton_iterations);
      Matrix3 R;
      Vector3 t;
      if (!pose_from_betas(betas, R, t)) continue;
      const Scalar candidate_cost = epnp_reprojection_cost(points_, normalised_, n_, R, t);
      if (candidate_cost < cost) {
        cost = candidate_cost;
        best_R_ = R;
        best_t_ = t;
        found = true;
      }
    }
    if (!found) return false;
    cam_from_world = RigidTransform<Scalar>(best_R_, best_t_, Scalar(1e-3));
    return true;
  }

 private:
  // alpha_i0 = 1 - sum_j alpha_ij; alpha_ij = (X_i - c_0) . axis_j / scale_j (eq 2, with the
  // control points on the principal axes the 3x3 solve becomes three dot products).
  Eigen::Matrix<Scalar, NC, 1> alphas(int i) const {
    const Vector3 centred = Eigen::Map<const Vector3>(points_ + 3 * i) - control_world_[0];
    Eigen::Matrix<Scalar, NC, 1> a;
    Scalar sum = 0;
    for (int j = 1; j < NC; ++j) {
      a(j) = centred.dot(axes_[j - 1]) / scales_[j - 1];
      sum += a(j);
    }
    a(0) = 1 - sum;
    return a;
  }

  // M^T M = sum_i (alpha alpha^T) (x) Q_i, Q_i = [[1,0,-x],[0,1,-y],[-x,-y,x^2+y^2]] (eq 7).
  void accumulate_normal_matrix() {
    std::array<Scalar, kProducts> s1{}, sx{}, sy{}, sr{};
    for (int i = 0; i < n_; ++i) {
      const auto a = alphas(i);
      const Scalar x = normalised_[2 * i], y = normalised_[2 * i + 1], r = x * x + y * y;
      for (int l = 0; l < NC; ++l) {
        for (int k = 0; k <= l; ++k) {
          const Scalar w = a(k) * a(l);
          const int p = beta_product_index(k, l);
          s1[p] += w;
          sx[p] += w * x;
          sy[p] += w * y;
          sr[p] += w * r;
        }
      }
    }
    for (int l = 0; l < NC; ++l) {
      for (int k = 0; k <= l; ++k) {
        const int p = beta_product_index(k, l);
        Matrix3 block;
        block << s1[p], 0, -sx[p], 0, s1[p], -sy[p], -sx[p], -sy[p], sr[p];
        normal_matrix_.template block<3, 3>(3 * k, 3 * l) = block;
        normal_matrix_.template block<3, 3>(3 * l, 3 * k) = block.transpose();
      }
    }
  }

  // Row p of L: ||sum_k beta_k (v_k[a] - v_k[b])||^2 = rho_p, linear in the products (eq 13).
  void build_distance_system() {
    int p = 0;
    for (int a = 0; a < NC; ++a) {
      for (int b = a + 1; b < NC; ++b, ++p) {
        std::array<Vector3, NC> dv;
        for (int k = 0; k < NC; ++k) {
          dv[k] = kernel_[k].template segment<3>(3 * a) - kernel_[k].template segment<3>(3 * b);
        }
        for (int l = 0; l < NC; ++l) {
          for (int k = 0; k <= l; ++k) {
            dv_[p][k][l] = dv_[p][l][k] = dv[k].dot(dv[l]);
            L_(p, beta_product_index(k, l)) = (k == l ? 1 : 2) * dv[k].dot(dv[l]);
          }
        }
        rho_(p) = (control_world_[a] - control_world_[b]).squaredNorm();
      }
    }
  }

  // Linearised betas for N kernel vectors (paper §3.3; N = 4 uses the authors' approximation
  // of the products b11 b12 b13 b14 rather than relinearisation). Signs as in their code.
  bool initial_betas(int N, Betas& betas) const {
    betas.setZero();
    if (N > NC) return false;
    std::array<int, kProducts> columns{};
    int count = 0;
    if (N == 1) {
      columns[count++] = beta_product_index(0, 0);
    } else if (N == 2) {
      for (int c : {beta_product_index(0, 0), beta_product_index(0, 1), beta_product_index(1, 1)}) {
        columns[count++] = c;
      }
    } else if (N == 3) {
      if (kPairs < 5) return false;  // planar: 3 equations cannot fix 5 products; GN from N=2 covers it
      for (int c : {beta_product_index(0, 0), beta_product_index(0, 1), beta_product_index(1, 1),
                    beta_product_index(0, 2), beta_product_index(1, 2)}) {
        columns[count++] = c;
      }
    } else {
      for (int k = 0; k < NC; ++k) columns[count++] = beta_product_index(0, k);
    }
    // Least squares through the normal equations of the (at most 6 x 5) system: a fixed-size
    // LDLT instead of a pivoted QR; the betas are only a start for Gauss-Newton below.
    Eigen::Matrix<Scalar, kPairs, Eigen::Dynamic, 0, kPairs, kProducts> A(kPairs, count);
    for (int c = 0; c < count; ++c) A.col(c) = L_.col(columns[c]);
    const SmallMatrix AtA = A.transpose() * A;
    const SmallVector Atb = A.transpose() * rho_;
    const SmallVector b = AtA.ldlt().solve(Atb);
    if (!b.allFinite()) return false;
    if (N == 1) {
      betas(0) = std::sqrt(std::abs(b(0)));
    } else if (N == 2 || N == 3) {
      if (b(0) < 0) {
        betas(0) = std::sqrt(-b(0));
        betas(1) = b(2) < 0 ? std::sqrt(-b(2)) : 0;
      } else {
        betas(0) = std::sqrt(b(0));
        betas(1) = b(2) > 0 ? std::sqrt(b(2)) : 0;
      }
      if (b(1) < 0) betas(0) = -betas(0);
      if (N == 3) betas(2) = betas(0) != 0 ? b(3) / betas(0) : 0;
    } else {
      const Scalar sign = b(0) < 0 ? -1 : 1;
      betas(0) = std::sqrt(std::abs(b(0)));
      if (betas(0) == 0) return false;
      for (int k = 1; k < NC; ++k) betas(k) = sign * b(k) / betas(0);
    }
    return betas.allFinite() && betas.squaredNorm() > 0;
  }

  // Gauss-Newton on r_p(beta) = sum_{k,l} beta_k beta_l dv_k . dv_l - rho_p (paper §3.4).
  void refine_betas(Betas& betas, int iterations) const {
    for (int it = 0; it < iterations; ++it) {
      Eigen::Matrix<Scalar, kPairs, NC> J;
      Eigen::Matrix<Scalar, kPairs, 1> r;
      for (int p = 0; p < kPairs; ++p) {
        Scalar value = 0;
        for (int m = 0; m < NC; ++m) {
          Scalar row_dot = 0;
          for (int k = 0; k < NC; ++k) row_dot += dv_[p][m][k] * betas(k);
          J(p, m) = 2 * row_dot;
          value += betas(m) * row_dot;
        }
        r(p) = value - rho_(p);
      }
      // Normal equations (NC x NC, in the shared type): J is 6 x 4 and well conditioned near a solution.
      const SmallMatrix JtJ = J.transpose() * J;
      const SmallVector Jtr = -(J.transpose() * r);
      const Betas step = JtJ.ldlt().solve(Jtr);
      if (!step.allFinite()) return;
      betas += step;
      if (step.squaredNorm() <= Scalar(1e-20) * betas.squaredNorm()) return;  // converged
    }
  }

  bool pose_from_betas(const Betas& betas, Matrix3& R, Vector3& t) const {
    std::array<Vector3, NC> control_cam;
    for (int j = 0; j < NC; ++j) {
      control_cam[j].setZero();
      for (int k = 0; k < NC; ++k) control_cam[j] += betas(k) * kernel_[k].template segment<3>(3 * j);
    }
    // The null space fixes the control points up to sign: take the one in front of the camera
    // (the centroid's depth decides; it is the mean of the points' depths).
    if (control_cam[0].z() < 0) {
      for (auto& c : control_cam) c = -c;
    }
    // Procrustes on the control points equals the fit over all points (see epnp.hpp).
    std::array<Vector3, NC - 1> from, to;
    for (int j = 1; j < NC; ++j) {
      from[j - 1] = control_world_[j] - control_world_[0];
      to[j - 1] = control_cam[j] - control_cam[0];
    }
    if (!rotation_from_correspondences<Scalar, NC - 1>(from, to, R)) return false;
    t = control_cam[0] - R * control_world_[0];
    return R.allFinite() && t.allFinite();
  }

  const Scalar* points_;
  const Scalar* normalised_;
  int n_;
  std::array<Vector3, NC> control_world_;
  std::array<Vector3, NC - 1> axes_;
  std::array<Scalar, NC - 1> scales_;
  Eigen::Matrix<Scalar, kDim, kDim> normal_matrix_;
  std::array<Eigen::Matrix<Scalar, kDim, 1>, NC> kernel_;
  Eigen::Matrix<Scalar, kPairs, kProducts> L_;
  Eigen::Matrix<Scalar, kPairs, 1> rho_;
  std::array<std::array<std::array<Scalar, NC>, NC>, kPairs> dv_;
  Matrix3 best_R_;
  Vector3 best_t_;
};

template <typename Scalar>
bool epnp_normalised(const Scalar* points, const Scalar* normalised, int n, const EPnPOptions& options,
                     RigidTransform<Scalar>& cam_from_world, std::string* why) {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  auto fail = [why](const char* message) {
    if (why) *why = message;
    return false;
  };
  if (n < 4) return fail("EPnP needs at least 4 pairs");
  const PointSpread<Scalar> pca = point_spread(points, n, true);
  if (const char* degenerate = pca.degeneracy(Scalar(options.collinear_eigenvalue_ratio)))
    return fail(degenerate);
  const Vector3& spread = pca.eigenvalues;  // ascending
  const Vector3& centroid = pca.centroid;
  const Scalar largest = spread(2);
  const Scalar epsilon = std::numeric_limits<Scalar>::epsilon();
  Matrix3 axes;  // largest spread first
  Vector3 scales;
  for (int j = 0; j < 3; ++j) {
    axes.col(j) = pca.eigenvectors.col(2 - j);
    // The eigen-solver's sign is arbitrary and moves the control points: fix it (largest
    // component positive) so the answer does not depend on the solver's internals.
    Eigen::Index largest_component = 0;
    axes.col(j).cwiseAbs().maxCoeff(&largest_component);
    if (axes(largest_component, j) < 0) axes.col(j) = -axes.col(j);
    if ((options.control_point_signs >> j) & 1) axes.col(j) = -axes.col(j);
    scales(j) = std::sqrt(std::max(spread(2 - j), Scalar(0)) / Scalar(n));
  }
  const bool planar = spread(0) <= std::max(Scalar(options.planar_eigenvalue_ratio), 100 * epsilon) * largest;
  Scalar cost = 0;
  bool solved = false;
  if (planar) {
    EPnPKernel<Scalar, 3> kernel(points, normalised, n, centroid, axes, scales);
    solved = kernel.solve(options, cam_from_world, cost);
  } else {
    EPnPKernel<Scalar, 4> kernel(points, normalised, n, centroid, axes, scales);
    solved = kernel.solve(options, cam_from_world, cost);
  }
  // Four pairs leave a 4-dimensional null space that the N = 4 approximation does not always
  // recover (OpenCV's EPnP misses the exact pose on 2 of 3 noise-free random 4-point sets):
  // the P3P solutions of the four triples compete, scored on all four pairs.
  if (n == 4) {
    Scalar best = solved ? epnp_reprojection_cost(points, normalised, n, cam_from_world.rotation(),
                                                  cam_from_world.translation())
                         : std::numeric_limits<Scalar>::infinity();
    std::array<RigidTransform<Scalar>, 4> poses;
    for (int skip = 0; skip < 4; ++skip) {
      std::array<Vector3, 3> X, f;
      for (int i = 0, k = 0; i < 4; ++i) {
        if (i == skip) continue;
        X[k] = Eigen::Map<const Vector3>(points + 3 * i);
        f[k++] = Vector3(normalised[2 * i], normalised[2 * i + 1], 1);
      }
      const int count = p3p<Scalar>(X, f, poses);
      for (int s = 0; s < count; ++s) {
        const Scalar cost_s =
            epnp_reprojection_cost(points, normalised, n, poses[s].rotation(), poses[s].translation());
        if (cost_s < best) {
          best = cost_s;
          cam_from_world = poses[s];
          solved = true;
        }
      }
    }
  }
  if (!solved) return fail("EPnP found no finite solution");
  return true;
}

}  // namespace detail

template <typename Scalar>
PoseResult<Scalar> epnp(const PointsRef<Scalar>& points_world, const PixelsRef<Scalar>& pixels,
                        const Intrinsics<Scalar>& intrinsics, const EPnPOptions& options) {
  options.check();
  check_pnp_input<Scalar>(points_world, pixels, intrinsics, 4);
  const int n = int(points_world.rows());
  PnPPoints<Scalar> points = points_world;  // contiguous copy (Ref may have strides)
  PnPPixels<Scalar> normalised(n, 2);
  for (int i = 0; i < n; ++i) {
    normalised.row(i) = normalised_from_pixel(intrinsics, pixels(i, 0), pixels(i, 1)).transpose();
  }
  PoseResult<Scalar> result;
  result.iterations = 1;
  RigidTransform<Scalar> cam_from_world;
  if (!detail::epnp_normalised(points.data(), normalised.data(), n, options, cam_from_world,
                               &result.message)) {
    return result;
  }
  result.pose.cam_from_world = cam_from_world;
  score_pose<Scalar>(result, points_world, pixels, intrinsics, std::numeric_limits<Scalar>::infinity());
  // A pose that leaves points behind the camera cannot have produced these pixels.
  if (result.num_inliers < n) {
    result.message = "no pose puts every point in front of the camera (" +
                     std::to_string(n - result.num_inliers) + " behind)";
    return result;
  }
  result.success = true;
  return result;
}

}  // namespace rigsense::geometry
