#pragma once
// The FG-NET images + .pts of a subject range, with the face detector's box on each.
#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

#include "rigsense/face/face_detector.hpp"
#include "rigsense/face/landmarks.hpp"

namespace rigsense::apps {

struct LabelledImage {
  std::string name;  ///< file stem, e.g. 001A02
  cv::Mat grey;      ///< CV_8UC1
  face::Landmarks truth;
  bool detected = false;       ///< a detector of the chain found a face
  int detector = -1;           ///< which one (index into the chain)
  cv::Rect box;                ///< its first face (when detected): what evaluation uses
  bool has_pupil_box = false;  ///< some detected face holds both true pupils
  cv::Rect pupil_box;          ///< the first such face: what training uses
};

/// "001-050" or "7" -> [first, last]; throws InvalidArgument otherwise.
std::pair<int, int> parse_subject_range(const std::string& text);

/// A face detector of the chain: the faces in a grey image, the one to use first.
using FaceBoxFinder = std::function<std::vector<cv::Rect>(const cv::Mat& grey)>;

/// The boxes of a detector whose detect() lists faces in the order to use them (FaceDetector: best
/// score first; CheckedFaceDetector: by evidence, the largest first). Keeps a reference.
template <typename Detector>
FaceBoxFinder boxes_of(Detector& detector) {
  return [&detector](const cv::Mat& grey) {
    std::vector<cv::Rect> boxes;
    for (const auto& face : detector.detect(grey)) boxes.push_back(face.box);
    return boxes;
  };
}

/// Images `images_dir`/SSS*.jpg (SSS in range) with points `points_dir`/<stem>.pts, sorted by name,
/// each run through `detectors` in turn until one finds a face (a fallback chain). Every
/// `stride`-th image only (1: all).
std::vector<LabelledImage> load_fgnet(const std::string& images_dir, const std::string& points_dir,
                                      std::pair<int, int> subjects,
                                      const std::vector<FaceBoxFinder>& detectors, int stride = 1);

}  // namespace rigsense::apps
