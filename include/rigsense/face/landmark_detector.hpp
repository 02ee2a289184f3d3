#pragma once
// Facial landmarks from a face box: the LandmarkDetector interface, the Supervised Descent
// Method (Xiong and De la Torre, "Supervised Descent Method and its Applications to Face
// Alignment", CVPR 2013; report 001 ref [3]) behind it, and an adapter for landmarks computed
// elsewhere (an OpenCV Facemark model, Python).
//
// SDM: starting from the mean shape placed in the face box, each of K stages applies
//   x_{k+1} = x_k + R_k phi(x_k) + b_k
// where phi(x_k) stacks a SIFT-like descriptor (4x4 cells x 8 signed orientations, PCA-reduced)
// at every current point, computed in a "reference frame": the image warped by the similarity
// that best maps x_k onto the mean shape, so R_k learns one descent direction for every face
// size and in-plane rotation. Increments are predicted in that frame and mapped back.
// R_k, b_k: ridge regression over perturbed training initialisations,
//   min_{R,b} sum_i || dx_i - R phi_i - b ||^2 + lambda ||R||_F^2,   dx_i = x*_i - x_k,i.
//
// Shapes are (68, 2) pixels in the FG-NET order of landmarks.hpp.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rigsense/face/landmarks.hpp"

namespace rigsense::face {

/// Landmarks from an image and a face box (pixels, in that image).
class LandmarkDetector {
 public:
  virtual ~LandmarkDetector() = default;
  /// `image`: CV_8UC1 grey or CV_8UC3 BGR (CV_8UC4 BGRA also accepted). Throws InvalidArgument
  /// for an empty image or an empty box.
  virtual Landmarks fit(const cv::Mat& image, const cv::Rect& box) const = 0;
};

/// Wraps landmarks computed elsewhere (cv::face::Facemark::fit, a Python callable, a file) so
/// they plug in wherever a LandmarkDetector is taken. The callable's result is checked: it must
/// be (68, 2) and finite, else InvalidArgument.
class FunctionLandmarkDetector final : public LandmarkDetector {
 public:
  using Function = std::function<Landmarks(const cv::Mat& image, const cv::Rect& box)>;
  explicit FunctionLandmarkDetector(Function function);
  Landmarks fit(const cv::Mat& image, const cv::Rect& box) const override;

 private:
  Function function_;
};

/// One SDM stage: descriptor layout, descriptor PCA and the regressor.
struct SdmStage {
  int cell_px = 6;                   ///< HOG cell side in the reference frame (patch = 4 cells)
  Eigen::VectorXf descriptor_mean;   ///< 128: mean of the raw point descriptors
  Eigen::MatrixXf descriptor_basis;  ///< 128 x P: PCA basis of the point descriptors
  Eigen::MatrixXf R;                 ///< (68 P) x 136: descent directions (reference-frame px)
  Eigen::VectorXf b;                 ///< 136: bias (reference-frame px)
};

/// Everything SdmLandmarkDetector needs at run time.
struct SdmModel {
  Landmarks mean_shape_ref;  ///< (68, 2) mean shape in the reference frame, pixels
  Landmarks mean_shape_box;  ///< (68, 2) mean shape in unit-box coordinates ((u - x) / w, (v - y) / h)
  int canvas_px = 0;         ///< side of the square reference frame
  std::vector<SdmStage> stages;
  std::string provenance;  ///< free text: data, command, date
};

/// The mean shape placed in `box` (the baseline, and SDM's initialisation).
Landmarks mean_shape_in_box(const SdmModel& model, const cv::Rect2d& box);

class SdmLandmarkDetector final : public LandmarkDetector {
 public:
  static constexpr int format_version = 1;

  explicit SdmLandmarkDetector(SdmModel model);

  /// Reads a model file; throws FileError naming the file and what is wrong (missing, not a
  /// rigsense SDM model, another format version, truncated or corrupt).
  static SdmLandmarkDetector load(const std::string& path);
  /// Writes the model; throws FileError naming the file when it cannot.
  void save(const std::string& path) const;

  Landmarks fit(const cv::Mat& image, const cv::Rect& box) const override;
  /// Runs the cascade from a given shape (e.g. the previous frame's: SDM tracking).
  Landmarks refine(const cv::Mat& image, const Landmarks& initial) const;
  /// The stage-0 shape for `box`: the mean shape in the box.
  Landmarks initial_shape(const cv::Rect& box) const { return mean_shape_in_box(model_, box); }

  const SdmModel& model() const { return model_; }

 private:
  SdmModel model_;
};

/// The committed model: $RIGSENSE_LANDMARK_MODEL when set, else landmarks/sdm_fgnet.rsm in the
/// first of rigsense::model_search_dirs() that has it ($RIGSENSE_MODEL_DIR, the installed models,
/// the source tree's models/). Throws FileError naming what was tried.
std::string default_landmark_model_path();
/// The committed model trained with synthetic turned faces added (FG-NET 001-050 as they are and
/// turned by ±15 and ±30 deg of yaw; models/landmarks/README.md): $RIGSENSE_TURNED_LANDMARK_MODEL
/// when set, else models/landmarks/sdm_fgnet_turned.rsm. For cameras that see the face from the
/// side: it halves a turned face's yaw less than the default model (slope 0.71 against 0.56 on the
/// simulator's face), but its head pitch no longer cancels the pupils' place above the eye
/// corners, so uncalibrated eq 3-4 gaze is worse with it (docs/face-frontend.md, "Turned faces").
std::string turned_landmark_model_path();
/// What a landmark_model setting names: "" or "default" -> default_landmark_model_path(),
/// "turned" -> turned_landmark_model_path(), anything else is taken as a model file as it is.
std::string landmark_model_path(const std::string& name_or_file);

// --- training --------------------------------------------------------------------------------

struct SdmTrainingSample {
  cv::Mat grey;     ///< CV_8UC1
  Landmarks truth;  ///< (68, 2)
  cv::Rect box;     ///< the face detector's box on this image
};

struct SdmTrainingOptions {
  std::vector<int> cell_px = {8, 7, 6, 5, 4};  ///< one entry per stage (coarse to fine)
  int descriptor_dims = 24;                    ///< PCA dimensions kept per point descriptor
  double ridge = 3.0;                          ///< lambda as a fraction of trace(X^T X) / D
  int perturbations = 10;                      ///< initialisations per image (the first unperturbed)
  bool mirror = true;                          ///< also train on every image flipped left-right
  double scale_sigma = 0.07;                   ///< box jitter: relative scale
  double shift_sigma = 0.05;                   ///< box jitter: translation / box side
  double rotation_sigma_rad = 0.08;            ///< jitter: in-plane rotation about the box centre
  double reference_iod_px = 40;                ///< pupil distance of the mean shape in the reference frame
  unsigned seed = 4;
  void check() const;
};

/// Per-stage training error: mean NME over all training initialisations after that stage
/// (entry 0: the initialisation).
struct SdmTrainingReport {
  std::vector<double> mean_nme;
};

/// Learns the cascade from samples (ridge regression via Eigen's LDLT).
SdmModel train_sdm(const std::vector<SdmTrainingSample>& samples, const SdmTrainingOptions& options,
                   SdmTrainingReport* report = nullptr);

}  // namespace rigsense::face
