#pragma once
// Test support: the 3-D face model projected into a pinhole camera with Gaussian pixel noise
// (the synthetic landmarks of the head-pose and camera-selection tests; truth known).
#include <random>

#include "rigsense/face/face_model_3d.hpp"
#include "rigsense/face/landmarks.hpp"
#include "rigsense/geometry/camera.hpp"

namespace rigsense::testing {

/// Pixels of every model point under x_cam = R_cam_from_head * x_head + t_cam_from_head_m.
inline face::Landmarks project_face_model(const face::FaceModel3D& model,
                                          const Eigen::Matrix3d& R_cam_from_head,
                                          const Eigen::Vector3d& t_cam_from_head_m,
                                          const geometry::Intrinsics<double>& K, double noise_px,
                                          std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, noise_px);
  face::Landmarks pixels(model.size(), 2);
  for (int i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d x = R_cam_from_head * model.points_in_head_m.row(i).transpose() + t_cam_from_head_m;
    pixels(i, 0) = K.fx * x.x() / x.z() + K.cx + noise(rng);
    pixels(i, 1) = K.fy * x.y() / x.z() + K.cy + noise(rng);
  }
  return pixels;
}

}  // namespace rigsense::testing
