#pragma once
// rigsense._face_frontend: the neural face detector (include/rigsense/face/neural_face_detector.hpp).
// Included by face_frontend.cpp, registered from its module.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "module_common.hpp"
#include "numpy_views.hpp"
#include "options_arguments.hpp"
#include "packaged_model.hpp"
#include "rigsense/face/neural_face_detector.hpp"

namespace rigsense::python {
namespace neural_face_bindings {
namespace py = pybind11;
using namespace rigsense::face;

/// $RIGSENSE_FACE_DETECTION_MODEL_DIR, else rigsense/models/face_detection beside the package
/// when a copy is there, else the source tree's models/face_detection.
inline std::string model_dir() {
  return packaged_model_dir("RIGSENSE_FACE_DETECTION_MODEL_DIR", "face_detection", "",
                            [] { return default_face_detection_model_dir(); });
}

inline py::tuple rect_tuple(const cv::Rect2d& r) { return py::make_tuple(r.x, r.y, r.width, r.height); }

inline void register_neural_face_detector(py::module_& m) {
  py::class_<NeuralFaceDetectorOptions>(m, "NeuralFaceDetectorOptions",
                                        "Options of NeuralFaceDetector (neural_face_detector.hpp).")
      .def(py::init(&options_from_kwargs<NeuralFaceDetectorOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("model_dir", &NeuralFaceDetectorOptions::model_dir)
      .def_property(
          "model",
          [](const NeuralFaceDetectorOptions& o) { return std::string(neural_face_model_name(o.model)); },
          [](NeuralFaceDetectorOptions& o, const std::string& name) {
            o.model = neural_face_model_from_name(name);
          },
          "'short_range' (faces that fill the frame: photographs, webcams) or 'full_range' (room cameras)")
      .def_readwrite("score_threshold", &NeuralFaceDetectorOptions::score_threshold)
      .def_readwrite("nms_iou", &NeuralFaceDetectorOptions::nms_iou)
      .def_readwrite("max_faces", &NeuralFaceDetectorOptions::max_faces)
      .def_readwrite("tiles", &NeuralFaceDetectorOptions::tiles)
      .def_readwrite("threads", &NeuralFaceDetectorOptions::threads)
      .def("check", &NeuralFaceDetectorOptions::check);

  py::class_<NeuralFaceDetection>(m, "NeuralFaceDetection", R"doc(
One face of NeuralFaceDetector.detect: ``box`` (x, y, w, h) in pixels, ``confidence`` in [0, 1]
(the network's score), ``keypoints`` (6, 2) pixels in the order of ``NEURAL_FACE_KEYPOINTS`` (the
person's right eye, left eye, nose tip, mouth centre, right ear, left ear) and ``cascade_box``
(x, y, w, h): the box in the alt2 cascade's frame, what LandmarkDetector.fit wants.
)doc")
      .def_property_readonly("box", [](const NeuralFaceDetection& f) { return rect_tuple(f.box); })
      .def_readonly("confidence", &NeuralFaceDetection::confidence)
      .def_property_readonly("keypoints",
                             [](const NeuralFaceDetection& f) {
                               py::array_t<double> out(std::vector<py::ssize_t>{6, 2});
                               for (py::ssize_t k = 0; k < 6; ++k)
                                 for (py::ssize_t c = 0; c < 2; ++c)
                                   out.mutable_at(k, c) = f.keypoints[std::size_t(k)](c);
                               return out;
                             })
      .def_property_readonly("cascade_box",
                             [](const NeuralFaceDetection& f) {
                               return py::make_tuple(f.cascade_box.x, f.cascade_box.y, f.cascade_box.width,
                                                     f.cascade_box.height);
                             })
      .def("__repr__",
           [](const NeuralFaceDetection& f) {
             return "NeuralFaceDetection(box=" + std::string(py::repr(rect_tuple(f.box))) +
                    ", confidence=" + std::string(py::repr(py::float_(f.confidence))) + ")";
           })
      .def(py::pickle(
          [](const NeuralFaceDetection& f) {
            py::list keypoints;
            for (const auto& k : f.keypoints) keypoints.append(py::make_tuple(k.x(), k.y()));
            return py::make_tuple(
                rect_tuple(f.box), f.confidence, keypoints,
                py::make_tuple(f.cascade_box.x, f.cascade_box.y, f.cascade_box.width, f.cascade_box.height));
          },
          [](const py::tuple& state) {
            require(state.size() == 4, "NeuralFaceDetection", "pickled state must have 4 fields, got ",
                    state.size());
            NeuralFaceDetection f;
            const auto box = state[0].cast<std::array<double, 4>>();
            f.box = cv::Rect2d(box[0], box[1], box[2], box[3]);
            f.confidence = state[1].cast<double>();
            const auto keypoints = state[2].cast<std::vector<std::array<double, 2>>>();
            require(keypoints.size() == f.keypoints.size(), "NeuralFaceDetection",
                    "pickled state must have 6 keypoints");
            for (std::size_t k = 0; k < keypoints.size(); ++k)
              f.keypoints[k] = {keypoints[k][0], keypoints[k][1]};
            const auto c = state[3].cast<std::array<int, 4>>();
            f.cascade_box = cv::Rect(c[0], c[1], c[2], c[3]);
            return f;
          }));
  m.attr("NEURAL_FACE_KEYPOINTS") =
      py::make_tuple("right_eye", "left_eye", "nose_tip", "mouth_centre", "right_ear", "left_ear");

  py::class_<NeuralFaceDetector>(m, "NeuralFaceDetector", R"doc(
BlazeFace (MediaPipe's face detector, npm @mediapipe/face_detection, Apache 2.0) by OpenCV dnn:
``NeuralFaceDetector(options)`` or ``NeuralFaceDetector.default("short_range" | "full_range")``;
``detect(image)`` -> list of NeuralFaceDetection, best first (docs/face-frontend.md).
)doc")
      .def(py::init([](const NeuralFaceDetectorOptions& o) {
             NeuralFaceDetectorOptions options = o;
             if (options.model_dir.empty()) options.model_dir = model_dir();
             return NeuralFaceDetector(options);
           }),
           py::arg("options") = NeuralFaceDetectorOptions())
      .def_static(
          "default",
          [](const std::string& model) {
            NeuralFaceDetectorOptions options;
            options.model = neural_face_model_from_name(model);
            options.model_dir = model_dir();
            return NeuralFaceDetector(options);
          },
          py::arg("model") = "short_range")
      .def(
          "detect",
          [](NeuralFaceDetector& self, const py::array& image) {
            const cv::Mat view = mat_view(image, "image", {CV_8U}, {1, 3});
            py::gil_scoped_release release;
            return self.detect(view);
          },
          py::arg("image"), "8-bit BGR (H, W, 3) or grey (H, W) image -> faces, best confidence first")
      .def_property_readonly("options", &NeuralFaceDetector::options);
  m.def("default_face_detection_model_dir", &model_dir);
}

}  // namespace neural_face_bindings
}  // namespace rigsense::python
