#pragma once
// Face front end for the LBP recognisers: detect, align by the eyes, crop to a fixed size.
//
// Detection uses OpenCV's Viola-Jones cascades (opencv-data) directly; the face front end of
// issue 4 can replace this class: anything that yields a face box, or two eye centres for
// align_with_eyes(), feeds the same crop. Alignment: the similarity transform that puts the eye
// centres (image-left e_l, image-right e_r) at
//   (W/2 -+ d/2, h_e),  d = eye_distance_fraction W,  h_e = eye_row_fraction H,
// i.e. rotation by atan2(e_r.y - e_l.y, e_r.x - e_l.x) and scale d / |e_r - e_l| about the eye
// midpoint. Without two plausible eyes (or with crop = box) the face box is resized instead.
//
// Not thread-safe: cv::CascadeClassifier::detectMultiScale is non-const; use one aligner per thread.
#include <opencv2/core.hpp>

#include <memory>
#include <string>

#include "rigsense/core/errors.hpp"

namespace rigsense::face {

enum class FaceCrop {
  box,   ///< the detector's box, resized
  eyes,  ///< rotate and scale by the eye centres when both are found, else the box
};

struct FaceAlignmentOptions {
  std::string face_cascade_path = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
  std::string eye_cascade_path = "/usr/share/opencv4/haarcascades/haarcascade_eye.xml";
  FaceCrop crop = FaceCrop::eyes;
  int crop_width_px = 128, crop_height_px = 128;
  double eye_distance_fraction = 0.5;  ///< interocular distance / crop width
  double eye_row_fraction = 0.35;      ///< eye line / crop height
  double scale_factor = 1.1;           ///< cascade pyramid step
  int min_neighbours = 5;
  double min_face_fraction = 0.15;  ///< smallest face side / shorter image side

  void check(const char* argument = "alignment options") const {
    require(crop_width_px >= 8 && crop_height_px >= 8 && crop_width_px <= 4096 && crop_height_px <= 4096,
            argument, "crop size must be in [8, 4096] pixels, got ", crop_width_px, "x", crop_height_px);
    require(eye_distance_fraction > 0 && eye_distance_fraction < 1, argument,
            "eye_distance_fraction must be in (0, 1), got ", eye_distance_fraction);
    require(eye_row_fraction > 0 && eye_row_fraction < 1, argument,
            "eye_row_fraction must be in (0, 1), got ", eye_row_fraction);
    require(scale_factor > 1 && scale_factor < 2, argument, "scale_factor must be in (1, 2), got ",
            scale_factor);
    require(min_neighbours >= 0, argument, "min_neighbours must be >= 0, got ", min_neighbours);
    require(min_face_fraction > 0 && min_face_fraction <= 1, argument,
            "min_face_fraction must be in (0, 1], got ", min_face_fraction);
  }
};

struct AlignedFace {
  bool success = false;  ///< false: no face found (an expected miss)
  cv::Mat crop;          ///< crop_height_px x crop_width_px CV_8U
  cv::Rect face_box_px;
  bool eyes_aligned = false;
  cv::Point2d left_eye_px, right_eye_px;  ///< image-left and image-right eye centres, when found
};

class FaceAligner {
 public:
  /// Loads the cascades; throws FileError naming a cascade that cannot be loaded.
  explicit FaceAligner(const FaceAlignmentOptions& options = {});
  ~FaceAligner();
  FaceAligner(FaceAligner&&) noexcept;
  FaceAligner& operator=(FaceAligner&&) noexcept;

  const FaceAlignmentOptions& options() const { return options_; }

  /// The largest detected face of a grey or BGR image, aligned and cropped.
  AlignedFace align(const cv::Mat& image) const;
  /// The crop given two eye centres (e.g. from landmarks), in image pixels.
  cv::Mat align_with_eyes(const cv::Mat& image, const cv::Point2d& left_eye_px,
                          const cv::Point2d& right_eye_px) const;
  /// The crop of a given face box.
  cv::Mat crop_box(const cv::Mat& image, const cv::Rect& face_box_px) const;

 private:
  struct Cascades;
  FaceAlignmentOptions options_;
  std::unique_ptr<Cascades> cascades_;
};

/// Grey CV_8U view or conversion of a grey/BGR/BGRA image; throws naming `argument`.
cv::Mat grey_u8(const cv::Mat& image, const char* argument = "image");

}  // namespace rigsense::face
