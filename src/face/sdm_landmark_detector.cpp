// SdmLandmarkDetector (include/rigsense/face/landmark_detector.hpp): fitting and the model file.
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "committed_model.hpp"
#include "model_file.hpp"
#include "rigsense/face/landmark_detector.hpp"
#include "sdm_features.hpp"

namespace rigsense::face {

namespace {

void require_box(const cv::Rect& box) {
  require(box.width > 0 && box.height > 0, "box", "is empty (", box.width, "x", box.height, ")");
}

}  // namespace

FunctionLandmarkDetector::FunctionLandmarkDetector(Function function) : function_(std::move(function)) {
  require(bool(function_), "function", "is empty");
}

Landmarks FunctionLandmarkDetector::fit(const cv::Mat& image, const cv::Rect& box) const {
  require(!image.empty(), "image", "is empty");
  require_box(box);
  Landmarks out = function_(image, box);
  require(out.rows() == fgnet::num_points, "landmarks", "from the wrapped function must be (68, 2), got (",
          out.rows(), ", 2)");
  require(out.allFinite(), "landmarks", "from the wrapped function must be finite");
  return out;
}

Landmarks mean_shape_in_box(const SdmModel& model, const cv::Rect2d& box) {
  Landmarks out(model.mean_shape_box.rows(), 2);
  out.col(0) = box.x + box.width * model.mean_shape_box.col(0).array();
  out.col(1) = box.y + box.height * model.mean_shape_box.col(1).array();
  return out;
}

SdmLandmarkDetector::SdmLandmarkDetector(SdmModel model) : model_(std::move(model)) {
  const int n = fgnet::num_points;
  require(model_.mean_shape_ref.rows() == n && model_.mean_shape_box.rows() == n, "model",
          "mean shapes must have 68 points");
  require(model_.canvas_px >= 16 && model_.canvas_px <= 4096, "model",
          "canvas_px must be in [16, 4096], got ", model_.canvas_px);
  require(!model_.stages.empty(), "model", "has no stages");
  for (const auto& s : model_.stages) {
    const auto p = s.descriptor_basis.cols();
    require(s.cell_px >= 1 && s.cell_px <= 64, "model", "cell_px must be in [1, 64], got ", s.cell_px);
    require(s.descriptor_mean.size() == sdm::descriptor_size &&
                s.descriptor_basis.rows() == sdm::descriptor_size && p >= 1 && s.R.rows() == n * p &&
                s.R.cols() == 2 * n && s.b.size() == 2 * n,
            "model", "stage matrices have inconsistent sizes");
  }
}

Landmarks SdmLandmarkDetector::fit(const cv::Mat& image, const cv::Rect& box) const {
  const cv::Mat grey = sdm::grey_of(image, "image");
  require_box(box);
  return refine(grey, initial_shape(box));
}

Landmarks SdmLandmarkDetector::refine(const cv::Mat& image, const Landmarks& initial) const {
  const cv::Mat grey = sdm::grey_of(image, "image");
  require(initial.rows() == fgnet::num_points && initial.allFinite(), "initial",
          "must be a finite (68, 2) shape");
  const int n = fgnet::num_points;
  Landmarks shape = initial;
  sdm::ReferenceGradients gradients;
  std::vector<float> raw(size_t(n) * sdm::descriptor_size);
  for (const auto& stage : model_.stages) {
    const sdm::Similarity to_ref = sdm::fit_similarity(shape, model_.mean_shape_ref);
    gradients.compute(grey, to_ref, model_.canvas_px);
    const Landmarks shape_ref = to_ref.apply(shape);
    sdm::raw_descriptors(gradients, shape_ref, stage.cell_px, raw.data());
    const Eigen::VectorXf phi = sdm::project(stage, raw.data(), n);
    const Eigen::VectorXf step = stage.R.transpose() * phi + stage.b;  // reference-frame px
    const sdm::Similarity to_image = to_ref.inverse();
    for (int i = 0; i < n; ++i) {
      shape.row(i) =
          to_image.apply(shape_ref(i, 0) + step(2 * i), shape_ref(i, 1) + step(2 * i + 1)).transpose();
    }
  }
  return shape;
}

// --- model file: serial sections (model_file.hpp): a header, then one section per stage -----

namespace {
constexpr const char* magic = "rigsense-landmarks-sdm";

std::string shape_text(const Landmarks& shape) {
  std::string text;
  for (Eigen::Index i = 0; i < shape.size(); ++i) text += serial::exact(shape.data()[i]) + " ";
  return text;
}

Landmarks shape_from_text(const std::string& text, const std::string& path, const char* field) {
  std::istringstream in(text);
  Landmarks shape(fgnet::num_points, 2);
  for (Eigen::Index i = 0; i < shape.size(); ++i) {
    if (!(in >> shape.data()[i]))
      throw FileError(path + ": field '" + field + "' has fewer than 136 numbers");
  }
  return shape;
}

void read_floats(const std::string& blob, size_t& offset, float* out, size_t count, const std::string& path,
                 int stage) {
  if (offset + count * sizeof(float) > blob.size()) {
    throw FileError(path + ": stage " + std::to_string(stage) + " payload is shorter than its header says");
  }
  std::memcpy(out, blob.data() + offset, count * sizeof(float));
  offset += count * sizeof(float);
}
}  // namespace

void SdmLandmarkDetector::save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw FileError(path + ": cannot open for writing");
  std::ostringstream header;
  header << "format_version " << format_version << "\n"
         << "num_points " << fgnet::num_points << "\n"
         << "canvas_px " << model_.canvas_px << "\n"
         << "num_stages " << model_.stages.size() << "\n"
         << "mean_shape_ref " << shape_text(model_.mean_shape_ref) << "\n"
         << "mean_shape_box " << shape_text(model_.mean_shape_box) << "\n";
  std::string provenance = model_.provenance;
  for (char& c : provenance)
    if (c == '\n') c = ' ';
  header << "provenance " << provenance << "\n";
  serial::write_section(out, magic, header.str());
  for (size_t k = 0; k < model_.stages.size(); ++k) {
    const SdmStage& s = model_.stages[k];
    std::ostringstream head;
    head << s.cell_px << ' ' << s.descriptor_basis.cols() << ' ';
    std::string blob = head.str() + "\n";
    serial::append_floats(blob, s.descriptor_mean.data(), size_t(s.descriptor_mean.size()));
    serial::append_floats(blob, s.descriptor_basis.data(), size_t(s.descriptor_basis.size()));
    serial::append_floats(blob, s.R.data(), size_t(s.R.size()));
    serial::append_floats(blob, s.b.data(), size_t(s.b.size()));
    serial::write_section(out, "stage" + std::to_string(k), blob);
  }
  if (!out) throw FileError(path + ": write failed");
}

SdmLandmarkDetector SdmLandmarkDetector::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open");
  serial::Reader reader(in, path);
  const serial::KeyValues header = reader.key_values(magic);
  const long version = header.integer("format_version");
  if (version != format_version) {
    throw FileError(path + ": SDM model format version " + std::to_string(version) +
                    ", this build reads version " + std::to_string(format_version));
  }
  if (header.integer("num_points") != fgnet::num_points) throw FileError(path + ": num_points must be 68");
  SdmModel model;
  model.canvas_px = int(header.integer("canvas_px"));
  const long num_stages = header.integer("num_stages");
  if (num_stages < 1 || num_stages > 32) throw FileError(path + ": num_stages must be in [1, 32]");
  model.mean_shape_ref = shape_from_text(header.text("mean_shape_ref"), path, "mean_shape_ref");
  model.mean_shape_box = shape_from_text(header.text("mean_shape_box"), path, "mean_shape_box");
  if (header.has("provenance")) model.provenance = header.text("provenance");
  const int n = fgnet::num_points;
  for (long k = 0; k < num_stages; ++k) {
    const std::string blob = reader.section("stage" + std::to_string(k));
    const size_t newline = blob.find('\n');
    std::istringstream head(blob.substr(0, newline));
    SdmStage s;
    int dims = 0;
    if (newline == std::string::npos || !(head >> s.cell_px >> dims) || dims < 1 ||
        dims > sdm::descriptor_size) {
      throw FileError(path + ": stage " + std::to_string(k) + " has a bad header");
    }
    size_t offset = newline + 1;
    s.descriptor_mean.resize(sdm::descriptor_size);
    s.descriptor_basis.resize(sdm::descriptor_size, dims);
    s.R.resize(n * dims, 2 * n);
    s.b.resize(2 * n);
    read_floats(blob, offset, s.descriptor_mean.data(), size_t(s.descriptor_mean.size()), path, int(k));
    read_floats(blob, offset, s.descriptor_basis.data(), size_t(s.descriptor_basis.size()), path, int(k));
    read_floats(blob, offset, s.R.data(), size_t(s.R.size()), path, int(k));
    read_floats(blob, offset, s.b.data(), size_t(s.b.size()), path, int(k));
    if (offset != blob.size()) throw FileError(path + ": stage " + std::to_string(k) + " has trailing bytes");
    model.stages.push_back(std::move(s));
  }
  try {
    return SdmLandmarkDetector(std::move(model));
  } catch (const InvalidArgument& e) {
    throw FileError(path + ": " + e.what());
  }
}

std::string default_landmark_model_path() {
  return detail::committed_model_path("RIGSENSE_LANDMARK_MODEL", "landmarks/sdm_fgnet.rsm", "landmark model");
}

std::string turned_landmark_model_path() {
  return detail::committed_model_path("RIGSENSE_TURNED_LANDMARK_MODEL", "landmarks/sdm_fgnet_turned.rsm",
                                      "turned-face landmark model");
}

std::string landmark_model_path(const std::string& name_or_file) {
  if (name_or_file.empty() || name_or_file == "default") return default_landmark_model_path();
  if (name_or_file == "turned") return turned_landmark_model_path();
  return name_or_file;
}

}  // namespace rigsense::face
