// Viola-Jones face and eye detection, eye alignment and cropping (face_alignment.hpp).
#include "rigsense/face/face_alignment.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

namespace rigsense::face {

cv::Mat grey_u8(const cv::Mat& image, const char* argument) {
  require(!image.empty(), argument, "is empty");
  require(image.channels() == 1 || image.channels() == 3 || image.channels() == 4, argument,
          "must be grey, BGR or BGRA, got ", image.channels(), " channels");
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = image;
  }
  if (grey.depth() != CV_8U) {
    require(grey.depth() == CV_16U || grey.depth() == CV_32F || grey.depth() == CV_64F, argument,
            "must be uint8, uint16, float32 or float64");
    double lo = 0, hi = 0;
    cv::minMaxLoc(grey, &lo, &hi);
    cv::Mat converted;
    grey.convertTo(converted, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0,
                   hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
    grey = converted;
  }
  return grey;
}

struct FaceAligner::Cascades {
  mutable cv::CascadeClassifier face, eye;
};

FaceAligner::FaceAligner(const FaceAlignmentOptions& options)
    : options_(options), cascades_(std::make_unique<Cascades>()) {
  options_.check();
  // Checked first: OpenCV logs to stderr when asked to open a missing file; the library never prints.
  if (!std::filesystem::is_regular_file(options_.face_cascade_path) ||
      !cascades_->face.load(options_.face_cascade_path)) {
    throw FileError(options_.face_cascade_path + ": cannot load the face cascade (install opencv-data)");
  }
  if (options_.crop == FaceCrop::eyes && (!std::filesystem::is_regular_file(options_.eye_cascade_path) ||
                                          !cascades_->eye.load(options_.eye_cascade_path))) {
    throw FileError(options_.eye_cascade_path + ": cannot load the eye cascade (install opencv-data)");
  }
}
FaceAligner::~FaceAligner() = default;
FaceAligner::FaceAligner(FaceAligner&&) noexcept = default;
FaceAligner& FaceAligner::operator=(FaceAligner&&) noexcept = default;

cv::Mat FaceAligner::crop_box(const cv::Mat& image, const cv::Rect& face_box_px) const {
  const cv::Mat grey = grey_u8(image);
  const cv::Rect box = face_box_px & cv::Rect(0, 0, grey.cols, grey.rows);
  require(box.area() > 0, "face_box_px", "does not overlap the image");
  cv::Mat crop;
  cv::resize(grey(box), crop, cv::Size(options_.crop_width_px, options_.crop_height_px), 0, 0,
             cv::INTER_AREA);
  return crop;
}

cv::Mat FaceAligner::align_with_eyes(const cv::Mat& image, const cv::Point2d& left_eye_px,
                                     const cv::Point2d& right_eye_px) const {
  const cv::Mat grey = grey_u8(image);
  const cv::Point2d between = right_eye_px - left_eye_px;
  const double distance = std::hypot(between.x, between.y);
  require(std::isfinite(distance) && distance > 1, "right_eye_px",
          "must be more than 1 pixel from left_eye_px");
  const double W = options_.crop_width_px, H = options_.crop_height_px;
  const double angle_deg = std::atan2(between.y, between.x) * 180.0 / M_PI;
  const double scale = options_.eye_distance_fraction * W / distance;
  const cv::Point2d middle = (left_eye_px + right_eye_px) * 0.5;
  cv::Mat crop_from_image = cv::getRotationMatrix2D(middle, angle_deg, scale);
  crop_from_image.at<double>(0, 2) += W / 2 - middle.x;
  crop_from_image.at<double>(1, 2) += options_.eye_row_fraction * H - middle.y;
  cv::Mat crop;
  cv::warpAffine(grey, crop, crop_from_image, cv::Size(int(W), int(H)), cv::INTER_LINEAR,
                 cv::BORDER_REPLICATE);
  return crop;
}

AlignedFace FaceAligner::align(const cv::Mat& image) const {
  const cv::Mat grey = grey_u8(image);
  AlignedFace out;
  std::vector<cv::Rect> faces;
  const int min_side = std::max(8, int(options_.min_face_fraction * std::min(grey.rows, grey.cols)));
  cascades_->face.detectMultiScale(grey, faces, options_.scale_factor, options_.min_neighbours, 0,
                                   cv::Size(min_side, min_side));
  if (faces.empty()) return out;
  out.face_box_px = *std::max_element(
      faces.begin(), faces.end(), [](const cv::Rect& a, const cv::Rect& b) { return a.area() < b.area(); });
  out.success = true;
  if (options_.crop == FaceCrop::eyes) {
    // Eyes in the upper half of the box: the largest detection in each half (left, right).
    const cv::Rect& box = out.face_box_px;
    const cv::Rect upper(box.x, box.y, box.width, box.height / 2);
    std::vector<cv::Rect> eyes;
    const int min_eye = std::max(4, box.width / 10);
    cascades_->eye.detectMultiScale(grey(upper), eyes, 1.1, 3, 0, cv::Size(min_eye, min_eye));
    const cv::Rect* best[2] = {nullptr, nullptr};
    for (const cv::Rect& eye : eyes) {
      const int side = eye.x + eye.width / 2 < box.width / 2 ? 0 : 1;
      if (!best[side] || eye.area() > best[side]->area()) best[side] = &eye;
    }
    if (best[0] && best[1]) {
      auto centre = [&](const cv::Rect& e) {
        return cv::Point2d(upper.x + e.x + e.width / 2.0, upper.y + e.y + e.height / 2.0);
      };
      const cv::Point2d left = centre(*best[0]), right = centre(*best[1]);
      const double dx = right.x - left.x, dy = right.y - left.y;
      // Plausible pair: apart by a quarter of the face or more, eye line within 20 degrees of level.
      if (dx > 0.25 * box.width && std::abs(dy) < std::tan(20 * M_PI / 180) * dx) {
        out.left_eye_px = left;
        out.right_eye_px = right;
        out.eyes_aligned = true;
        out.crop = align_with_eyes(grey, left, right);
      }
    }
  }
  if (!out.eyes_aligned) out.crop = crop_box(grey, out.face_box_px);
  return out;
}

}  // namespace rigsense::face
