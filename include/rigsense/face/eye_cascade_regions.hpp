#pragma once
// Eye regions inside a detected face without landmarks (protocol (b)): OpenCV's eye cascade
// (haarcascade_eye.xml, Debian's opencv-data) searched in each upper quarter of the face box;
// the detection nearest the anthropometric eye position centres a region of 0.9 x 0.6 of the
// corner distance the box implies, and the anthropometric region of eye_region.hpp stands in
// where the cascade finds nothing. Landmarks' eye corners (issue 4), once they exist, replace
// both through eye_region_from_corners.
#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/eye_region.hpp"

namespace rigsense::face {

struct EyeCascadeRegionOptions {
  double search_top = 0.15, search_bottom = 0.60;  ///< rows of the face box searched (shares of its height)
  double min_eye_per_face_width = 0.12;            ///< smallest eye box the cascade may report
  double width_per_corner_distance = 0.9;          ///< region around a detected eye, / estimated L
  double height_per_corner_distance = 0.6;
  void check() const {
    require(std::isfinite(search_top) && std::isfinite(search_bottom) && 0 <= search_top &&
                search_top < search_bottom && search_bottom <= 1,
            "search_top", "and search_bottom must satisfy 0 <= top < bottom <= 1, got ", search_top, ", ",
            search_bottom);
    require(std::isfinite(min_eye_per_face_width) && min_eye_per_face_width > 0, "min_eye_per_face_width",
            "must be positive, got ", min_eye_per_face_width);
    require(std::isfinite(width_per_corner_distance) && width_per_corner_distance > 0 &&
                std::isfinite(height_per_corner_distance) && height_per_corner_distance > 0,
            "width_per_corner_distance", "and height_per_corner_distance must be positive");
  }
};

struct EyeRegionsInFace {
  cv::Rect left, right;  ///< the image's left eye, then its right
  bool left_from_cascade = false, right_from_cascade = false;
};

class EyeCascadeRegions {
 public:
  /// Loads the cascade; throws FileError naming the path when it cannot.
  explicit EyeCascadeRegions(const std::string& cascade_path, const EyeCascadeRegionOptions& options = {})
      : options_(options) {
    options_.check();
    if (!cascade_.load(cascade_path)) throw FileError("eye cascade: cannot load '" + cascade_path + "'");
  }

  EyeRegionsInFace regions(const cv::Mat& gray, const cv::Rect& face_box,
                           const EyeRegionFromFaceOptions& face = {}) {
    face.check();
    require(!gray.empty() && gray.type() == CV_8UC1, "gray",
            "must be a non-empty 8-bit single-channel image");
    const auto [left, right] = eye_regions_from_face_box(face_box, face);
    EyeRegionsInFace out{left, right};
    const double corner_distance = face.corner_distance_per_face_width * face_box.width;
    const cv::Rect image_box(0, 0, gray.cols, gray.rows);
    const int top = face_box.y + int(options_.search_top * face_box.height);
    const int bottom = face_box.y + int(options_.search_bottom * face_box.height);
    const int min_eye = std::max(6, int(options_.min_eye_per_face_width * face_box.width));
    for (int side = 0; side < 2; ++side) {
      const cv::Rect anthropometric = side == 0 ? left : right;
      const cv::Point2d expected(anthropometric.x + 0.5 * anthropometric.width,
                                 anthropometric.y + 0.5 * anthropometric.height);
      const int x0 = face_box.x + (side == 0 ? 0 : face_box.width / 2);
      const cv::Rect search = cv::Rect(x0, top, face_box.width / 2, bottom - top) & image_box;
      if (search.width < min_eye || search.height < min_eye) continue;
      std::vector<cv::Rect> eyes;
      cascade_.detectMultiScale(gray(search), eyes, 1.1, 3, 0, cv::Size(min_eye, min_eye));
      double best_distance = std::numeric_limits<double>::infinity();
      cv::Point2d best;
      for (const cv::Rect& e : eyes) {
        const cv::Point2d centre(search.x + e.x + 0.5 * e.width, search.y + e.y + 0.5 * e.height);
        const double distance = cv::norm(centre - expected);
        if (distance < best_distance) best_distance = distance, best = centre;
      }
      if (!std::isfinite(best_distance)) continue;
      const double w = options_.width_per_corner_distance * corner_distance;
      const double h = options_.height_per_corner_distance * corner_distance;
      const cv::Rect region(int(std::lround(best.x - 0.5 * w)), int(std::lround(best.y - 0.5 * h)),
                            std::max(1, int(std::lround(w))), std::max(1, int(std::lround(h))));
      (side == 0 ? out.left : out.right) = region;
      (side == 0 ? out.left_from_cascade : out.right_from_cascade) = true;
    }
    return out;
  }

 private:
  EyeCascadeRegionOptions options_;
  cv::CascadeClassifier cascade_;
};

}  // namespace rigsense::face
