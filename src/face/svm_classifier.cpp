// libsvm behind SvmClassifier (include/rigsense/face/svm_classifier.hpp): kernels computed here
// and handed to libsvm as PRECOMPUTED, so training and prediction share one path.
#include "rigsense/face/svm_classifier.hpp"

#include <libsvm/svm.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "feature_rows.hpp"
#include "model_file.hpp"
#include "rigsense/face/cross_validation.hpp"
#include "rigsense/face/histogram_distance.hpp"

namespace rigsense::face {

SvmKernel svm_kernel_from_name(const std::string& name, const char* argument) {
  if (name == "linear") return SvmKernel::linear;
  if (name == "rbf") return SvmKernel::rbf;
  if (name == "chi2") return SvmKernel::chi2;
  throw InvalidArgument(rigsense::detail::concat(argument, ": unknown kernel '", name,
                                                 "' (expected 'linear', 'rbf' or 'chi2')"));
}

const char* svm_kernel_name(SvmKernel kernel) {
  switch (kernel) {
    case SvmKernel::linear:
      return "linear";
    case SvmKernel::rbf:
      return "rbf";
    case SvmKernel::chi2:
      return "chi2";
  }
  return "?";
}

namespace {
using RowMatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void silence_libsvm() {
  static std::once_flag once;
  std::call_once(once, [] { svm_set_print_string_function([](const char*) {}); });
}

Eigen::Map<const RowMatrixF> as_eigen(const cv::Mat& m) {
  RIGSENSE_ASSERT(m.type() == CV_32F && m.isContinuous());
  return Eigen::Map<const RowMatrixF>(m.ptr<float>(), m.rows, m.cols);
}

/// K(a_i, b_j) for all rows: a is n x D, b is m x D -> n x m.
RowMatrixD kernel_matrix(SvmKernel kernel, double gamma, const cv::Mat& a, const cv::Mat& b) {
  const auto A = as_eigen(a);
  const auto B = as_eigen(b);
  RowMatrixD K(a.rows, b.rows);
  switch (kernel) {
    case SvmKernel::linear:
      K = (A * B.transpose()).cast<double>();
      break;
    case SvmKernel::rbf: {
      const Eigen::VectorXd a2 = A.cast<double>().rowwise().squaredNorm();
      const Eigen::VectorXd b2 = B.cast<double>().rowwise().squaredNorm();
      K = (A * B.transpose()).cast<double>();
      for (int i = 0; i < K.rows(); ++i) {
        for (int j = 0; j < K.cols(); ++j)
          K(i, j) = std::exp(-gamma * std::max(0.0, a2[i] + b2[j] - 2 * K(i, j)));
      }
      break;
    }
    case SvmKernel::chi2:
      for (int i = 0; i < a.rows; ++i) {
        for (int j = 0; j < b.rows; ++j) {
          K(i, j) = std::exp(-gamma * chi_square_distance(a.ptr<float>(i), b.ptr<float>(j), size_t(a.cols)));
        }
      }
      break;
  }
  return K;
}

/// Mean chi2 distance over distinct pairs (the automatic chi2 gamma is its inverse).
double mean_chi_square(const cv::Mat& x) {
  double sum = 0;
  long pairs = 0;
  for (int i = 0; i < x.rows; ++i) {
    for (int j = i + 1; j < x.rows; ++j, ++pairs)
      sum += chi_square_distance(x.ptr<float>(i), x.ptr<float>(j), size_t(x.cols));
  }
  return pairs > 0 ? sum / double(pairs) : 0.0;
}

}  // namespace

struct SvmClassifier::Model {
  svm_model* svm = nullptr;
  std::vector<svm_node> sv_nodes;  // for a trained model: {0, serial}, {-1, 0} per support vector
  cv::Mat sv_features;             // nSV x D CV_32F, scaled
  int max_serial = 0;
  std::vector<float> scale_min, scale_inverse_range;  // empty unless min_max
  std::vector<int> classes;                           // sorted
  std::vector<int> libsvm_to_sorted;                  // column of libsvm's class k in `classes`
  double gamma = 0;
  int feature_count = 0;

  Model() = default;
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
  ~Model() {
    if (svm) svm_free_and_destroy_model(&svm);
  }

  void index_classes() {
    classes.assign(svm->label, svm->label + svm->nr_class);
    std::sort(classes.begin(), classes.end());
    libsvm_to_sorted.resize(svm->nr_class);
    for (int k = 0; k < svm->nr_class; ++k) {
      libsvm_to_sorted[k] =
          int(std::lower_bound(classes.begin(), classes.end(), svm->label[k]) - classes.begin());
    }
    max_serial = 0;
    for (int k = 0; k < svm->l; ++k) max_serial = std::max(max_serial, int(svm->SV[k][0].value));
  }

  cv::Mat scaled(const cv::Mat& x, SvmKernel kernel) const {
    if (scale_min.empty()) return x;
    cv::Mat out(x.size(), CV_32F);
    for (int i = 0; i < x.rows; ++i) {
      const float* in = x.ptr<float>(i);
      float* o = out.ptr<float>(i);
      for (int j = 0; j < x.cols; ++j) {
        o[j] = (in[j] - scale_min[j]) * scale_inverse_range[j];
        if (kernel == SvmKernel::chi2)
          o[j] = std::max(o[j], 0.0f);  // test values may fall below the training minimum
      }
    }
    return out;
  }

  /// K(x_i, SV_k) for every row of `features` (checked against the trained width, then scaled).
  RowMatrixD kernel_rows(const cv::Mat& features, SvmKernel kernel) const {
    const bool needs_non_negative = kernel == SvmKernel::chi2 && scale_min.empty();
    const cv::Mat x = scaled(detail::float_feature_rows(features, "features", feature_count,
                                                        needs_non_negative ? "the chi2 kernel" : nullptr),
                             kernel);
    return kernel_matrix(kernel, gamma, x, sv_features);
  }

  /// libsvm's precomputed test row: node[serial].value = K(x, SV with that serial).
  void fill_nodes(const double* kernel_row, std::vector<svm_node>& nodes) const {
    nodes.assign(size_t(max_serial) + 2, svm_node{0, 0.0});
    for (int k = 0; k < svm->l; ++k) {
      const int serial = int(svm->SV[k][0].value);
      nodes[serial] = svm_node{serial, kernel_row[k]};
    }
    nodes[size_t(max_serial) + 1].index = -1;
  }
};

SvmClassifier::SvmClassifier(const SvmOptions& options) : options_(options) { options_.check(); }
SvmClassifier::~SvmClassifier() = default;
SvmClassifier::SvmClassifier(SvmClassifier&&) noexcept = default;
SvmClassifier& SvmClassifier::operator=(SvmClassifier&&) noexcept = default;

bool SvmClassifier::trained() const { return model_ != nullptr; }
const SvmOptions& SvmClassifier::options() const { return options_; }
double SvmClassifier::gamma() const { return model_ ? model_->gamma : options_.gamma; }
int SvmClassifier::feature_count() const { return model_ ? model_->feature_count : 0; }
int SvmClassifier::support_vector_count() const { return model_ ? model_->svm->l : 0; }
const std::vector<int>& SvmClassifier::classes() const {
  static const std::vector<int> none;
  return model_ ? model_->classes : none;
}

void SvmClassifier::train(const cv::Mat& features, const std::vector<int>& labels) {
  silence_libsvm();
  const bool chi2 = options_.kernel == SvmKernel::chi2;
  cv::Mat x = detail::float_feature_rows(features, "features", -1, chi2 ? "the chi2 kernel" : nullptr);
  require(int(labels.size()) == x.rows, "labels", "has ", labels.size(), " entries for ", x.rows,
          " feature rows");
  std::vector<int> distinct = labels;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  require(distinct.size() >= 2, "labels", "training needs at least two classes, got ", distinct.size(),
          distinct.empty() ? "" : rigsense::detail::concat(" (all samples are ", distinct.front(), ")"));

  auto model = std::make_unique<Model>();
  model->feature_count = x.cols;
  if (options_.scaling == FeatureScaling::min_max) {
    model->scale_min.resize(x.cols);
    model->scale_inverse_range.resize(x.cols);
    for (int j = 0; j < x.cols; ++j) {
      double lo = 0, hi = 0;
      cv::minMaxLoc(x.col(j), &lo, &hi);
      model->scale_min[j] = float(lo);
      model->scale_inverse_range[j] = hi > lo ? float(1.0 / (hi - lo)) : 0.0f;
    }
    x = model->scaled(x, options_.kernel);
  }
  model->gamma = options_.gamma;
  if (model->gamma == 0 && options_.kernel == SvmKernel::rbf) {
    cv::Scalar mean, stddev;
    cv::meanStdDev(x, mean, stddev);
    const double variance = stddev[0] * stddev[0];
    model->gamma = variance > 0 ? 1.0 / (x.cols * variance) : 1.0;
  } else if (model->gamma == 0 && chi2) {
    const double mean = mean_chi_square(x);
    model->gamma = mean > 0 ? 1.0 / mean : 1.0;
  }

  const int n = x.rows;
  const RowMatrixD gram = kernel_matrix(options_.kernel, model->gamma, x, x);
  std::vector<svm_node> x_space(size_t(n) * (n + 2));
  std::vector<svm_node*> rows(n);
  std::vector<double> y(n);
  for (int i = 0; i < n; ++i) {
    svm_node* row = &x_space[size_t(i) * (n + 2)];
    row[0] = {0, double(i + 1)};  // the sample's serial number, 1-based
    for (int j = 0; j < n; ++j) row[j + 1] = {j + 1, gram(i, j)};
    row[n + 1] = {-1, 0.0};
    rows[i] = row;
    y[i] = labels[i];
  }
  svm_problem problem{n, y.data(), rows.data()};
  svm_parameter parameter{};
  parameter.svm_type = C_SVC;
  parameter.kernel_type = PRECOMPUTED;
  parameter.C = options_.C;
  parameter.eps = options_.tolerance;
  parameter.cache_size = options_.cache_mb;
  parameter.shrinking = 1;
  parameter.probability = options_.probability ? 1 : 0;
  if (const char* error = svm_check_parameter(&problem, &parameter)) {
    throw InvalidArgument(rigsense::detail::concat("svm options: libsvm rejected the parameters: ", error));
  }
  std::srand(options_.seed);  // libsvm's probability CV shuffles with rand()
  model->svm = svm_train(&problem, &parameter);

  // Keep only the support vectors: their features, and small node rows holding their serials
  // (libsvm's own rows point into x_space, which goes out of scope here).
  const int n_sv = model->svm->l;
  model->sv_features.create(n_sv, x.cols, CV_32F);
  model->sv_nodes.resize(size_t(n_sv) * 2);
  for (int k = 0; k < n_sv; ++k) {
    const int serial = int(model->svm->SV[k][0].value);
    x.row(serial - 1).copyTo(model->sv_features.row(k));
    model->sv_nodes[2 * k] = {0, double(serial)};
    model->sv_nodes[2 * k + 1] = {-1, 0.0};
    model->svm->SV[k] = &model->sv_nodes[2 * k];
  }
  model->index_classes();
  model_ = std::move(model);
}

std::vector<int> SvmClassifier::predict(const cv::Mat& features) const {
  require(trained(), "classifier", "is not trained");
  const RowMatrixD K = model_->kernel_rows(features, options_.kernel);
  std::vector<int> out(K.rows());
  std::vector<svm_node> nodes;
  for (int i = 0; i < int(K.rows()); ++i) {
    model_->fill_nodes(K.row(i).data(), nodes);
    out[i] = int(svm_predict(model_->svm, nodes.data()));
  }
  return out;
}

int SvmClassifier::predict(const float* sample) const {
  require(trained(), "classifier", "is not trained");
  return predict(cv::Mat(1, model_->feature_count, CV_32F, const_cast<float*>(sample)))[0];
}

cv::Mat SvmClassifier::predict_probability(const cv::Mat& features) const {
  require(trained(), "classifier", "is not trained");
  require(svm_check_probability_model(model_->svm) != 0, "classifier",
          "was trained with probability = false; retrain with probability = true");
  const RowMatrixD K = model_->kernel_rows(features, options_.kernel);
  const int n_classes = model_->svm->nr_class;
  cv::Mat out(int(K.rows()), n_classes, CV_64F);
  std::vector<svm_node> nodes;
  std::vector<double> libsvm_order(n_classes);
  for (int i = 0; i < int(K.rows()); ++i) {
    model_->fill_nodes(K.row(i).data(), nodes);
    svm_predict_probability(model_->svm, nodes.data(), libsvm_order.data());
    for (int k = 0; k < n_classes; ++k) out.at<double>(i, model_->libsvm_to_sorted[k]) = libsvm_order[k];
  }
  return out;
}

std::vector<double> SvmClassifier::predict_probability(const float* sample) const {
  require(trained(), "classifier", "is not trained");
  const cv::Mat p =
      predict_probability(cv::Mat(1, model_->feature_count, CV_32F, const_cast<float*>(sample)));
  return std::vector<double>(p.ptr<double>(), p.ptr<double>() + p.cols);
}

// --- persistence -----------------------------------------------------------------------------

void SvmClassifier::write(std::ostream& out) const {
  require(trained(), "classifier", "is not trained; nothing to save");
  std::ostringstream header;
  header << "kernel " << svm_kernel_name(options_.kernel) << "\n"
         << "C " << serial::exact(options_.C) << "\n"
         << "gamma_option " << serial::exact(options_.gamma) << "\n"
         << "gamma " << serial::exact(model_->gamma) << "\n"
         << "probability " << int(options_.probability) << "\n"
         << "scaling " << (options_.scaling == FeatureScaling::min_max ? "min_max" : "none") << "\n"
         << "tolerance " << serial::exact(options_.tolerance) << "\n"
         << "cache_mb " << serial::exact(options_.cache_mb) << "\n"
         << "seed " << options_.seed << "\n"
         << "features " << model_->feature_count << "\n"
         << "support_vectors " << model_->svm->l << "\n";
  std::string blob;
  serial::append_floats(blob, model_->scale_min);
  serial::append_floats(blob, model_->scale_inverse_range);
  serial::append_floats(blob, model_->sv_features.ptr<float>(), model_->sv_features.total());
  // libsvm writes only to a file; it goes through a private temporary one.
  serial::TemporaryFile temporary("rigsense-svm");
  require(svm_save_model(temporary.path().c_str(), model_->svm) == 0, "path", "libsvm could not write ",
          temporary.path());
  const std::string libsvm_text = serial::read_whole_file(temporary.path());
  serial::write_section(out, "rigsense-svm 1", header.str());
  serial::write_section(out, "arrays", blob);
  serial::write_section(out, "libsvm", libsvm_text);
}

SvmClassifier SvmClassifier::read(std::istream& in, const std::string& source_name) {
  silence_libsvm();
  serial::Reader reader(in, source_name);
  const serial::KeyValues header = reader.key_values("rigsense-svm 1");
  const std::string blob = reader.section("arrays");
  const std::string libsvm_text = reader.section("libsvm");

  SvmOptions options;
  try {
    options.kernel = svm_kernel_from_name(header.text("kernel"));
    options.C = header.number("C");
    options.gamma = header.number("gamma_option");
    options.probability = header.integer("probability") != 0;
    const std::string scaling = header.text("scaling");
    require(scaling == "none" || scaling == "min_max", "scaling", "unknown value ", scaling);
    options.scaling = scaling == "min_max" ? FeatureScaling::min_max : FeatureScaling::none;
    options.tolerance = header.number("tolerance");
    options.cache_mb = header.number("cache_mb");
    options.seed = uint32_t(header.integer("seed"));
    options.check();
  } catch (const InvalidArgument& e) {
    throw FileError(source_name + ": bad SVM header: " + e.what());
  }
  const long feature_count = header.integer("features"), n_sv = header.integer("support_vectors");
  if (feature_count <= 0 || n_sv <= 0 || feature_count > (1 << 24) || n_sv > (1 << 24)) {
    throw FileError(source_name + ": bad SVM header: implausible sizes");
  }
  const size_t scale_count = options.scaling == FeatureScaling::min_max ? size_t(feature_count) : 0;
  const size_t expected_floats = 2 * scale_count + size_t(feature_count) * size_t(n_sv);
  if (blob.size() != expected_floats * sizeof(float)) {
    throw FileError(source_name + ": SVM arrays have " + std::to_string(blob.size()) + " bytes, expected " +
                    std::to_string(expected_floats * sizeof(float)));
  }

  auto model = std::make_unique<Model>();
  model->feature_count = int(feature_count);
  model->gamma = header.number("gamma");
  const float* floats = reinterpret_cast<const float*>(blob.data());
  model->scale_min.assign(floats, floats + scale_count);
  model->scale_inverse_range.assign(floats + scale_count, floats + 2 * scale_count);
  model->sv_features.create(int(n_sv), int(feature_count), CV_32F);
  std::memcpy(model->sv_features.ptr<float>(), floats + 2 * scale_count,
              size_t(feature_count) * n_sv * sizeof(float));

  serial::TemporaryFile temporary("rigsense-svm");
  serial::write_whole_file(temporary.path(), libsvm_text);
  model->svm = svm_load_model(temporary.path().c_str());
  if (!model->svm) throw FileError(source_name + ": libsvm could not parse the embedded model");
  if (model->svm->param.svm_type != C_SVC || model->svm->param.kernel_type != PRECOMPUTED ||
      model->svm->l != n_sv || model->svm->nr_class < 2) {
    throw FileError(source_name + ": the embedded libsvm model does not match its header");
  }
  for (int k = 0; k < model->svm->l; ++k) {
    const double serial = model->svm->SV[k][0].value;
    if (!(serial >= 1 && serial < double(1 << 30)) || model->svm->SV[k][0].index != 0) {
      throw FileError(source_name + ": the embedded libsvm model has a bad support-vector serial");
    }
  }
  model->index_classes();
  SvmClassifier out(options);
  out.model_ = std::move(model);
  return out;
}

void SvmClassifier::save(const std::string& path) const {
  require(trained(), "classifier", "is not trained; nothing to save");
  serial::save_model_file(path, [&](std::ostream& out) { write(out); });
}

SvmClassifier SvmClassifier::load(const std::string& path) {
  return serial::load_model_file(path, &SvmClassifier::read);
}

// --- evaluation ------------------------------------------------------------------------------

double svm_cross_validation_accuracy(const SvmOptions& options, const cv::Mat& features,
                                     const std::vector<int>& labels, const std::vector<int>& folds) {
  const std::vector<int> predicted = cross_validated_predictions(
      features, labels, folds,
      [&](const cv::Mat& x_train, const std::vector<int>& y_train, const cv::Mat& x_test) {
        SvmClassifier classifier(options);
        classifier.train(x_train, y_train);
        return classifier.predict(x_test);
      });
  return confusion_matrix(labels, predicted).accuracy();
}

SvmGridSearchResult svm_grid_search(const SvmOptions& base, const cv::Mat& features,
                                    const std::vector<int>& labels, const std::vector<int>& folds,
                                    const std::vector<double>& Cs, const std::vector<double>& gammas) {
  require(!Cs.empty(), "Cs", "is empty");
  require(!gammas.empty(), "gammas", "is empty (pass {0} for the linear kernel)");
  SvmGridSearchResult result;
  for (double C : Cs) {
    for (double gamma : gammas) {
      SvmOptions options = base;
      options.C = C;
      options.gamma = gamma;
      options.probability = false;
      options.check("grid");
      const double accuracy = svm_cross_validation_accuracy(options, features, labels, folds);
      result.cells.push_back({C, gamma, accuracy});
      if (accuracy > result.best_accuracy) {
        result.best_accuracy = accuracy;
        result.best_C = C;
        result.best_gamma = gamma;
      }
    }
  }
  return result;
}

}  // namespace rigsense::face
