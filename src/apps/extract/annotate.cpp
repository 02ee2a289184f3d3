// rigsense-extract --annotate (annotate.hpp).
#include "annotate.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

namespace rigsense::extract {
namespace {

std::optional<cv::Point> project(const geometry::Intrinsics<double>& k, const Eigen::Vector3d& p) {
  if (!(p.z() > 1e-6) || !p.allFinite()) return std::nullopt;
  const double u = k.fx * p.x() / p.z() + k.skew * p.y() / p.z() + k.cx;
  const double v = k.fy * p.y() / p.z() + k.cy;
  if (!std::isfinite(u) || !std::isfinite(v) || std::abs(u) > 1e6 || std::abs(v) > 1e6) return std::nullopt;
  return cv::Point(int(std::lround(u)), int(std::lround(v)));
}

}  // namespace

cv::Mat annotate(const cv::Mat& image, const std::vector<face::ExtractedFace>& faces,
                 const geometry::Intrinsics<double>& intrinsics) {
  cv::Mat out;
  if (image.empty()) return out;
  if (image.channels() == 1) {
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
  } else {
    out = image.clone();
  }
  const int thickness = std::max(1, out.cols / 640);
  for (const auto& f : faces) {
    if (f.face_id < 0) continue;
    const cv::Scalar box_colour = f.success ? cv::Scalar(255, 200, 0) : cv::Scalar(0, 0, 255);
    cv::rectangle(out, f.box, box_colour, thickness);
    char label[64];
    std::snprintf(label, sizeof label, "id %d  %.2f  %s", f.face_id, f.confidence, f.stage.c_str());
    cv::putText(out, label, cv::Point(f.box.x, std::max(12, f.box.y - 4)), cv::FONT_HERSHEY_SIMPLEX,
                0.4 * thickness, box_colour, thickness);
    if (!f.success) continue;
    for (int i = 0; i < f.landmarks.rows(); ++i) {
      cv::circle(out, cv::Point(int(std::lround(f.landmarks(i, 0))), int(std::lround(f.landmarks(i, 1)))),
                 thickness + 1, cv::Scalar(0, 255, 0), cv::FILLED);
    }
    if (f.head_pose.success) {
      // Head-pose axes at the model's origin, 5 cm long: x red, y green, z blue (the model's frame).
      const Eigen::Vector3d origin = f.head_pose.pose.t();
      const auto o = project(intrinsics, origin);
      const cv::Scalar colours[3] = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0}};
      for (int a = 0; a < 3; ++a) {
        const auto end = project(intrinsics, origin + 0.05 * f.head_pose.pose.R().col(a));
        if (o && end) cv::line(out, *o, *end, colours[a], thickness + 1, cv::LINE_AA);
      }
    }
    for (const auto& eye : f.eyes) {
      if (!eye.success) continue;
      const cv::Point c(int(std::lround(eye.centre_px.x)), int(std::lround(eye.centre_px.y)));
      cv::circle(out, c, std::max(2, int(std::lround(eye.radius_px))), cv::Scalar(0, 0, 255), thickness,
                 cv::LINE_AA);
      cv::drawMarker(out, c, cv::Scalar(0, 0, 255), cv::MARKER_CROSS, 6 * thickness, thickness);
      if (f.gaze_success) {
        // The gaze ray's image-plane part: 0.6 box widths for a gaze along the image plane, a dot
        // for one straight into the camera (a projected 3-D ray diverges near the camera).
        const double length = 0.6 * f.box.width;
        const cv::Point end(int(std::lround(eye.centre_px.x + length * f.gaze_in_cam.x())),
                            int(std::lround(eye.centre_px.y + length * f.gaze_in_cam.y())));
        cv::arrowedLine(out, c, end, cv::Scalar(0, 255, 255), thickness + 1, cv::LINE_AA, 0, 0.15);
      }
    }
  }
  return out;
}

}  // namespace rigsense::extract
