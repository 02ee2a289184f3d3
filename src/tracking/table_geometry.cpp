// Objects on the table in 3-D: depth at a pixel, the table plane, the slots and pick-ups
// (include/rigsense/tracking/table_geometry.hpp has the method and its source, report 001 §3.3.1).
#include "rigsense/tracking/table_geometry.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace rigsense::tracking {

namespace {
bool plane_through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   Eigen::Vector3d& normal, double& offset) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double norm = n.norm();
  if (!(norm > 1e-12)) return false;
  normal = n / norm;
  offset = -normal.dot(a);
  return true;
}
}  // namespace

TablePlane fit_table_plane(const Eigen::Ref<const Points3>& points, const PlaneFitOptions& options) {
  options.check();
  std::vector<Eigen::Vector3d> p;
  p.reserve(points.rows());
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    if (points.row(i).allFinite()) p.push_back(points.row(i).transpose());
  }
  TablePlane plane;
  if (p.size() < 3) return plane;
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, p.size() - 1);
  int best_count = -1;
  Eigen::Vector3d best_normal;
  double best_offset = 0;
  for (int it = 0; it < options.iterations; ++it) {
    Eigen::Vector3d n;
    double d;
    if (!plane_through(p[pick(rng)], p[pick(rng)], p[pick(rng)], n, d)) continue;
    int count = 0;
    for (const auto& x : p) count += std::abs(n.dot(x) + d) < options.inlier_threshold_m;
    if (count > best_count) {
      best_count = count;
      best_normal = n;
      best_offset = d;
    }
  }
  if (best_count < 3) return plane;
  // least-squares refinement on the inliers: the normal is the smallest singular vector of the
  // centred points, the eigenvector of their 3 x 3 scatter matrix with the smallest eigenvalue
  // (the same vector; the eigen-solve of a fixed 3 x 3 compiles in a fraction of a JacobiSVD of
  // an N x 3 matrix, and squaring the condition costs nothing at these scales: table points
  // spread over decimetres, residuals of millimetres)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> inliers;
  for (const auto& x : p) {
    if (std::abs(best_normal.dot(x) + best_offset) < options.inlier_threshold_m) inliers.push_back(x);
  }
  for (const auto& x : inliers) centroid += x;
  centroid /= double(inliers.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& x : inliers) scatter.noalias() += (x - centroid) * (x - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);  // eigenvalues ascending
  plane.normal = eigen.eigenvectors().col(0).normalized();
  plane.offset = -plane.normal.dot(centroid);
  if (plane.offset < 0) {  // towards the camera (the origin of the camera frame)
    plane.normal = -plane.normal;
    plane.offset = -plane.offset;
  }
  double sum2 = 0;
  for (const auto& x : inliers) sum2 += std::pow(plane.height_of(x), 2);
  plane.n_inliers = int(inliers.size());
  plane.rms_m = std::sqrt(sum2 / inliers.size());
  plane.success = true;
  return plane;
}

double depth_at(const cv::Mat& registered_depth, const Eigen::Vector2d& pixel, int radius) {
  require(registered_depth.type() == CV_32FC1, "registered_depth", "must be CV_32FC1 metres, got type ",
          registered_depth.type());
  const int u0 = int(std::lround(pixel.x())), v0 = int(std::lround(pixel.y()));
  std::vector<float> values;
  for (int v = std::max(0, v0 - radius); v <= std::min(registered_depth.rows - 1, v0 + radius); ++v) {
    const float* row = registered_depth.ptr<float>(v);
    for (int u = std::max(0, u0 - radius); u <= std::min(registered_depth.cols - 1, u0 + radius); ++u) {
      if (std::isfinite(row[u]) && row[u] > 0) values.push_back(row[u]);
    }
  }
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

Points3 points_from_pixels(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>& pixels,
    const cv::Mat& registered_depth, const geometry::PinholeCamera<double>& colour_camera, int radius) {
  Points3 out(pixels.rows(), 3);
  for (Eigen::Index i = 0; i < pixels.rows(); ++i) {
    const double z = pixels.row(i).allFinite() ? depth_at(registered_depth, pixels.row(i).transpose(), radius)
                                               : std::numeric_limits<double>::quiet_NaN();
    out.row(i) = std::isfinite(z)
                     ? Eigen::RowVector3d(colour_camera.unproject(pixels.row(i).transpose(), z).transpose())
                     : Eigen::RowVector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

Points3 table_points(const cv::Mat& registered_depth, const cv::Mat& table_mask,
                     const geometry::PinholeCamera<double>& colour_camera, int stride) {
  require(registered_depth.type() == CV_32FC1, "registered_depth", "must be CV_32FC1 metres");
  require(table_mask.type() == CV_8UC1 && table_mask.size() == registered_depth.size(), "table_mask",
          "must be CV_8UC1 of the depth image's size");
  require(stride >= 1, "stride", "must be >= 1, got ", stride);
  std::vector<Eigen::Vector3d> points;
  for (int v = 0; v < registered_depth.rows; v += stride) {
    const float* z = registered_depth.ptr<float>(v);
    const uchar* m = table_mask.ptr<uchar>(v);
    for (int u = 0; u < registered_depth.cols; u += stride) {
      if (m[u] && std::isfinite(z[u]) && z[u] > 0)
        points.push_back(colour_camera.unproject({double(u), double(v)}, z[u]));
    }
  }
  Points3 out(points.size(), 3);
  for (size_t i = 0; i < points.size(); ++i) out.row(i) = points[i].transpose();
  return out;
}

std::array<double, 8> object_slots(const std::vector<TableObject>& objects, double table_centre_u) {
  std::array<double, 8> slots{};
  double best_left = std::numeric_limits<double>::infinity(), best_right = best_left;
  for (const TableObject& o : objects) {
    if (!o.position_in_cam.allFinite()) continue;
    const bool left = o.centre_px.x() < table_centre_u;
    const double gap = std::abs(o.centre_px.x() - table_centre_u);
    double& best = left ? best_left : best_right;
    if (gap >= best) continue;
    best = gap;
    const int base = left ? 0 : 4;
    slots[base] = o.position_in_cam.x();
    slots[base + 1] = o.position_in_cam.y();
    slots[base + 2] = o.position_in_cam.z();
    slots[base + 3] = 1;
  }
  return slots;
}

std::vector<PickupEvent> PickupDetector::update(const std::vector<TableObject>& objects) {
  std::vector<PickupEvent> events;
  std::map<std::int64_t, char> present;
  for (const TableObject& o : objects) {
    present[o.id] = 1;
    State& s = states_[o.id];
    if (o.occluded) {
      s.hand_covered = true;
      continue;
    }
    if (o.frames_missed > 0) continue;
    s.hand_covered = false;
    if (s.picked || !std::isfinite(o.height_m)) continue;
    if (int(s.rest_heights.size()) < options_.rest_frames) {
      s.rest_heights.push_back(o.height_m);
      continue;
    }
    if (o.height_m > rest_height(s) + options_.lift_threshold_m) {
      s.picked = true;
      events.push_back({o.id, frame_, PickupReason::lifted});
    }
  }
  for (auto it = states_.begin(); it != states_.end();) {
    if (present.count(it->first)) {
      ++it;
      continue;
    }
    if (!it->second.picked && it->second.hand_covered) {
      events.push_back({it->first, frame_, PickupReason::vanished_under_hand});
    }
    it = states_.erase(it);
  }
  ++frame_;
  return events;
}

double PickupDetector::rest_height(const State& s) {
  std::vector<double> h = s.rest_heights;
  std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
  return h[h.size() / 2];
}

}  // namespace rigsense::tracking
