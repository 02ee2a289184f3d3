#pragma once
// Part of rigsense._face_lbp (python/src/face_lbp.cpp): SvmClassifier and KnnClassifier, scikit-learn style.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "numpy_views.hpp"
#include "rigsense/face/cross_validation.hpp"
#include "rigsense/face/knn_classifier.hpp"
#include "rigsense/face/svm_classifier.hpp"

namespace rigsense::python {
namespace py = pybind11;

/// (N, D) float32/float64 -> a cv::Mat view (no copy).
inline cv::Mat feature_view(const py::array& X, const char* argument) {
  require(X.ndim() == 2, argument, "must be a 2-D (n_samples, n_features) array, got ", X.ndim(),
          " dimensions");
  return mat_view(X, argument, {CV_32F, CV_64F}, {1});
}

/// Integer labels from any 1-D sequence (a list, a numpy array).
inline std::vector<int> labels_from(const py::object& sequence, const char* argument) {
  const py::array y = py::module_::import("numpy").attr("asarray")(sequence);
  const char kind = y.dtype().kind();
  require(kind == 'i' || kind == 'u' || kind == 'b', argument, "must hold integer labels, got dtype ",
          std::string(py::str(y.dtype())));
  const auto values = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(y);
  require(values.ndim() == 1, argument, "must be 1-D, got ", values.ndim(), " dimensions");
  std::vector<int> out(size_t(values.size()));
  for (py::ssize_t i = 0; i < values.size(); ++i) {
    require(values.data()[i] >= INT32_MIN && values.data()[i] <= INT32_MAX, argument,
            "label out of int32 range");
    out[size_t(i)] = int(values.data()[i]);
  }
  return out;
}

inline py::array_t<int64_t> labels_to_numpy(const std::vector<int>& labels) {
  py::array_t<int64_t> out(labels.size());
  std::copy(labels.begin(), labels.end(), out.mutable_data());
  return out;
}

inline py::array_t<double> matrix_to_numpy(const cv::Mat& m) {
  cv::Mat contiguous = m.isContinuous() ? m : m.clone();
  return to_numpy<double>(contiguous);
}

inline void register_lbp_classifiers(py::module_ m) {
  using face::SvmClassifier;
  using face::SvmOptions;
  py::class_<SvmClassifier>(m, "SvmClassifier", R"doc(
C-SVC (libsvm; report 001 eq 3-5) with linear, RBF or chi-square kernel, one-against-one.

``K = x . y`` ('linear'), ``exp(-gamma |x - y|^2)`` ('rbf'), ``exp(-gamma chi2(x, y))`` ('chi2',
histograms >= 0). Every kernel goes to libsvm precomputed.

Parameters
----------
kernel : {'linear', 'rbf', 'chi2'}
C : float > 0
gamma : float >= 0
    0 picks 1 / (D var X) for 'rbf' and 1 / mean chi2 for 'chi2'.
probability : bool
    Train Platt sigmoids so :meth:`predict_proba` works (libsvm -b 1).
scaling : {'none', 'min_max'}
    Per-feature scaling to [0, 1] fitted on the training set.
seed : int
    Seeds the probability training's internal shuffle.
)doc")
      .def(py::init([](const std::string& kernel, double C, double gamma, bool probability,
                       const std::string& scaling, double tolerance, uint32_t seed) {
             SvmOptions options;
             options.kernel = face::svm_kernel_from_name(kernel, "kernel");
             options.C = C;
             options.gamma = gamma;
             options.probability = probability;
             require(scaling == "none" || scaling == "min_max", "scaling",
                     "must be 'none' or 'min_max', got '", scaling, "'");
             options.scaling =
                 scaling == "min_max" ? face::FeatureScaling::min_max : face::FeatureScaling::none;
             options.tolerance = tolerance;
             options.seed = seed;
             return SvmClassifier(options);
           }),
           py::arg("kernel") = "linear", py::arg("C") = 1.0, py::arg("gamma") = 0.0,
           py::arg("probability") = true, py::arg("scaling") = "none", py::arg("tolerance") = 1e-3,
           py::arg("seed") = 0)
      .def(
          "fit",
          [](SvmClassifier& self, const py::array& X, const py::object& y) -> SvmClassifier& {
            const cv::Mat features = feature_view(X, "X");
            const std::vector<int> labels = labels_from(y, "y");
            py::gil_scoped_release release;
            self.train(features, labels);
            return self;
          },
          py::arg("X"), py::arg("y"), py::return_value_policy::reference_internal,
          "Train on (n_samples, n_features) X and integer labels y (at least two classes). Returns self.")
      .def(
          "predict",
          [](const SvmClassifier& self, const py::array& X) {
            const cv::Mat features = feature_view(X, "X");
            std::vector<int> labels;
            {
              py::gil_scoped_release release;
              labels = self.predict(features);
            }
            return labels_to_numpy(labels);
          },
          py::arg("X"), "Labels (n_samples,) int64 by one-against-one voting.")
      .def(
          "predict_proba",
          [](const SvmClassifier& self, const py::array& X) {
            const cv::Mat features = feature_view(X, "X");
            cv::Mat p;
            {
              py::gil_scoped_release release;
              p = self.predict_probability(features);
            }
            return matrix_to_numpy(p);
          },
          py::arg("X"), "(n_samples, n_classes) float64, columns in ``classes_`` order, rows sum to 1.")
      .def_property_readonly("classes_",
                             [](const SvmClassifier& self) { return labels_to_numpy(self.classes()); })
      .def_property_readonly("gamma_", &SvmClassifier::gamma, "The gamma used (resolved when 0 was given).")
      .def_property_readonly("n_support_", &SvmClassifier::support_vector_count)
      .def_property_readonly("fitted", &SvmClassifier::trained)
      .def("save", &SvmClassifier::save, py::arg("path"))
      .def_static(
          "load", &SvmClassifier::load, py::arg("path"),
          "Load a model written by save(); rigsense.FileError for a missing, corrupt or truncated file.");

  m.def(
      "svm_cross_validation_accuracy",
      [](const py::array& X, const py::object& y, const py::object& folds, const std::string& kernel,
         double C, double gamma) {
        SvmOptions options;
        options.kernel = face::svm_kernel_from_name(kernel, "kernel");
        options.C = C;
        options.gamma = gamma;
        options.probability = false;
        options.check();
        const cv::Mat features = feature_view(X, "X");
        const std::vector<int> labels = labels_from(y, "y"), fold_of = labels_from(folds, "folds");
        py::gil_scoped_release release;
        return face::svm_cross_validation_accuracy(options, features, labels, fold_of);
      },
      py::arg("X"), py::arg("y"), py::arg("folds"), py::arg("kernel") = "linear", py::arg("C") = 1.0,
      py::arg("gamma") = 0.0, "Accuracy with each sample predicted by a model trained on the other folds.");

  m.def(
      "svm_grid_search",
      [](const py::array& X, const py::object& y, const py::object& folds, const std::vector<double>& Cs,
         const std::vector<double>& gammas, const std::string& kernel) {
        SvmOptions options;
        options.kernel = face::svm_kernel_from_name(kernel, "kernel");
        const cv::Mat features = feature_view(X, "X");
        const std::vector<int> labels = labels_from(y, "y"), fold_of = labels_from(folds, "folds");
        face::SvmGridSearchResult result;
        {
          py::gil_scoped_release release;
          result = face::svm_grid_search(options, features, labels, fold_of, Cs, gammas);
        }
        py::list cells;
        for (const auto& cell : result.cells) cells.append(py::make_tuple(cell.C, cell.gamma, cell.accuracy));
        py::dict out;
        out["C"] = result.best_C;
        out["gamma"] = result.best_gamma;
        out["accuracy"] = result.best_accuracy;
        out["cells"] = cells;
        return out;
      },
      py::arg("X"), py::arg("y"), py::arg("folds"), py::arg("Cs"),
      py::arg("gammas") = std::vector<double>{0.0}, py::arg("kernel") = "linear",
      "Cross-validated grid search over C x gamma: dict(C, gamma, accuracy, cells=[(C, gamma, accuracy)]).");

  m.def(
      "stratified_folds",
      [](const py::object& y, int k, uint32_t seed) {
        return labels_to_numpy(face::stratified_folds(labels_from(y, "y"), k, seed));
      },
      py::arg("y"), py::arg("k") = 10, py::arg("seed") = 0,
      "Fold index per sample; each class shuffled with `seed` and dealt round-robin over k folds.");

  using face::KnnClassifier;
  py::class_<KnnClassifier>(m, "KnnClassifier", R"doc(
k-nearest-neighbour classifier on FLANN (exact linear search, or randomised kd-trees for 'l2').

Parameters
----------
k : int >= 1
distance : {'chi2', 'l2'}
trees : int
    0: exact linear search; > 0: FLANN randomised kd-trees (only with 'l2').
checks : int
    Leaves FLANN visits per query with trees.
seed : int
)doc")
      .def(py::init([](int k, const std::string& distance, int trees, int checks, uint32_t seed) {
             face::KnnOptions options;
             options.k = k;
             options.distance = face::knn_distance_from_name(distance, "distance");
             options.trees = trees;
             options.checks = checks;
             options.seed = seed;
             return KnnClassifier(options);
           }),
           py::arg("k") = 1, py::arg("distance") = "chi2", py::arg("trees") = 0, py::arg("checks") = 64,
           py::arg("seed") = 0)
      .def(
          "fit",
          [](KnnClassifier& self, const py::array& X, const py::object& y) -> KnnClassifier& {
            const cv::Mat features = feature_view(X, "X");
            const std::vector<int> labels = labels_from(y, "y");
            py::gil_scoped_release release;
            self.train(features, labels);
            return self;
          },
          py::arg("X"), py::arg("y"), py::return_value_policy::reference_internal)
      .def(
          "predict",
          [](const KnnClassifier& self, const py::array& X) {
            const cv::Mat features = feature_view(X, "X");
            std::vector<int> labels;
            {
              py::gil_scoped_release release;
              labels = self.predict(features);
            }
            return labels_to_numpy(labels);
          },
          py::arg("X"), "Majority label of the k nearest (ties: the smaller summed distance).")
      .def(
          "predict_proba",
          [](const KnnClassifier& self, const py::array& X) {
            const cv::Mat features = feature_view(X, "X");
            cv::Mat p;
            {
              py::gil_scoped_release release;
              p = self.predict_probability(features);
            }
            return matrix_to_numpy(p);
          },
          py::arg("X"), "Vote fractions (n_samples, n_classes), columns in ``classes_`` order.")
      .def_property_readonly("classes_",
                             [](const KnnClassifier& self) { return labels_to_numpy(self.classes()); })
      .def("save", &KnnClassifier::save, py::arg("path"))
      .def_static("load", &KnnClassifier::load, py::arg("path"));
}

}  // namespace rigsense::python
