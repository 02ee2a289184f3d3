#pragma once
// From 2-D blobs to objects on a table in 3-D (report 001 §3.3.1, last paragraph; F15
// getObjectTableDistance; the /kinectSource/Objects:o layout of §4):
//   - object position: the registered depth (foundation issue: depth on the colour grid) at the
//     blob centre, the median of the valid readings in a small window (holes and edges), then
//     X = z * ray(u, v) through the colour camera (report 001 eq 5-2);
//   - table plane n.X + d = 0 fitted to the table pixels: RANSAC on 3-point samples (seeded), then
//     least squares (smallest singular vector) on the inliers; n is turned towards the camera
//     (d > 0), so height(X) = n.X + d is the signed distance above the table in metres;
//   - slots: [o1.x, o1.y, o1.z, o1.state, o2.x, o2.y, o2.z, o2.state], o1 the object left of the
//     table centre in the image, o2 the one right of it (the nearest to the centre line on each
//     side when there are more);
//   - pick-up: a track whose height rises lift_threshold_m above the height it rested at, or that
//     vanishes while an edge blob (a hand) covers where it was.
#include <Eigen/Core>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/geometry/camera.hpp"
#include "rigsense/tracking/table_objects.hpp"

namespace rigsense::tracking {

using Points3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct PlaneFitOptions {
  int iterations = 200;
  double inlier_threshold_m = 0.01;
  std::uint64_t seed = 1;
  void check() const {
    require(iterations >= 1, "iterations", "must be >= 1, got ", iterations);
    require(inlier_threshold_m > 0, "inlier_threshold_m", "must be positive, got ", inlier_threshold_m);
  }
};

struct TablePlane {
  bool success = false;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, towards the camera
  double offset = 0;                                  ///< d in n.X + d = 0 (> 0: camera above)
  int n_inliers = 0;
  double rms_m = 0;  ///< of the inliers' distances

  /// Signed distance above the plane, metres (positive on the camera's side).
  double height_of(const Eigen::Vector3d& x_in_cam) const { return normal.dot(x_in_cam) + offset; }
};

namespace detail {
inline bool plane_through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                          Eigen::Vector3d& normal, double& offset) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double norm = n.norm();
  if (!(norm > 1e-12)) return false;
  normal = n / norm;
  offset = -normal.dot(a);
  return true;
}
}  // namespace detail

/// Robust plane through `points` (rows; NaN rows are skipped). success=false with < 3 points.
inline TablePlane fit_table_plane(const Eigen::Ref<const Points3>& points,
                                  const PlaneFitOptions& options = {}) {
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
    if (!detail::plane_through(p[pick(rng)], p[pick(rng)], p[pick(rng)], n, d)) continue;
    int count = 0;
    for (const auto& x : p) count += std::abs(n.dot(x) + d) < options.inlier_threshold_m;
    if (count > best_count) {
      best_count = count;
      best_normal = n;
      best_offset = d;
    }
  }
  if (best_count < 3) return plane;
  // least-squares refinement on the inliers: the normal is the smallest singular vector
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> inliers;
  for (const auto& x : p) {
    if (std::abs(best_normal.dot(x) + best_offset) < options.inlier_threshold_m) inliers.push_back(x);
  }
  for (const auto& x : inliers) centroid += x;
  centroid /= double(inliers.size());
  Eigen::Matrix<double, Eigen::Dynamic, 3> centred(inliers.size(), 3);
  for (size_t i = 0; i < inliers.size(); ++i) centred.row(i) = (inliers[i] - centroid).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, 3>> svd(centred, Eigen::ComputeThinV);
  plane.normal = svd.matrixV().col(2);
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

/// Registered depth (CV_32FC1 metres on the colour grid, NaN/0 holes) at pixel (u, v): the median
/// of the valid readings in the (2 r + 1)^2 window; NaN when none.
inline double depth_at(const cv::Mat& registered_depth, const Eigen::Vector2d& pixel, int radius = 2) {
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

/// Pixels (N x 2) -> points in the colour camera frame (N x 3, NaN rows without depth).
inline Points3 points_from_pixels(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>& pixels,
    const cv::Mat& registered_depth, const geometry::PinholeCamera<double>& colour_camera, int radius = 2) {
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

/// The table's pixels (mask, every `stride`-th row and column) in 3-D, for fit_table_plane.
inline Points3 table_points(const cv::Mat& registered_depth, const cv::Mat& table_mask,
                            const geometry::PinholeCamera<double>& colour_camera, int stride = 4) {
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

struct TableObject {
  std::int64_t id = 0;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  Eigen::Vector3d position_in_cam = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double height_m = std::numeric_limits<double>::quiet_NaN();  ///< above the table plane
  int frames_missed = 0;  ///< > 0 while the track coasts without a detection
  bool occluded = false;  ///< a hand (edge blob) covers its centre
};

/// The /kinectSource/Objects:o vector: [o1.x, o1.y, o1.z, o1.state, o2.x, o2.y, o2.z, o2.state],
/// o1 left of `table_centre_u` in the image, o2 right of it; state 1 = an object is there.
inline std::array<double, 8> object_slots(const std::vector<TableObject>& objects, double table_centre_u) {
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

struct PickupOptions {
  double lift_threshold_m = 0.04;  ///< rise above the resting height that counts as lifted
  int rest_frames = 5;             ///< frames on the table that set the resting height (median)
  int hand_margin_px = 3;          ///< the hand mask grown by this covers an object
  void check() const {
    require(lift_threshold_m > 0, "lift_threshold_m", "must be positive, got ", lift_threshold_m);
    require(rest_frames >= 1, "rest_frames", "must be >= 1, got ", rest_frames);
    require(hand_margin_px >= 0, "hand_margin_px", "must be >= 0, got ", hand_margin_px);
  }
};

enum class PickupReason { lifted, vanished_under_hand };

struct PickupEvent {
  std::int64_t id = 0;
  long frame = 0;
  PickupReason reason = PickupReason::lifted;
};

/// Watches tracked objects frame by frame and reports each pick-up once per track.
class PickupDetector {
 public:
  explicit PickupDetector(const PickupOptions& options = {}) : options_(options) { options_.check(); }

  /// `objects`: this frame's tracks (heights may be NaN without depth), `occluded` set where a
  /// hand covers them. "lifted": an uncovered, detected track rises lift_threshold_m above its
  /// resting height; "vanished_under_hand": a track that a hand covered is deleted without having
  /// been detected uncovered since (a hand passing over an object clears the mark when it leaves).
  std::vector<PickupEvent> update(const std::vector<TableObject>& objects) {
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

 private:
  struct State {
    std::vector<double> rest_heights;
    bool picked = false;
    bool hand_covered = false;  ///< lost its detection under a hand and not seen since
  };
  static double rest_height(State& s) {
    std::vector<double> h = s.rest_heights;
    std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
    return h[h.size() / 2];
  }
  PickupOptions options_;
  std::map<std::int64_t, State> states_;
  long frame_ = 0;
};

}  // namespace rigsense::tracking
