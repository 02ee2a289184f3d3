// The learned pupil refinement (include/rigsense/face/pupil_refiner.hpp).
#include "rigsense/face/pupil_refiner.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "committed_model.hpp"
#include "model_file.hpp"
#include "rigsense/core/errors.hpp"

namespace rigsense::face {

namespace {

constexpr const char* kHeaderSection = "rigsense-pupil-refiner 1";

/// The eye's frame: u along the corner line (outer -> inner), n across it pointing down the image.
struct EyeFrame {
  double corner_distance_px;
  cv::Point2d u, n;
};

EyeFrame eye_frame(const cv::Point2d& outer_px, const cv::Point2d& inner_px) {
  require(std::isfinite(outer_px.x) && std::isfinite(outer_px.y) && std::isfinite(inner_px.x) &&
              std::isfinite(inner_px.y),
          "corners", "must be finite");
  const cv::Point2d d = inner_px - outer_px;
  const double length = std::hypot(d.x, d.y);
  require(length >= 2.0, "corners", "are ", length, " px apart; at least 2 px needed");
  EyeFrame frame{length, d / length, cv::Point2d(-d.y / length, d.x / length)};
  if (frame.n.y < 0) frame.n = -frame.n;  // mirror the image-right eye instead of turning it
  return frame;
}

/// The HOG window: the central part of the patch whose sides are whole numbers of blocks.
cv::Size hog_window(const PupilRefinerGeometry& g) {
  const int block = 2 * g.hog_cell_px;
  return {(g.patch_width_px / block) * block, (g.patch_height_px / block) * block};
}

cv::HOGDescriptor hog_for(const PupilRefinerGeometry& g) {
  const int cell = g.hog_cell_px;
  return cv::HOGDescriptor(hog_window(g), cv::Size(2 * cell, 2 * cell), cv::Size(cell, cell),
                           cv::Size(cell, cell), 9);
}

/// The patch of the normalised frame centred on `centre_px`.
cv::Mat eye_patch(const cv::Mat& gray, const EyeFrame& frame, const cv::Point2d& centre_px,
                  const PupilRefinerGeometry& g) {
  const double s = frame.corner_distance_px / g.corner_distance_px;
  const double half_w = 0.5 * g.patch_width_px, half_h = 0.5 * g.patch_height_px;
  // patch (x, y) -> image centre + s ((x - W/2) u + (y - H/2) n)
  const cv::Matx23d patch_to_image(
      s * frame.u.x, s * frame.n.x, centre_px.x - s * (half_w * frame.u.x + half_h * frame.n.x),
      s * frame.u.y, s * frame.n.y, centre_px.y - s * (half_w * frame.u.y + half_h * frame.n.y));
  cv::Mat patch;
  cv::warpAffine(gray, patch, patch_to_image, cv::Size(g.patch_width_px, g.patch_height_px),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  return patch;
}

/// phi: HOG, normalised grey levels, 1 (one row, CV_64F, into `row`).
void features(const cv::Mat& patch, const PupilRefinerGeometry& g, const cv::HOGDescriptor& hog,
              double* row) {
  const cv::Size window = hog_window(g);
  const cv::Mat crop = patch(cv::Rect((patch.cols - window.width) / 2, (patch.rows - window.height) / 2,
                                      window.width, window.height))
                           .clone();
  std::vector<float> hog_values;
  hog.compute(crop, hog_values);
  cv::Mat grey;
  patch.convertTo(grey, CV_32F);
  cv::Scalar mean, sd;
  cv::meanStdDev(grey, mean, sd);
  grey = (grey - mean[0]) / (sd[0] + 1e-3);
  cv::Mat small;
  cv::resize(grey, small, cv::Size(g.intensity_width_px, g.intensity_height_px), 0, 0, cv::INTER_AREA);
  size_t k = 0;
  for (float v : hog_values) row[k++] = v;
  for (int y = 0; y < small.rows; ++y)
    for (int x = 0; x < small.cols; ++x) row[k++] = small.at<float>(y, x);
  row[k] = 1.0;
}

/// The stage's move of a centre, in image pixels (clamped to the geometry's maximum). `weights`:
/// feature_count x 2, CV_64F.
cv::Point2d stage_shift(const cv::Mat& weights, const cv::Mat& feature_row, const EyeFrame& frame,
                        const PupilRefinerGeometry& g) {
  const cv::Mat local = feature_row * weights;  // 1 x 2, normalised px
  cv::Point2d q(local.at<double>(0, 0), local.at<double>(0, 1));
  const double limit = g.max_shift_per_corner_distance * g.corner_distance_px, norm = std::hypot(q.x, q.y);
  if (norm > limit) q *= limit / norm;
  return (q.x * frame.u + q.y * frame.n) * (frame.corner_distance_px / g.corner_distance_px);
}

void require_gray(const cv::Mat& gray, const char* what) {
  require(!gray.empty() && gray.type() == CV_8UC1, what, "must be a non-empty CV_8UC1 image");
}

void require_finite(const cv::Point2d& p, const char* what) {
  require(std::isfinite(p.x) && std::isfinite(p.y), what, "must be finite");
}

}  // namespace

void PupilRefinerGeometry::check() const {
  require(std::isfinite(corner_distance_px) && corner_distance_px >= 8, "corner_distance_px",
          "must be >= 8, got ", corner_distance_px);
  require(hog_cell_px >= 2 && hog_cell_px <= 16, "hog_cell_px", "must be in [2, 16], got ", hog_cell_px);
  require(patch_width_px >= 2 * hog_cell_px && patch_width_px <= 256, "patch_width_px",
          "must be in [2 hog_cell_px, 256], got ", patch_width_px);
  require(patch_height_px >= 2 * hog_cell_px && patch_height_px <= 256, "patch_height_px",
          "must be in [2 hog_cell_px, 256], got ", patch_height_px);
  require(intensity_width_px >= 1 && intensity_width_px <= patch_width_px, "intensity_width_px",
          "must be in [1, patch_width_px], got ", intensity_width_px);
  require(intensity_height_px >= 1 && intensity_height_px <= patch_height_px, "intensity_height_px",
          "must be in [1, patch_height_px], got ", intensity_height_px);
  require(std::isfinite(max_shift_per_corner_distance) && max_shift_per_corner_distance > 0,
          "max_shift_per_corner_distance", "must be > 0, got ", max_shift_per_corner_distance);
}

int PupilRefinerGeometry::feature_count() const {
  return int(hog_for(*this).getDescriptorSize()) + intensity_width_px * intensity_height_px + 1;
}

void PupilRefinerTrainingOptions::check() const {
  geometry.check();
  require(stages >= 1 && stages <= 10, "stages", "must be in [1, 10], got ", stages);
  require(starts_per_eye >= 1 && starts_per_eye <= 50, "starts_per_eye", "must be in [1, 50], got ",
          starts_per_eye);
  require(std::isfinite(start_jitter_px) && start_jitter_px >= 0, "start_jitter_px", "must be >= 0, got ",
          start_jitter_px);
  require(std::isfinite(ridge) && ridge > 0, "ridge", "must be > 0, got ", ridge);
}

PupilRefiner PupilRefiner::train(const std::vector<PupilTrainingEye>& eyes,
                                 const PupilRefinerTrainingOptions& options) {
  options.check();
  require(!eyes.empty(), "eyes", "no training eyes");
  const PupilRefinerGeometry& g = options.geometry;
  std::vector<EyeFrame> frames;
  std::vector<cv::Point2d> current;
  for (const PupilTrainingEye& eye : eyes) {
    require_gray(eye.gray, "eyes.gray");
    require_finite(eye.start_px, "eyes.start_px");
    require_finite(eye.truth_px, "eyes.truth_px");
    frames.push_back(eye_frame(eye.outer_px, eye.inner_px));
    current.push_back(eye.start_px);
  }
  const cv::HOGDescriptor hog = hog_for(g);
  const int feature_count = g.feature_count();
  std::mt19937 random(options.seed);
  std::normal_distribution<double> jitter(0.0, options.start_jitter_px);

  PupilRefiner model;
  model.geometry_ = g;
  const int rows = int(eyes.size()) * options.starts_per_eye;
  cv::Mat x(rows, feature_count, CV_64F), y(rows, 2, CV_64F), row(1, feature_count, CV_64F);
  for (int stage = 0; stage < options.stages; ++stage) {
    int r = 0;
    for (size_t i = 0; i < eyes.size(); ++i) {
      const EyeFrame& f = frames[i];
      const double to_image = f.corner_distance_px / g.corner_distance_px;
      for (int j = 0; j < options.starts_per_eye; ++j, ++r) {
        cv::Point2d start = current[i];
        if (j > 0) start += (jitter(random) * f.u + jitter(random) * f.n) * to_image;
        features(eye_patch(eyes[i].gray, f, start, g), g, hog, x.ptr<double>(r));
        const cv::Point2d d = (eyes[i].truth_px - start) / to_image;
        y.at<double>(r, 0) = d.dot(f.u);
        y.at<double>(r, 1) = d.dot(f.n);
      }
    }
    cv::Mat gram, cross, weights;
    cv::mulTransposed(x, gram, true);
    cv::gemm(x, y, 1.0, cv::noArray(), 0.0, cross, cv::GEMM_1_T);
    gram += cv::Mat::eye(feature_count, feature_count, CV_64F) * (options.ridge * rows / 100.0);
    cv::solve(gram, cross, weights, cv::DECOMP_CHOLESKY);
    // Rounded to float, as saved (float to double is exact), so a loaded model refines to the bit.
    cv::Mat weights_32;
    weights.convertTo(weights_32, CV_32F);
    weights_32.convertTo(weights, CV_64F);
    model.stages_.push_back(weights);
    for (size_t i = 0; i < eyes.size(); ++i) {
      features(eye_patch(eyes[i].gray, frames[i], current[i], g), g, hog, row.ptr<double>());
      current[i] += stage_shift(weights, row, frames[i], g);
    }
  }
  return model;
}

cv::Point2d PupilRefiner::refine(const cv::Mat& gray, const cv::Point2d& outer_px,
                                 const cv::Point2d& inner_px, const cv::Point2d& start_px) const {
  require(trained(), "refiner", "is not trained");
  require_gray(gray, "gray");
  require_finite(start_px, "start");
  const EyeFrame frame = eye_frame(outer_px, inner_px);
  const cv::HOGDescriptor hog = hog_for(geometry_);
  cv::Mat row(1, stages_.front().rows, CV_64F);
  cv::Point2d centre = start_px;
  for (const cv::Mat& weights : stages_) {
    features(eye_patch(gray, frame, centre, geometry_), geometry_, hog, row.ptr<double>());
    centre += stage_shift(weights, row, frame, geometry_);
  }
  return centre;
}

void PupilRefiner::write(std::ostream& out) const {
  require(trained(), "refiner", "is not trained; nothing to save");
  const PupilRefinerGeometry& g = geometry_;
  std::ostringstream header;
  header << "corner_distance_px " << serial::exact(g.corner_distance_px) << "\n"
         << "patch_width_px " << g.patch_width_px << "\n"
         << "patch_height_px " << g.patch_height_px << "\n"
         << "hog_cell_px " << g.hog_cell_px << "\n"
         << "intensity_width_px " << g.intensity_width_px << "\n"
         << "intensity_height_px " << g.intensity_height_px << "\n"
         << "max_shift_per_corner_distance " << serial::exact(g.max_shift_per_corner_distance) << "\n"
         << "stages " << stages_.size() << "\n"
         << "features " << g.feature_count() << "\n";
  std::string blob;
  for (const cv::Mat& weights : stages_) {
    cv::Mat weights_32;
    weights.convertTo(weights_32, CV_32F);  // exact: the values were rounded to float in training
    serial::append_floats(blob, weights_32.ptr<float>(), weights_32.total());
  }
  serial::write_section(out, kHeaderSection, header.str());
  serial::write_section(out, "weights", blob);
}

PupilRefiner PupilRefiner::read(std::istream& in, const std::string& source_name) {
  serial::Reader reader(in, source_name);
  const serial::KeyValues header = reader.key_values(kHeaderSection);
  const std::string blob = reader.section("weights");
  PupilRefiner model;
  PupilRefinerGeometry& g = model.geometry_;
  g.corner_distance_px = header.number("corner_distance_px");
  g.patch_width_px = int(header.integer("patch_width_px"));
  g.patch_height_px = int(header.integer("patch_height_px"));
  g.hog_cell_px = int(header.integer("hog_cell_px"));
  g.intensity_width_px = int(header.integer("intensity_width_px"));
  g.intensity_height_px = int(header.integer("intensity_height_px"));
  g.max_shift_per_corner_distance = header.number("max_shift_per_corner_distance");
  try {
    g.check();
  } catch (const InvalidArgument& e) {
    throw FileError(source_name + ": bad pupil refiner geometry: " + e.what());
  }
  const long stages = header.integer("stages"), count = header.integer("features");
  if (stages < 1 || stages > 10 || count != g.feature_count() ||
      blob.size() != size_t(stages) * size_t(count) * 2 * sizeof(float)) {
    throw FileError(source_name + ": pupil refiner weights do not match their header");
  }
  for (long k = 0; k < stages; ++k) {
    cv::Mat weights(int(count), 2, CV_32F);
    std::memcpy(weights.ptr<float>(), blob.data() + size_t(k) * weights.total() * sizeof(float),
                weights.total() * sizeof(float));
    if (!cv::checkRange(weights)) throw FileError(source_name + ": pupil refiner weights are not finite");
    model.stages_.emplace_back();
    weights.convertTo(model.stages_.back(), CV_64F);
  }
  return model;
}

void PupilRefiner::save(const std::string& path) const {
  serial::save_model_file(path, [&](std::ostream& out) { write(out); });
}

PupilRefiner PupilRefiner::load(const std::string& path) {
  return serial::load_model_file(path, &PupilRefiner::read);
}

std::string default_pupil_refiner_path() {
  return detail::committed_model_path("RIGSENSE_PUPIL_MODEL", "pupil/pupil_refiner_fgnet.rsm",
                                      "pupil refiner model");
}

}  // namespace rigsense::face
