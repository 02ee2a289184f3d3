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

// BlazePose's 33 keypoints (body::pose_keypoint_names()), MediaPipe's POSE_CONNECTIONS.
constexpr int kBones[][2] = {{0, 1},   {1, 2},   {2, 3},   {3, 7},   {0, 4},   {4, 5},   {5, 6},
                             {6, 8},   {9, 10},  {11, 12}, {11, 13}, {13, 15}, {15, 17}, {15, 19},
                             {15, 21}, {17, 19}, {12, 14}, {14, 16}, {16, 18}, {16, 20}, {16, 22},
                             {18, 20}, {11, 23}, {12, 24}, {23, 24}, {23, 25}, {24, 26}, {25, 27},
                             {26, 28}, {27, 29}, {28, 30}, {29, 31}, {30, 32}, {27, 31}, {28, 32}};
constexpr double kMinJointConfidence = 0.5;

void draw_skeleton(cv::Mat& out, const BodyRow& row, int thickness) {
  const body::Keypoints2d& k = row.person.keypoints;
  const auto visible = [&](int j) {
    return j < k.rows() && k(j, 2) >= kMinJointConfidence && std::isfinite(k(j, 0)) &&
           std::isfinite(k(j, 1)) && std::abs(k(j, 0)) < 1e6 && std::abs(k(j, 1)) < 1e6;
  };
  const auto at = [&](int j) { return cv::Point(int(std::lround(k(j, 0))), int(std::lround(k(j, 1)))); };
  const cv::Scalar bone(255, 128, 0), joint(0, 200, 255);  // rigsense.draw.draw_skeleton's (BGR)
  for (const auto& b : kBones) {
    if (visible(b[0]) && visible(b[1])) cv::line(out, at(b[0]), at(b[1]), bone, thickness + 1, cv::LINE_AA);
  }
  for (int j = 0; j < k.rows(); ++j) {
    if (visible(j)) cv::circle(out, at(j), thickness + 2, joint, cv::FILLED, cv::LINE_AA);
  }
  // The label at the topmost joint drawn, as rigsense.draw.draw_skeleton writes it.
  int top = -1;
  for (int j = 0; j < k.rows(); ++j) {
    if (visible(j) && (top < 0 || k(j, 1) < k(top, 1))) top = j;
  }
  if (top >= 0)
    cv::putText(out, "person " + std::to_string(row.person_id), at(top) + cv::Point(6, -6),
                cv::FONT_HERSHEY_SIMPLEX, 0.5 * thickness, bone, thickness, cv::LINE_AA);
}

}  // namespace

cv::Mat annotate(const cv::Mat& image, const std::vector<face::ExtractedFace>& faces,
                 const geometry::Intrinsics<double>& intrinsics, const std::vector<BodyRow>& bodies) {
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
  for (const auto& b : bodies) {
    if (b.person_id >= 0) draw_skeleton(out, b, thickness);
  }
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
