#pragma once
// The ring kernels of the improved IDO (report 001 eq 3-3): the pixels of a circle of radius r
// (|distance - r| <= thickness / 2) inside two opposing cones centred on the horizontal (the
// upper and lower arcs, which the eyelids cover, are left out), all of equal weight, normalised
// so the weights sum to 1. The centre weight of K_r is added by the caller, so one ring per
// radius serves both K_r (with centre) and K'_r (without).
#include <opencv2/core.hpp>

#include <cmath>
#include <vector>

namespace rigsense::face::detail {

struct RingPoint {
  int dx = 0, dy = 0;
};

struct RingKernel {
  int radius_px = 0;
  std::vector<RingPoint> points;  ///< every point has weight 1 / points.size()
  float weight() const { return points.empty() ? 0.f : 1.f / float(points.size()); }
};

/// Ring of `radius_px` (kernel size 2 r + 1, a little more when thickness > 1). Symmetric under
/// (dx, dy) -> (-dx, -dy), so convolution and correlation with it are the same.
inline RingKernel make_ring_kernel(int radius_px, double thickness_px, double arc_half_angle_rad) {
  RingKernel kernel;
  kernel.radius_px = radius_px;
  const int extent = radius_px + int(std::ceil(0.5 * thickness_px));
  const double max_vertical_share = std::sin(arc_half_angle_rad);
  for (int dy = -extent; dy <= extent; ++dy) {
    for (int dx = -extent; dx <= extent; ++dx) {
      const double distance = std::hypot(double(dx), double(dy));
      if (distance == 0 || std::abs(distance - radius_px) > 0.5 * thickness_px) continue;
      // |sin(angle from the horizontal)| within the cone; a small slack keeps the pixel exactly
      // on a 45 deg diagonal when the half angle is 45 deg.
      if (std::abs(dy) / distance > max_vertical_share + 1e-9) continue;
      kernel.points.push_back({dx, dy});
    }
  }
  return kernel;
}

/// The kernel as a dense (2 extent + 1)^2 CV_32F image, centre at (extent, extent): what the FFT
/// path transforms and what tests compare with cv::filter2D.
inline cv::Mat dense_ring_kernel(const RingKernel& kernel, int extent, float centre_weight = 0.f) {
  cv::Mat dense = cv::Mat::zeros(2 * extent + 1, 2 * extent + 1, CV_32F);
  for (const RingPoint& p : kernel.points) dense.at<float>(extent + p.dy, extent + p.dx) += kernel.weight();
  dense.at<float>(extent, extent) += centre_weight;
  return dense;
}

}  // namespace rigsense::face::detail
