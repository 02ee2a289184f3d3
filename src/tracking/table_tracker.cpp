// The table pipeline of report 001 §3.3 (include/rigsense/tracking/table_tracker.hpp).
#include "rigsense/tracking/table_tracker.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace rigsense::tracking {

TableFrame TableObjectTracker::process(const cv::Mat& bgr, const cv::Mat& registered_depth,
                                       const std::optional<geometry::PinholeCamera<double>>& colour_camera) {
  TableFrame frame;
  const bool with_depth = !registered_depth.empty() && colour_camera.has_value();
  if (with_depth) {
    require(registered_depth.size() == bgr.size(), "registered_depth", "must be on the colour grid (",
            bgr.cols, "x", bgr.rows, "), got ", registered_depth.cols, "x", registered_depth.rows);
  }
  frame.detections = detector_.detect(bgr);
  if (!frame.detections.success) return frame;
  frame.success = true;
  const auto& blobs = frame.detections.objects;
  CvGmPhdFilter::Measurements z(blobs.size(), 2);
  for (size_t i = 0; i < blobs.size(); ++i) z.row(i) = blobs[i].centre_px.transpose();
  // p_D(x) = 0 under a hand: an occluded toy keeps its weight (and its id) instead of decaying
  cv::Mat hand_mask = frame.detections.edge_mask;
  if (options_.pickup.hand_margin_px > 0 && !hand_mask.empty()) {
    const int k = 2 * options_.pickup.hand_margin_px + 1;
    cv::dilate(hand_mask, hand_mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
  }
  const auto covered = [&hand_mask](const Eigen::Vector2d& uv) {
    const int u = int(std::lround(uv.x())), v = int(std::lround(uv.y()));
    return !hand_mask.empty() && u >= 0 && v >= 0 && u < hand_mask.cols && v < hand_mask.rows &&
           hand_mask.at<uchar>(v, u) != 0;
  };
  const double p_detection = options_.filter.p_detection;
  filter_.set_detection_probability(
      [&covered, p_detection](const Eigen::Vector4d& x) { return covered(x.head<2>()) ? 0.0 : p_detection; });
  filter_.step(z);
  filter_.set_detection_probability({});

  if (with_depth && !plane_.success) {
    plane_ = fit_table_plane(
        table_points(registered_depth, detector_.table().mask, *colour_camera, options_.plane_stride_px),
        options_.plane);
  }
  frame.plane = plane_;
  for (const auto& e : filter_.estimates()) {
    TableObject o;
    o.id = std::int64_t(e.id);
    o.centre_px = e.state.head<2>();
    o.frames_missed = e.frames_missed;
    o.occluded = covered(o.centre_px);
    if (with_depth) {
      const Eigen::Matrix<double, 1, 2, Eigen::RowMajor> pixel = o.centre_px.transpose();
      o.position_in_cam =
          points_from_pixels(pixel, registered_depth, *colour_camera, options_.depth_window_px)
              .row(0)
              .transpose();
      if (plane_.success && o.position_in_cam.allFinite()) o.height_m = plane_.height_of(o.position_in_cam);
    }
    frame.objects.push_back(o);
  }
  const cv::Rect& table_box = detector_.table().bbox;
  frame.slots = object_slots(frame.objects, table_box.x + table_box.width / 2.0);
  frame.events = pickups_.update(frame.objects);
  return frame;
}

void TableObjectTracker::refresh_table() {
  detector_.refresh_table();
  plane_ = TablePlane{};
}

}  // namespace rigsense::tracking
