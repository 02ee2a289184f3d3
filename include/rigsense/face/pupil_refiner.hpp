#pragma once
// A learned refinement of an eye centre, run after the improved IDO (or any other locator): a
// short cascade of linear regressors in the manner of the Supervised Descent Method (Xiong and
// De la Torre, CVPR 2013; report 001 ref [3]) for one point, the pupil.
//
// The eye is seen in its own frame: u along the corner line (outer -> inner), n its normal that
// points down the image (so the left and right eyes are mirror images of each other, not turned
// by 180 degrees), scaled so that the corner distance L is `corner_distance_px`. Each stage k cuts
// a patch around the current centre c_k in that frame and moves it by
//   c_{k+1} = c_k + (L / L_ref) [u n] (W_k^T phi(c_k)),
// phi = HOG of the patch (cells of `hog_cell_px`, 2 x 2 cell blocks, stride one cell, 9 bins),
// the patch's normalised grey levels at `intensity_width_px` x `intensity_height_px`, and 1.
// W_k: ridge regression of the offset to the true pupil over perturbed starts,
//   min_W sum_i || dx_i - W^T phi_i ||^2 + (ridge n / 100) ||W||_F^2.
// Because the patch moves with the estimate, the model learns what a pupil looks like against
// its neighbourhood, not where pupils sit between the corners: on FG-NET it raises the slope of
// the estimated against the true pupil offset from the corners' midpoint (docs/face-eyes.md).
#include <opencv2/core.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace rigsense::face {

/// The frame and the features; stored with a model.
struct PupilRefinerGeometry {
  double corner_distance_px = 50;  ///< L in the normalised frame
  int patch_width_px = 44;         ///< along the corner line (HOG reads the central multiple of 8)
  int patch_height_px = 32;        ///< across it
  int hog_cell_px = 4;
  int intensity_width_px = 12;  ///< the grey-level part of the features
  int intensity_height_px = 8;
  double max_shift_per_corner_distance = 0.3;  ///< a stage never moves the centre further (safety)
  void check() const;                          ///< throws InvalidArgument naming the field
  int feature_count() const;
};

struct PupilRefinerTrainingOptions {
  PupilRefinerGeometry geometry;
  int stages = 2;
  int starts_per_eye = 4;        ///< the first at the eye's start, the others jittered around it
  double start_jitter_px = 2.0;  ///< sigma of the jitter in the normalised frame
  double ridge = 10.0;           ///< lambda = ridge x samples / 100
  unsigned seed = 0;
  void check() const;
};

/// One training eye: the image, its corners, where the locator put the centre, the true pupil.
struct PupilTrainingEye {
  cv::Mat gray;  ///< CV_8UC1 (shared between the two eyes of a photograph is fine)
  cv::Point2d outer_px, inner_px, start_px, truth_px;
};

class PupilRefiner {
 public:
  PupilRefiner() = default;  ///< untrained: refine() throws

  /// Learns the cascade (the Gram matrices by OpenCV, the solve by Cholesky). Throws
  /// InvalidArgument for bad options, no eyes, a non-grey image or non-finite points.
  static PupilRefiner train(const std::vector<PupilTrainingEye>& eyes,
                            const PupilRefinerTrainingOptions& options = {});

  /// The refined centre from `start_px` (image pixels). Throws InvalidArgument for an untrained
  /// model, an empty or non-grey image, non-finite points or corners closer than 2 px; a start
  /// outside the image is fine (the patch replicates the border).
  cv::Point2d refine(const cv::Mat& gray, const cv::Point2d& outer_px, const cv::Point2d& inner_px,
                     const cv::Point2d& start_px) const;

  bool trained() const { return !stages_.empty(); }
  int stages() const { return int(stages_.size()); }
  const PupilRefinerGeometry& geometry() const { return geometry_; }

  void save(const std::string& path) const;
  static PupilRefiner load(const std::string& path);  ///< FileError naming the file and the fault
  void write(std::ostream& out) const;
  static PupilRefiner read(std::istream& in, const std::string& source_name);

 private:
  PupilRefinerGeometry geometry_;
  /// Per stage: feature_count x 2 (along u, along n), CV_64F holding float-representable values
  /// (the file stores float32).
  std::vector<cv::Mat> stages_;
};

/// The committed model: $RIGSENSE_PUPIL_MODEL when set, else pupil/pupil_refiner_fgnet.rsm in the
/// first of rigsense::model_search_dirs() that has it (trained on FG-NET subjects 001-050; see
/// models/pupil/README.md). Throws FileError naming what was tried.
std::string default_pupil_refiner_path();

}  // namespace rigsense::face
