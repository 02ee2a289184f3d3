#pragma once
// OpenCV as the independent peer of the pose tests and bench/bench_geometry_pnp.cpp.
#include <Eigen/Core>
// OpenCV's Eigen bridge needs Eigen first.
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <vector>

#include "rigsense/geometry/pnp_synthetic.hpp"

namespace rigsense::testing {

struct OpenCVPnPInput {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  cv::Mat K;

  explicit OpenCVPnPInput(const geometry::SyntheticPnP& problem) {
    for (Eigen::Index i = 0; i < problem.points_world.rows(); ++i) {
      object.emplace_back(problem.points_world(i, 0), problem.points_world(i, 1), problem.points_world(i, 2));
      image.emplace_back(problem.pixels(i, 0), problem.pixels(i, 1));
    }
    cv::eigen2cv(problem.intrinsics.matrix(), K);
  }
};

inline geometry::RigidTransformd transform_from_rvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d R_eigen;
  Eigen::Vector3d t_eigen;
  cv::cv2eigen(R, R_eigen);
  cv::cv2eigen(tvec, t_eigen);
  if (!R_eigen.allFinite() || !t_eigen.allFinite()) return {};
  return geometry::RigidTransformd(R_eigen, t_eigen, 1e-5);
}

/// cv::solvePnP with `flags` (SOLVEPNP_EPNP, _ITERATIVE, _SQPNP); identity when it fails.
inline geometry::RigidTransformd opencv_solve_pnp(const OpenCVPnPInput& in, int flags) {
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(in.object, in.image, in.K, cv::noArray(), rvec, tvec, false, flags)) return {};
  return transform_from_rvec(rvec, tvec);
}

/// cv::solvePnPRansac with USAC_DEFAULT; nullopt-like identity and success flag.
inline bool opencv_solve_pnp_usac(const OpenCVPnPInput& in, double threshold_px,
                                  geometry::RigidTransformd& pose, std::vector<int>* inliers = nullptr) {
  cv::Mat rvec, tvec;
  std::vector<int> local;
  const bool ok =
      cv::solvePnPRansac(in.object, in.image, in.K, cv::noArray(), rvec, tvec, false, 1000,
                         float(threshold_px), 0.999, inliers ? *inliers : local, cv::USAC_DEFAULT);
  if (!ok) return false;
  pose = transform_from_rvec(rvec, tvec);
  return true;
}

}  // namespace rigsense::testing
