#pragma once
// Face detection cross-checked by a second cascade of another kind, for still photographs where
// the face that matters must be the right one: OpenCV's Haar cascade frontalface_alt2 (the
// FaceDetector default, the frame the SDM landmark model was trained in) and its LBP cascade
// lbpcascade_frontalface_improved (local binary patterns, trained separately: its false alarms
// are not alt2's).
//
// Each face gets the evidence that found it, and faces come in tiers:
//  1. `both`: an alt2 box that an LBP box, mapped into alt2's frame, overlaps with IoU >= min_iou;
//  2. `checker_only`: an LBP box no alt2 box matches, mapped into alt2's frame, so that the
//     landmark model sees the framing it was trained on (keep_checker_only);
//  3. `primary_only`: an alt2 box no LBP box confirms (keep_primary_only).
// Within a tier, the largest box first: one person photographed, or the person nearest the camera.
//
// The frame mapping: an LBP box is narrower and sits lower than alt2's box of the same face.
// Measured on the 573 FG-NET photographs of subjects 001-050 where the largest box of each holds
// both true pupils: LBP width / alt2 width 0.718 (sd 0.046, 1st-99th percentile 0.61-0.82), LBP
// centre 0.081 of alt2's width lower (sd 0.016), no horizontal shift. A mapped box keeps LBP's
// centre x, is square, and may extend past the image border (alt2's own boxes never do).
//
// Why (FG-NET subjects 001-050, 616 photographs; the first face right when it holds both true
// pupils; docs/face-frontend.md): alt2's largest face, then frontalface_default's where alt2 finds
// none (the landmark tool's rule), is right in 595, wrong in 12, missing in 9; the checked
// detector's first face is right in 605, wrong in 1, missing in 10 (608 / 6 / 2 with the same
// frontalface_default fallback). Most of the rest are faces turned in the image plane, which
// neither upright cascade finds.
//
// Cost: the two cascades run one after the other, about twice FaceDetector's time (2.1x on the
// benchmark's 640x480 frame, one core: bench/bench_face_frontend.cpp). That is why FaceTracker and
// the runner keep FaceDetector: they detect every few frames, and track in between. Not
// thread-safe (FaceDetector is not): one per thread.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/face/face_detector.hpp"

namespace rigsense::face {

enum class FaceEvidence { both, checker_only, primary_only };

inline const char* to_string(FaceEvidence evidence) {
  switch (evidence) {
    case FaceEvidence::both:
      return "both";
    case FaceEvidence::checker_only:
      return "checker_only";
    case FaceEvidence::primary_only:
      return "primary_only";
  }
  return "unknown";
}

inline FaceDetectorOptions lbp_frontal_face_options() {
  FaceDetectorOptions options;
  options.cascade = "lbpcascade_frontalface_improved.xml";
  return options;
}

struct CheckedFaceDetectorOptions {
  FaceDetectorOptions primary;                               ///< alt2 by default
  FaceDetectorOptions checker = lbp_frontal_face_options();  ///< a cascade of another kind
  double checker_width_in_primary = 0.718;  ///< checker box width / primary box width, same face
  double checker_drop_in_primary = 0.081;   ///< checker centre below the primary's, in primary widths
  double min_iou = 0.5;                     ///< a mapped checker box confirms a primary box from here
  bool keep_checker_only = true;            ///< faces only the checker found (mapped), tier 2
  bool keep_primary_only = true;            ///< faces the checker did not confirm, tier 3

  void check() const {
    primary.check();
    checker.check();
    require(std::isfinite(checker_width_in_primary) && checker_width_in_primary > 0.1 &&
                checker_width_in_primary <= 10.0,
            "checker_width_in_primary", "must be in (0.1, 10], got ", checker_width_in_primary);
    require(std::isfinite(checker_drop_in_primary) && std::abs(checker_drop_in_primary) <= 1.0,
            "checker_drop_in_primary", "must be in [-1, 1], got ", checker_drop_in_primary);
    require(std::isfinite(min_iou) && min_iou > 0.0 && min_iou <= 1.0, "min_iou", "must be in (0, 1], got ",
            min_iou);
  }
};

struct CheckedFaceDetection {
  cv::Rect box;  ///< pixels, in the primary cascade's frame (see the mapping above)
  FaceEvidence evidence = FaceEvidence::both;
  double primary_score = std::numeric_limits<double>::quiet_NaN();  ///< NaN when alt2 did not find it
  double checker_score = std::numeric_limits<double>::quiet_NaN();  ///< NaN when LBP did not find it
  /// The primary's confidence where it found the face, else the checker's.
  double confidence = 0;
};

/// The square box in the primary's frame for a checker box of the same face.
inline cv::Rect checker_box_in_primary_frame(const cv::Rect& checker_box,
                                             const CheckedFaceDetectorOptions& options) {
  const double width = checker_box.width / options.checker_width_in_primary;
  const double centre_x = checker_box.x + checker_box.width / 2.0;
  const double centre_y = checker_box.y + checker_box.height / 2.0 - options.checker_drop_in_primary * width;
  const int side = int(std::lround(width));
  return {int(std::lround(centre_x - width / 2)), int(std::lround(centre_y - width / 2)), side, side};
}

inline double intersection_over_union(const cv::Rect& a, const cv::Rect& b) {
  const double overlap = (a & b).area();
  const double united = double(a.area()) + double(b.area()) - overlap;
  return united > 0 ? overlap / united : 0.0;
}

class CheckedFaceDetector {
 public:
  /// Loads both cascades; throws FileError naming a cascade that cannot be loaded, and
  /// InvalidArgument naming a bad option.
  explicit CheckedFaceDetector(const CheckedFaceDetectorOptions& options)
      : options_((options.check(), options)), primary_(options.primary), checker_(options.checker) {}
  /// The defaults. (Not a `= {}` default argument: GCC 12 warns -Wmaybe-uninitialized about the
  /// strings of that temporary in every caller's `CheckedFaceDetector d;`, a false positive.)
  CheckedFaceDetector() : CheckedFaceDetector(default_options()) {}

  const CheckedFaceDetectorOptions& options() const { return options_; }

  /// Faces in a grey or BGR/BGRA 8-bit image, by tier, then the largest first. Throws as
  /// FaceDetector::detect does (an empty image, another type); no face gives an empty list.
  std::vector<CheckedFaceDetection> detect(const cv::Mat& image) {
    const std::vector<FaceDetection> primary = primary_.detect(image);
    const std::vector<FaceDetection> checker = checker_.detect(image);
    std::vector<cv::Rect> checker_mapped;
    checker_mapped.reserve(checker.size());
    for (const auto& face : checker)
      checker_mapped.push_back(checker_box_in_primary_frame(face.box, options_));

    std::vector<CheckedFaceDetection> faces;
    std::vector<bool> checker_used(checker.size(), false);
    for (const auto& face : primary) {
      // The best-overlapping checker box confirms it; one checker box may confirm several
      // nested alt2 boxes (the cascade reports a face and a box around it now and then).
      int best = -1;
      double best_iou = 0;
      for (size_t i = 0; i < checker.size(); ++i) {
        const double iou = intersection_over_union(face.box, checker_mapped[i]);
        if (iou >= options_.min_iou && iou > best_iou) best = int(i), best_iou = iou;
      }
      CheckedFaceDetection out;
      out.box = face.box;
      out.primary_score = face.score;
      out.confidence = face.confidence;
      if (best >= 0) {
        out.evidence = FaceEvidence::both;
        out.checker_score = checker[best].score;
        checker_used[best] = true;
      } else {
        out.evidence = FaceEvidence::primary_only;
        if (!options_.keep_primary_only) continue;
      }
      faces.push_back(out);
    }
    if (options_.keep_checker_only) {
      for (size_t i = 0; i < checker.size(); ++i) {
        if (checker_used[i]) continue;
        CheckedFaceDetection out;
        out.box = checker_mapped[i];
        out.evidence = FaceEvidence::checker_only;
        out.checker_score = checker[i].score;
        out.confidence = checker[i].confidence;
        faces.push_back(out);
      }
    }
    std::stable_sort(faces.begin(), faces.end(),
                     [](const CheckedFaceDetection& a, const CheckedFaceDetection& b) {
                       if (a.evidence != b.evidence) return int(a.evidence) < int(b.evidence);
                       return a.box.area() > b.box.area();
                     });
    return faces;
  }

 private:
  static const CheckedFaceDetectorOptions& default_options() {
    static const CheckedFaceDetectorOptions defaults;
    return defaults;
  }

  CheckedFaceDetectorOptions options_;
  FaceDetector primary_, checker_;
};

}  // namespace rigsense::face
