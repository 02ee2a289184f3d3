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
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <opencv2/core.hpp>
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

/// Robust plane through `points` (rows; NaN rows are skipped). success=false with < 3 points.
TablePlane fit_table_plane(const Eigen::Ref<const Points3>& points, const PlaneFitOptions& options = {});

/// Registered depth (CV_32FC1 metres on the colour grid, NaN/0 holes) at pixel (u, v): the median
/// of the valid readings in the (2 r + 1)^2 window; NaN when none.
double depth_at(const cv::Mat& registered_depth, const Eigen::Vector2d& pixel, int radius = 2);

/// Pixels (N x 2) -> points in the colour camera frame (N x 3, NaN rows without depth).
Points3 points_from_pixels(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>& pixels,
    const cv::Mat& registered_depth, const geometry::PinholeCamera<double>& colour_camera, int radius = 2);

/// The table's pixels (mask, every `stride`-th row and column) in 3-D, for fit_table_plane.
Points3 table_points(const cv::Mat& registered_depth, const cv::Mat& table_mask,
                     const geometry::PinholeCamera<double>& colour_camera, int stride = 4);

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
std::array<double, 8> object_slots(const std::vector<TableObject>& objects, double table_centre_u);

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
  std::vector<PickupEvent> update(const std::vector<TableObject>& objects);

 private:
  struct State {
    std::vector<double> rest_heights;
    bool picked = false;
    bool hand_covered = false;  ///< lost its detection under a hand and not seen since
  };
  static double rest_height(const State& s);
  PickupOptions options_;
  std::map<std::int64_t, State> states_;
  long frame_ = 0;
};

}  // namespace rigsense::tracking
