#pragma once
// The standard synthetic PnP protocol (Lepetit et al. 2009 §5.1; SQPnP, PoseLib use it too),
// shared by the tests, the benchmark and scripts/eval-pose so they measure the same thing:
//   camera f = 800 px, 640 x 480, principal point (320, 240), no distortion;
//   points uniform in [-2, 2] x [-2, 2] x [4, 8] m in the camera frame;
//   cam_from_world = (R, t) with R uniform over SO(3) and t the points' centroid (so the world
//   frame sits at the centroid); pixels = projection + N(0, sigma^2) per coordinate;
//   a fraction of pairs made outliers by replacing their pixel with one uniform in the image.
// The planar variant puts the world points on z = 0 in [-2, 2]^2 and tilts that plane by up to
// 40 degrees about the camera's x and y axes at 6 m.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "rigsense/geometry/pose.hpp"

namespace rigsense::geometry {

struct SyntheticPnPOptions {
  int num_points = 20;
  double noise_sigma_px = 0.0;
  double outlier_fraction = 0.0;  ///< in [0, 1): round(fraction * n) pairs get random pixels
  bool planar = false;
  double focal_px = 800.0;
  int width = 640, height = 480;

  void check() const {
    require(num_points >= 1, "num_points", "must be positive, got ", num_points);
    require(noise_sigma_px >= 0 && std::isfinite(noise_sigma_px), "noise_sigma_px", "must be >= 0, got ",
            noise_sigma_px);
    require(outlier_fraction >= 0 && outlier_fraction < 1, "outlier_fraction", "must be in [0, 1), got ",
            outlier_fraction);
    require(focal_px > 0 && width > 0 && height > 0, "focal_px", "camera must be positive");
  }
};

struct SyntheticPnP {
  PnPPoints<double> points_world;
  PnPPixels<double> pixels;
  Intrinsics<double> intrinsics;
  RigidTransform<double> cam_from_world;  ///< the truth
  PnPMask is_outlier;
};

inline SyntheticPnP make_synthetic_pnp(const SyntheticPnPOptions& options, uint64_t seed) {
  options.check();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int n = options.num_points;
  SyntheticPnP out;
  out.intrinsics = {options.focal_px, options.focal_px, options.width / 2.0, options.height / 2.0, 0.0,
                    options.width,    options.height};
  PnPPoints<double> in_cam(n, 3);
  if (options.planar) {
    out.points_world.resize(n, 3);
    for (int i = 0; i < n; ++i) out.points_world.row(i) << 4 * unit(rng) - 2, 4 * unit(rng) - 2, 0.0;
    const double a = (80 * unit(rng) - 40) * M_PI / 180, b = (80 * unit(rng) - 40) * M_PI / 180;
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()))
            .toRotationMatrix();
    out.cam_from_world = RigidTransform<double>(R, Eigen::Vector3d(0, 0, 6));
    in_cam = out.cam_from_world.apply(out.points_world);
  } else {
    for (int i = 0; i < n; ++i) in_cam.row(i) << 4 * unit(rng) - 2, 4 * unit(rng) - 2, 4 * unit(rng) + 4;
    const Eigen::Vector3d centroid = in_cam.colwise().mean().transpose();
    Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));  // uniform on SO(3)
    q.normalize();
    out.cam_from_world = RigidTransform<double>(q.toRotationMatrix(), centroid);
    out.points_world = out.cam_from_world.inverse().apply(in_cam);
  }
  out.pixels.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = in_cam.row(i).transpose();
    out.pixels(i, 0) =
        options.focal_px * p.x() / p.z() + out.intrinsics.cx + options.noise_sigma_px * gauss(rng);
    out.pixels(i, 1) =
        options.focal_px * p.y() / p.z() + out.intrinsics.cy + options.noise_sigma_px * gauss(rng);
  }
  out.is_outlier = PnPMask::Constant(n, false);
  const int num_outliers = int(std::lround(options.outlier_fraction * n));
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  for (int k = 0; k < num_outliers; ++k) {
    const int i = order[k];
    out.is_outlier(i) = true;
    out.pixels(i, 0) = unit(rng) * options.width;
    out.pixels(i, 1) = unit(rng) * options.height;
  }
  return out;
}

/// Rotation error in degrees, the angle of R_true^T R_estimate.
inline double rotation_error_deg(const RigidTransform<double>& estimate,
                                 const RigidTransform<double>& truth) {
  return truth.rotation_angle_to(estimate) * 180.0 / M_PI;
}

/// Relative translation error in percent, 100 |t_est - t_true| / |t_true|.
inline double translation_error_percent(const RigidTransform<double>& estimate,
                                        const RigidTransform<double>& truth) {
  return 100.0 * (estimate.translation() - truth.translation()).norm() / truth.translation().norm();
}

}  // namespace rigsense::geometry
