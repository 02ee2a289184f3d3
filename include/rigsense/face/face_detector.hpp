#pragma once
// Face detection: OpenCV's boosted cascade of Haar-like features (Viola and Jones, "Robust
// real-time face detection", IJCV 57(2), 2004; report 001 §3.1 ref [1]) with the cascades that
// Debian's opencv-data installs, found at run time (path overridable).
//
// Score: cv::CascadeClassifier::detectMultiScale(..., rejectLevels, levelWeights, ...,
// outputRejectLevels = true) returns, for each grouped detection, the sum of the weak
// classifiers' votes at the final stage ("certainty of classification at the final stage",
// OpenCV's documentation). That raw level weight is `score`; report 000's "face detection
// probability" is `confidence` = 1 / (1 + exp(-(score - confidence_offset) / confidence_scale)),
// a monotone map into [0, 1] (a logistic, not a calibrated probability).
//
// Not thread-safe: detectMultiScale is non-const. Use one FaceDetector per thread.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::face {

/// Where Debian's opencv-data puts the cascades; RIGSENSE_CASCADE_DIR is searched first.
inline std::vector<std::filesystem::path> cascade_search_dirs() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("RIGSENSE_CASCADE_DIR"); env && *env) dirs.emplace_back(env);
  for (const char* dir :
       {"/usr/share/opencv4/haarcascades", "/usr/share/opencv4/lbpcascades", "/usr/share/opencv/haarcascades",
        "/usr/share/opencv/lbpcascades", "/usr/local/share/opencv4/haarcascades"}) {
    dirs.emplace_back(dir);
  }
  return dirs;
}

/// `name_or_path` itself when it is an existing file, else the first match of its file name
/// in cascade_search_dirs(). Throws FileError naming what was searched when none exists.
inline std::string find_cascade(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  require(!name_or_path.empty(), "cascade", "must name a cascade file");
  if (fs::is_regular_file(name_or_path)) return name_or_path;
  const fs::path name = fs::path(name_or_path).filename();
  std::string searched;
  for (const auto& dir : cascade_search_dirs()) {
    if (fs::is_regular_file(dir / name)) return (dir / name).string();
    searched += " " + dir.string();
  }
  throw FileError("cascade " + name_or_path + ": not found (searched" + searched +
                  "; install opencv-data or set RIGSENSE_CASCADE_DIR)");
}

struct FaceDetectorOptions {
  /// A file name looked up in cascade_search_dirs(), or a path. alt2 has fewer false alarms on
  /// the Yale and FG-NET images than frontalface_default at the same neighbours.
  std::string cascade = "haarcascade_frontalface_alt2.xml";
  double scale_factor = 1.1;  ///< pyramid step of detectMultiScale
  int min_neighbors = 3;      ///< grouped raw detections a face needs
  int min_size_px = 30;       ///< smallest face side searched (cascade pixels: max_detection_width_px)
  int max_size_px = 0;        ///< largest face side searched (0: the image; cascade pixels)
  bool equalize_histogram = true;
  int max_faces = 0;               ///< keep the best-scoring faces only (0: all)
  double confidence_offset = 0.0;  ///< level weight at which confidence = 0.5
  double confidence_scale = 1.0;   ///< level-weight spread of the logistic
  /// Downscale (cv::INTER_AREA) images wider than this before the cascade and scale the boxes
  /// back (0: off, the cascade sees the full image). The cascade's cost grows with the pixel
  /// count: 640 bounds detection on any frame to about its 640x480 cost (FaceTracker uses 640).
  /// min_size_px / max_size_px then count the cascade's (downscaled) pixels, so a 1280-wide frame
  /// is searched for faces of 2 x min_size_px and up: keeping 30 input pixels would search 4 more
  /// of the most expensive pyramid levels (61 ms instead of 46 ms at 1280x960, one core).
  int max_detection_width_px = 0;

  void check() const {
    require(std::isfinite(scale_factor) && scale_factor > 1.0 && scale_factor <= 2.0, "scale_factor",
            "must be in (1, 2], got ", scale_factor);
    require(min_neighbors >= 0 && min_neighbors <= 100, "min_neighbors", "must be in [0, 100], got ",
            min_neighbors);
    require(min_size_px >= 1, "min_size_px", "must be at least 1, got ", min_size_px);
    require(max_size_px == 0 || max_size_px >= min_size_px, "max_size_px", "must be 0 or >= min_size_px (",
            min_size_px, "), got ", max_size_px);
    require(max_faces >= 0, "max_faces", "must not be negative, got ", max_faces);
    require(max_detection_width_px >= 0, "max_detection_width_px", "must be 0 (off) or positive, got ",
            max_detection_width_px);
    require(std::isfinite(confidence_offset), "confidence_offset", "must be finite, got ", confidence_offset);
    require(std::isfinite(confidence_scale) && confidence_scale > 0, "confidence_scale",
            "must be positive, got ", confidence_scale);
  }
};

struct FaceDetection {
  cv::Rect box;           ///< pixels, in the input image
  double score = 0;       ///< the cascade's final-stage level weight (higher: more face-like)
  double confidence = 0;  ///< logistic of score, in [0, 1]
};

class FaceDetector {
 public:
  /// Loads the cascade; throws FileError naming the file when it is missing or not a cascade.
  explicit FaceDetector(const FaceDetectorOptions& options = {}) : options_(options) {
    options_.check();
    cascade_path_ = find_cascade(options_.cascade);
    if (!cascade_.load(cascade_path_)) {
      throw FileError("cascade " + cascade_path_ + ": not a valid OpenCV cascade file");
    }
  }

  const FaceDetectorOptions& options() const { return options_; }
  const std::string& cascade_path() const { return cascade_path_; }

  /// Faces in a grey (CV_8UC1) or BGR/BGRA (CV_8UC3/4) image, best score first. An empty
  /// image throws InvalidArgument; an image smaller than min_size_px, or one without a face,
  /// gives an empty list.
  std::vector<FaceDetection> detect(const cv::Mat& image) {
    require(!image.empty(), "image", "is empty");
    require(
        image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3 || image.channels() == 4),
        "image", "must be 8-bit grey, BGR or BGRA, got type ", image.type());
    std::vector<FaceDetection> faces;
    // Scale from input to cascade pixels (1: full size); equalised after the resize (cheaper).
    const double scale = options_.max_detection_width_px > 0 && image.cols > options_.max_detection_width_px
                             ? double(options_.max_detection_width_px) / image.cols
                             : 1.0;
    if (std::min(image.rows, image.cols) * scale < options_.min_size_px) return faces;
    grey_of(image, grey_);
    if (scale < 1.0) {
      cv::resize(grey_, small_,
                 cv::Size(options_.max_detection_width_px, std::max(1, int(std::lround(image.rows * scale)))),
                 0, 0, cv::INTER_AREA);
      std::swap(grey_, small_);
    }
    if (options_.equalize_histogram) cv::equalizeHist(grey_, grey_);
    std::vector<cv::Rect> boxes;
    std::vector<int> reject_levels;
    std::vector<double> level_weights;
    const cv::Size max_size =
        options_.max_size_px > 0 ? cv::Size(options_.max_size_px, options_.max_size_px) : cv::Size();
    cascade_.detectMultiScale(grey_, boxes, reject_levels, level_weights, options_.scale_factor,
                              options_.min_neighbors, 0, cv::Size(options_.min_size_px, options_.min_size_px),
                              max_size,
                              /*outputRejectLevels=*/true);
    if (scale < 1.0) {
      for (cv::Rect& box : boxes) {
        const int x0 = int(std::lround(box.x / scale)), y0 = int(std::lround(box.y / scale));
        const int x1 = int(std::lround(box.br().x / scale)), y1 = int(std::lround(box.br().y / scale));
        box = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, image.cols, image.rows);
      }
    }
    faces.reserve(boxes.size());
    for (size_t i = 0; i < boxes.size(); ++i) {
      const double score = i < level_weights.size() ? level_weights[i] : 0.0;
      faces.push_back({boxes[i], score, confidence_of(score)});
    }
    std::stable_sort(faces.begin(), faces.end(),
                     [](const FaceDetection& a, const FaceDetection& b) { return a.score > b.score; });
    if (options_.max_faces > 0 && int(faces.size()) > options_.max_faces) faces.resize(options_.max_faces);
    return faces;
  }

  double confidence_of(double score) const {
    return 1.0 / (1.0 + std::exp(-(score - options_.confidence_offset) / options_.confidence_scale));
  }

  /// The grey image the cascade sees when max_detection_width_px is off (equalised when the
  /// options say so): the oracle's input.
  void to_grey(const cv::Mat& image, cv::Mat& grey) const {
    grey_of(image, grey);
    if (options_.equalize_histogram) cv::equalizeHist(grey, grey);
  }

 private:
  static void grey_of(const cv::Mat& image, cv::Mat& grey) {
    if (image.channels() == 3) {
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    } else if (image.channels() == 4) {
      cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
    } else {
      image.copyTo(grey);
    }
  }

  FaceDetectorOptions options_;
  std::string cascade_path_;
  cv::CascadeClassifier cascade_;
  cv::Mat grey_, small_;  // scratch, reused between frames
};

}  // namespace rigsense::face
