#pragma once
// Part of rigsense._face_lbp (python/src/face_lbp.cpp): FaceAligner and FaceRecognizer.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "lbp_classifier_bindings.hpp"
#include "lbp_kernel_bindings.hpp"
#include "numpy_views.hpp"
#include "rigsense/face/face_recognizer.hpp"

namespace rigsense::python {
namespace py = pybind11;

/// A grey or colour (H, W[, 3|4]) uint8 image; copied so the result does not alias numpy memory.
inline cv::Mat face_image_from(const py::array& image, const char* argument) {
  return mat_view(image, argument, {CV_8U, CV_16U, CV_32F, CV_64F}, {1, 3, 4}).clone();
}

inline py::object aligned_face_to_python(const face::AlignedFace& face) {
  if (!face.success) return py::none();
  py::dict out;
  out["crop"] = to_numpy<uint8_t>(face.crop.isContinuous() ? face.crop : face.crop.clone());
  out["box"] =
      py::make_tuple(face.face_box_px.x, face.face_box_px.y, face.face_box_px.width, face.face_box_px.height);
  out["eyes_aligned"] = face.eyes_aligned;
  if (face.eyes_aligned) {
    out["left_eye"] = py::make_tuple(face.left_eye_px.x, face.left_eye_px.y);
    out["right_eye"] = py::make_tuple(face.right_eye_px.x, face.right_eye_px.y);
  }
  return out;
}

inline void register_lbp_recognizer(py::module_ m) {
  using face::FaceAligner;
  using face::FaceRecognizer;
  py::class_<FaceAligner>(m, "FaceAligner", R"doc(
Viola-Jones face detection (OpenCV cascades), eye alignment and a fixed-size grey crop.

The eye centres go to ``(W/2 -+ d/2, eye_row H)`` with ``d = eye_distance W`` (a similarity
transform: rotation ``atan2(dy, dx)`` and scale ``d / |e_r - e_l|``). ``crop='box'`` or no
plausible pair of eyes: the detector box resized.
)doc")
      .def(py::init([](const std::string& crop, std::pair<int, int> size, double eye_distance,
                       double eye_row) {
             face::FaceAlignmentOptions options;
             require(crop == "eyes" || crop == "box", "crop", "must be 'eyes' or 'box', got '", crop, "'");
             options.crop = crop == "eyes" ? face::FaceCrop::eyes : face::FaceCrop::box;
             options.crop_width_px = size.first;
             options.crop_height_px = size.second;
             options.eye_distance_fraction = eye_distance;
             options.eye_row_fraction = eye_row;
             return FaceAligner(options);
           }),
           py::arg("crop") = "eyes", py::arg("size") = std::pair<int, int>{128, 128},
           py::arg("eye_distance") = 0.5, py::arg("eye_row") = 0.35)
      .def(
          "align",
          [](const FaceAligner& self, const py::array& image) {
            const cv::Mat input = face_image_from(image, "image");
            face::AlignedFace face;
            {
              py::gil_scoped_release release;
              face = self.align(input);
            }
            return aligned_face_to_python(face);
          },
          py::arg("image"),
          "The largest face: dict(crop, box=(x, y, w, h), eyes_aligned, left_eye, right_eye), or None.")
      .def(
          "align_with_eyes",
          [](const FaceAligner& self, const py::array& image, std::pair<double, double> left_eye,
             std::pair<double, double> right_eye) {
            const cv::Mat input = face_image_from(image, "image");
            return to_numpy<uint8_t>(self.align_with_eyes(input, {left_eye.first, left_eye.second},
                                                          {right_eye.first, right_eye.second}));
          },
          py::arg("image"), py::arg("left_eye"), py::arg("right_eye"),
          "The crop from two eye centres (x, y) in pixels, image-left eye first.");

  py::class_<FaceRecognizer>(m, "FaceRecognizer", R"doc(
Face -> aligned crop -> LBP histogram -> SVM or kNN (report 001 section 3.4).

Parameters
----------
task : {'identity', 'expression'}
    The preset: identity u2 (8, 1) 8x8 linear C=1; expression u2 (8, 2) 8x8 of the detector box,
    linear C=10. Any other argument given overrides the preset.
input : {'detect', 'cropped'}
    'cropped': images are already faces (resized to ``crop_size`` unless ``crop_size`` is None).
classifier : {'svm', 'knn'}
alignment : {'eyes', 'box'}
method, neighbours, radius, grid, normalisation :
    As for :func:`lbp_histogram`.
kernel, C, gamma, probability :
    As for :class:`SvmClassifier`.
k, distance :
    As for :class:`KnnClassifier`.
)doc")
      .def(py::init([](const std::string& task, const std::string& input, const std::string& classifier,
                       std::optional<std::string> alignment, std::optional<std::pair<int, int>> crop_size,
                       bool keep_size, std::optional<std::string> method, std::optional<int> neighbours,
                       std::optional<double> radius, std::optional<std::pair<int, int>> grid,
                       std::optional<std::string> normalisation, std::optional<std::string> kernel,
                       std::optional<double> C, std::optional<double> gamma, std::optional<bool> probability,
                       int k, const std::string& distance, uint32_t seed) {
             require(task == "identity" || task == "expression", "task",
                     "must be 'identity' or 'expression', got '", task, "'");
             face::FaceRecognizerOptions options = task == "identity" ? face::identity_recognizer_options()
                                                                      : face::expression_recognizer_options();
             require(input == "detect" || input == "cropped", "input", "must be 'detect' or 'cropped', got '",
                     input, "'");
             options.input = input == "detect" ? face::FaceInput::detect : face::FaceInput::cropped;
             require(classifier == "svm" || classifier == "knn", "classifier",
                     "must be 'svm' or 'knn', got '", classifier, "'");
             options.classifier = classifier == "svm" ? face::ClassifierKind::svm : face::ClassifierKind::knn;
             if (alignment) {
               require(*alignment == "eyes" || *alignment == "box", "alignment", "must be 'eyes' or 'box'");
               options.alignment.crop = *alignment == "eyes" ? face::FaceCrop::eyes : face::FaceCrop::box;
             }
             if (crop_size) {
               options.alignment.crop_width_px = crop_size->first;
               options.alignment.crop_height_px = crop_size->second;
             }
             options.resize_cropped = !keep_size;
             auto& h = options.histogram;
             if (method) h.lbp.method = face::lbp_method_from_name(*method, "method");
             if (neighbours) h.lbp.neighbours = *neighbours;
             if (radius) h.lbp.radius_px = *radius;
             if (grid) h.grid_rows = grid->first, h.grid_cols = grid->second;
             if (normalisation)
               h.normalisation = face::cell_normalisation_from_name(*normalisation, "normalisation");
             if (kernel) options.svm.kernel = face::svm_kernel_from_name(*kernel, "kernel");
             if (C) options.svm.C = *C;
             if (gamma) options.svm.gamma = *gamma;
             if (probability) options.svm.probability = *probability;
             options.svm.seed = seed;
             options.knn.k = k;
             options.knn.distance = face::knn_distance_from_name(distance, "distance");
             options.knn.seed = seed;
             return FaceRecognizer(options);
           }),
           py::arg("task") = "identity", py::arg("input") = "detect", py::arg("classifier") = "svm",
           py::arg("alignment") = py::none(), py::arg("crop_size") = py::none(), py::arg("keep_size") = false,
           py::arg("method") = py::none(), py::arg("neighbours") = py::none(), py::arg("radius") = py::none(),
           py::arg("grid") = py::none(), py::arg("normalisation") = py::none(),
           py::arg("kernel") = py::none(), py::arg("C") = py::none(), py::arg("gamma") = py::none(),
           py::arg("probability") = py::none(), py::arg("k") = 1, py::arg("distance") = "chi2",
           py::arg("seed") = 0)
      .def(
          "fit",
          [](FaceRecognizer& self, const std::vector<py::array>& images, const py::object& labels) {
            std::vector<cv::Mat> mats;
            for (const auto& image : images) mats.push_back(face_image_from(image, "images"));
            const std::vector<int> y = labels_from(labels, "labels");
            face::FaceTrainingReport report;
            {
              py::gil_scoped_release release;
              report = self.train(mats, y);
            }
            py::dict out;
            out["used"] = report.used;
            out["skipped"] = report.skipped;
            return out;
          },
          py::arg("images"), py::arg("labels"),
          "Train on a list of images; returns dict(used=int, skipped=[indices without a face]).")
      .def(
          "fit_descriptors",
          [](FaceRecognizer& self, const py::array& X, const py::object& y) {
            const cv::Mat features = feature_view(X, "X");
            const std::vector<int> labels = labels_from(y, "y");
            py::gil_scoped_release release;
            self.train_descriptors(features, labels);
          },
          py::arg("X"), py::arg("y"), "Train on descriptors computed with :meth:`descriptor`.")
      .def(
          "descriptor",
          [](const FaceRecognizer& self, const py::array& image) -> py::object {
            const cv::Mat input = face_image_from(image, "image");
            std::optional<cv::Mat> d;
            {
              py::gil_scoped_release release;
              d = self.descriptor(input);
            }
            if (!d) return py::none();
            py::array_t<float> out(d->cols);
            std::copy(d->ptr<float>(), d->ptr<float>() + d->cols, out.mutable_data());
            return std::move(out);
          },
          py::arg("image"),
          "The LBP descriptor (float32, 1-D) of the face in `image`, or None without a face.")
      .def(
          "crop",
          [](const FaceRecognizer& self, const py::array& image) -> py::object {
            const cv::Mat input = face_image_from(image, "image");
            const std::optional<cv::Mat> c = self.crop(input);
            if (!c) return py::none();
            return to_numpy<uint8_t>(c->isContinuous() ? *c : c->clone());
          },
          py::arg("image"), "The aligned grey face crop, or None without a face.")
      .def(
          "predict",
          [](const FaceRecognizer& self, const py::array& image) -> py::object {
            const cv::Mat input = face_image_from(image, "image");
            face::FaceRecognition r;
            {
              py::gil_scoped_release release;
              r = self.predict(input);
            }
            if (!r.success) return py::none();
            return py::make_tuple(r.label, r.probability);
          },
          py::arg("image"), "(label, probability) of the face in `image`, or None without a face.")
      .def(
          "predict_descriptors",
          [](const FaceRecognizer& self, const py::array& X) {
            const cv::Mat features = feature_view(X, "X");
            std::vector<int> labels;
            {
              py::gil_scoped_release release;
              cv::Mat f32;
              features.convertTo(f32, CV_32F);
              for (int i = 0; i < f32.rows; ++i) labels.push_back(self.predict_descriptor(f32.row(i)).label);
            }
            return labels_to_numpy(labels);
          },
          py::arg("X"), "Labels of descriptor rows.")
      .def_property_readonly("classes_",
                             [](const FaceRecognizer& self) { return labels_to_numpy(self.classes()); })
      .def_property_readonly("fitted", &FaceRecognizer::trained)
      .def("save", &FaceRecognizer::save, py::arg("path"))
      .def_static("load", &FaceRecognizer::load, py::arg("path"),
                  "Load a model written by save(); rigsense.FileError when missing, corrupt or truncated.");
}

}  // namespace rigsense::python
