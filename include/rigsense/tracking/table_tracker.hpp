#pragma once
// The table pipeline of report 001 §3.3: detect the objects on the table (table_objects.hpp),
// track their image centres with the labelled GM-PHD filter (births driven by the measurements,
// since toys appear wherever the therapist puts them), and with a registered depth image lift
// them to 3-D, measure their height above the fitted table plane, fill the left/right slots and
// report pick-ups (table_geometry.hpp). Units: pixels and frames for the filter, metres in 3-D.
#include <array>
#include <optional>
#include <vector>

#include "rigsense/tracking/cv_gm_phd.hpp"
#include "rigsense/tracking/table_geometry.hpp"
#include "rigsense/tracking/table_objects.hpp"

namespace rigsense::tracking {

struct TableTrackerOptions {
  TableDetectionOptions detection;
  GmPhdOptions filter = default_filter();
  PickupOptions pickup;
  PlaneFitOptions plane;
  int depth_window_px = 2;  ///< radius of the median window for an object's depth
  int plane_stride_px = 4;  ///< table pixels sampled for the plane fit

  /// Toys at rest in a 30 fps image: dt = 1 frame, small accelerations (px/frame^2), detections
  /// every frame, births at unexplained blobs, tracks confirmed after 2 frames and kept 1 frame
  /// through a missed detection. Under a hand p_D is 0 (TableObjectTracker::process), so a toy a
  /// hand passes over keeps its weight and its id however long the hand stays.
  static GmPhdOptions default_filter() {
    GmPhdOptions o;
    o.dt = 1.0;
    o.sigma_v = 1.0;
    o.sigma_z = 2.0;
    o.p_survival = 0.99;
    o.p_detection = 0.9;
    o.clutter_intensity = 1e-6;
    o.merge_threshold = 4.0;
    o.extract_threshold = 0.5;
    o.labelled = true;
    o.tracks.confirm_frames = 2;
    o.tracks.split_confirm_frames = 3;
    o.tracks.max_coast_frames = 1;
    o.measurement_birth = true;
    o.birth_weight = 0.2;
    o.birth_sigma_position = 3.0;
    o.birth_sigma_velocity = 2.0;
    return o;
  }
  void check() const {
    detection.check();
    filter.check();
    pickup.check();
    plane.check();
    require(depth_window_px >= 0, "depth_window_px", "must be >= 0, got ", depth_window_px);
    require(plane_stride_px >= 1, "plane_stride_px", "must be >= 1, got ", plane_stride_px);
  }
};

struct TableFrame {
  bool success = false;              ///< false: no table in view (nothing else is filled)
  TableObjects detections;           ///< this frame's blobs
  std::vector<TableObject> objects;  ///< confirmed tracks (3-D fields NaN without depth)
  std::array<double, 8> slots{};     ///< /kinectSource/Objects:o
  std::vector<PickupEvent> events;   ///< pick-ups seen this frame
  TablePlane plane;                  ///< the fitted table plane (success=false without depth)
};

class TableObjectTracker {
 public:
  explicit TableObjectTracker(const TableTrackerOptions& options = {})
      : options_((options.check(), options)),
        detector_(options.detection),
        filter_(make_filter(options.filter)),
        pickups_(options.pickup) {}

  /// One colour frame; `registered_depth` (CV_32FC1 metres on the colour grid) and the colour
  /// camera are optional (both or neither) and give the 3-D fields, the slots and lift events.
  TableFrame process(const cv::Mat& bgr, const cv::Mat& registered_depth = cv::Mat(),
                     const std::optional<geometry::PinholeCamera<double>>& colour_camera = std::nullopt);

  /// Finds the table again on the next frame (and refits the plane).
  void refresh_table();
  const TableRegion& table() const { return detector_.table(); }

 private:
  TableTrackerOptions options_;
  TableObjectDetector detector_;
  CvGmPhdFilter filter_;
  PickupDetector pickups_;
  TablePlane plane_;
};

}  // namespace rigsense::tracking
