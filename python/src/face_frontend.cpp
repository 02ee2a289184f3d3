// rigsense._face_frontend: face detection, head pose, camera scoring and selection (issue 4).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>

#include "array_arguments.hpp"
#include "face_neural_detector_bindings.hpp"
#include "module_common.hpp"
#include "named_result.hpp"
#include "numpy_views.hpp"
#include "options_arguments.hpp"
#include "packaged_model.hpp"
#include "rigsense/face/camera_selector.hpp"
#include "rigsense/face/checked_face_detector.hpp"
#include "rigsense/face/face_detector.hpp"
#include "rigsense/face/face_tracker.hpp"
#include "rigsense/face/head_pose.hpp"
#include "rigsense/face/head_pose_multi_view.hpp"
#include "rigsense/face/landmark_detector.hpp"

namespace rigsense::python {
namespace {
namespace py = pybind11;
using namespace rigsense::face;
using LandmarksRef = Eigen::Ref<const Landmarks>;

geometry::Intrinsics<double> intrinsics_from(const Eigen::Matrix3d& K, const char* argument) {
  try {
    return geometry::Intrinsics<double>::from_matrix(K);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(argument) + ": " + e.what());
  }
}

/// (N, 2) pixels, or OpenCV's (N, 1, 2).
Landmarks landmarks_from(const py::object& object, const char* argument) {
  return RowsArgument<2>(object, argument).rows();
}

/// The tuples detect_faces / FaceDetector.detect / CheckedFaceDetector.detect returned before
/// issue 29, in their order: what their named results unpack as.
py::tuple detection_tuple(const FaceDetection& f) {
  return py::make_tuple(f.box.x, f.box.y, f.box.width, f.box.height, f.score);
}
double checked_score(const CheckedFaceDetection& f) {
  return f.evidence == FaceEvidence::checker_only ? f.checker_score : f.primary_score;
}
py::tuple checked_detection_tuple(const CheckedFaceDetection& f) {
  return py::make_tuple(f.box.x, f.box.y, f.box.width, f.box.height, checked_score(f), to_string(f.evidence));
}
py::tuple box_tuple(const cv::Rect& box) { return py::make_tuple(box.x, box.y, box.width, box.height); }

/// x, y, w, h and box (x, y, w, h) of a detection result's cv::Rect `box`, in pixels.
template <typename T, typename... Options>
void add_box_properties(py::class_<T, Options...>& cls) {
  cls.def_property_readonly("x", [](const T& f) { return f.box.x; })
      .def_property_readonly("y", [](const T& f) { return f.box.y; })
      .def_property_readonly("w", [](const T& f) { return f.box.width; })
      .def_property_readonly("h", [](const T& f) { return f.box.height; })
      .def_property_readonly(
          "box", [](const T& f) { return box_tuple(f.box); }, "(x, y, w, h)");
}

void register_detection_results(py::module_ m) {
  py::class_<FaceDetection> face(m, "FaceDetection", R"doc(
One face of detect_faces / FaceDetector.detect: ``x``, ``y``, ``w``, ``h`` (pixels), ``score``
(the cascade's final-stage level weight) and ``confidence`` in [0, 1] (the logistic of the score
with the detector's ``confidence_offset`` and ``confidence_scale``; ``detection_confidence``).
It unpacks as the tuple it replaced, ``x, y, w, h, score = face`` (also ``face[:4]``,
``len(face) == 5`` and ``==`` with that tuple); ``box`` is ``(x, y, w, h)``.
)doc");
  add_box_properties(face);
  face.def_readonly("score", &FaceDetection::score)
      .def_readonly("confidence", &FaceDetection::confidence)
      .def("__repr__", [](const FaceDetection& f) {
        return "FaceDetection(x=" + std::to_string(f.box.x) + ", y=" + std::to_string(f.box.y) +
               ", w=" + std::to_string(f.box.width) + ", h=" + std::to_string(f.box.height) +
               ", score=" + std::string(py::repr(py::float_(f.score))) +
               ", confidence=" + std::string(py::repr(py::float_(f.confidence))) + ")";
      });
  add_tuple_protocol(face, detection_tuple);
  face.def(py::pickle(
      [](const FaceDetection& f) {
        return py::make_tuple(f.box.x, f.box.y, f.box.width, f.box.height, f.score, f.confidence);
      },
      [](const py::tuple& state) {
        require(state.size() == 6, "FaceDetection", "pickled state must have 6 fields, got ", state.size());
        FaceDetection f;
        f.box = {state[0].cast<int>(), state[1].cast<int>(), state[2].cast<int>(), state[3].cast<int>()};
        f.score = state[4].cast<double>();
        f.confidence = state[5].cast<double>();
        return f;
      }));

  py::class_<CheckedFaceDetection> checked(m, "CheckedFaceDetection", R"doc(
One face of CheckedFaceDetector.detect: ``x``, ``y``, ``w``, ``h``, ``score`` (alt2's level
weight, or LBP's for "checker_only"), ``evidence`` ("both", "checker_only" or "primary_only"),
``confidence`` in [0, 1] (the primary's where it found the face, else the checker's),
``primary_score`` and ``checker_score`` (NaN where that cascade did not find it). It unpacks as
the tuple it replaced, ``x, y, w, h, score, evidence = face``.
)doc");
  add_box_properties(checked);
  checked.def_property_readonly("score", &checked_score)
      .def_property_readonly("evidence", [](const CheckedFaceDetection& f) { return to_string(f.evidence); })
      .def_readonly("confidence", &CheckedFaceDetection::confidence)
      .def_readonly("primary_score", &CheckedFaceDetection::primary_score)
      .def_readonly("checker_score", &CheckedFaceDetection::checker_score)
      .def("__repr__", [](const CheckedFaceDetection& f) {
        return "CheckedFaceDetection(x=" + std::to_string(f.box.x) + ", y=" + std::to_string(f.box.y) +
               ", w=" + std::to_string(f.box.width) + ", h=" + std::to_string(f.box.height) +
               ", score=" + std::string(py::repr(py::float_(checked_score(f)))) + ", evidence='" +
               to_string(f.evidence) + "', confidence=" + std::string(py::repr(py::float_(f.confidence))) +
               ")";
      });
  add_tuple_protocol(checked, checked_detection_tuple);
  checked.def(py::pickle(
      [](const CheckedFaceDetection& f) {
        return py::make_tuple(f.box.x, f.box.y, f.box.width, f.box.height, int(f.evidence), f.primary_score,
                              f.checker_score, f.confidence);
      },
      [](const py::tuple& state) {
        require(state.size() == 8, "CheckedFaceDetection", "pickled state must have 8 fields, got ",
                state.size());
        const int evidence = state[4].cast<int>();
        require(evidence >= 0 && evidence <= int(FaceEvidence::primary_only), "CheckedFaceDetection",
                "pickled evidence ", evidence, " is not a FaceEvidence");
        CheckedFaceDetection f;
        f.box = {state[0].cast<int>(), state[1].cast<int>(), state[2].cast<int>(), state[3].cast<int>()};
        f.evidence = FaceEvidence(evidence);
        f.primary_score = state[5].cast<double>();
        f.checker_score = state[6].cast<double>();
        f.confidence = state[7].cast<double>();
        return f;
      }));
}

void register_detection(py::module_ m) {
  register_detection_results(m);
  py::class_<FaceDetectorOptions>(m, "FaceDetectorOptions", "Options of detect_faces / FaceDetector.")
      .def(py::init(&options_from_kwargs<FaceDetectorOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("cascade", &FaceDetectorOptions::cascade,
                     "file name in the opencv-data folders, or a path")
      .def_readwrite("scale_factor", &FaceDetectorOptions::scale_factor)
      .def_readwrite("min_neighbors", &FaceDetectorOptions::min_neighbors)
      .def_readwrite("min_size_px", &FaceDetectorOptions::min_size_px)
      .def_readwrite("max_size_px", &FaceDetectorOptions::max_size_px)
      .def_readwrite("equalize_histogram", &FaceDetectorOptions::equalize_histogram)
      .def_readwrite("max_faces", &FaceDetectorOptions::max_faces)
      .def_readwrite("confidence_offset", &FaceDetectorOptions::confidence_offset)
      .def_readwrite("confidence_scale", &FaceDetectorOptions::confidence_scale)
      .def_readwrite(
          "max_detection_width_px", &FaceDetectorOptions::max_detection_width_px,
          "downscale wider images to this width for the cascade (0: off); sizes then in its pixels")
      .def("check", &FaceDetectorOptions::check);

  py::class_<FaceDetector>(m, "FaceDetector", R"doc(
Viola-Jones boosted cascade (report 001 ref [1]) with the score of its final stage.

Not thread-safe; one detector per thread.
)doc")
      .def(py::init<const FaceDetectorOptions&>(), py::arg("options") = FaceDetectorOptions())
      .def_property_readonly("cascade_path", &FaceDetector::cascade_path)
      .def(
          "detect",
          [](FaceDetector& self, const py::array& image) {
            const cv::Mat view = mat_view(image, "image", {CV_8U}, {1, 3, 4});
            std::vector<FaceDetection> faces;
            {
              py::gil_scoped_release release;
              faces = self.detect(view);
            }
            return faces;
          },
          py::arg("image"),
          "List of FaceDetection (unpacks as (x, y, w, h, score); with confidence), best score first.");

  m.def(
      "detect_faces",
      [](const py::array& image, const std::optional<FaceDetectorOptions>& options) {
        // One default detector per process (loading a cascade costs ~50 ms); guarded because
        // detectMultiScale is not re-entrant.
        static std::mutex mutex;
        static std::unique_ptr<FaceDetector> default_detector;
        const cv::Mat view = mat_view(image, "image", {CV_8U}, {1, 3, 4});
        std::vector<FaceDetection> faces;
        {
          py::gil_scoped_release release;
          if (options) {
            FaceDetector detector(*options);
            faces = detector.detect(view);
          } else {
            std::lock_guard<std::mutex> lock(mutex);
            if (!default_detector) default_detector = std::make_unique<FaceDetector>();
            faces = default_detector->detect(view);
          }
        }
        return faces;
      },
      py::arg("image"), py::arg("options") = py::none(), R"doc(
Faces in a grey (H, W) or BGR (H, W, 3) uint8 image.

Viola-Jones cascade (report 001 §3.1, ref [1]); the score is the cascade's final-stage level
weight (``detectMultiScale(..., outputRejectLevels=True)``).

Returns
-------
list of FaceDetection, best score first; empty when no face (or the image is smaller than
``min_size_px``). Each unpacks as the tuple (x, y, w, h, score) it was before issue 29 and has
``confidence`` in [0, 1] (the logistic of the score, ``detection_confidence``).

Raises
------
ValueError
    ``image`` empty, not uint8, or with 2 / 5+ channels.
rigsense.FileError
    the cascade file is missing or invalid.
)doc");
}

void register_checked_detection(py::module_ m) {
  py::class_<CheckedFaceDetectorOptions>(m, "CheckedFaceDetectorOptions", "Options of CheckedFaceDetector.")
      .def(py::init(&options_from_kwargs<CheckedFaceDetectorOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("primary", &CheckedFaceDetectorOptions::primary,
                     "FaceDetectorOptions (frontalface_alt2)")
      .def_readwrite("checker", &CheckedFaceDetectorOptions::checker,
                     "FaceDetectorOptions (lbpcascade_frontalface_improved)")
      .def_readwrite("checker_width_in_primary", &CheckedFaceDetectorOptions::checker_width_in_primary,
                     "checker box width / primary box width of the same face (0.718, FG-NET 001-050)")
      .def_readwrite("checker_drop_in_primary", &CheckedFaceDetectorOptions::checker_drop_in_primary,
                     "checker box centre below the primary's, in primary widths (0.081)")
      .def_readwrite("min_iou", &CheckedFaceDetectorOptions::min_iou)
      .def_readwrite("keep_checker_only", &CheckedFaceDetectorOptions::keep_checker_only)
      .def_readwrite("keep_primary_only", &CheckedFaceDetectorOptions::keep_primary_only)
      .def("check", &CheckedFaceDetectorOptions::check);

  py::class_<CheckedFaceDetector>(m, "CheckedFaceDetector", R"doc(
Faces found by OpenCV's Haar alt2 cascade and cross-checked by its LBP frontal cascade.

``detect`` returns faces in tiers: ``"both"`` (an alt2 box an LBP box confirms), then
``"checker_only"`` (an LBP box alt2 missed, mapped into alt2's frame, the landmark model's), then
``"primary_only"`` (alt2 boxes nothing confirms); the largest box first within a tier. For still
photographs: on FG-NET subjects 001-050 its first face is right in more photographs than alt2's
largest (docs/face-frontend.md). Not thread-safe; one detector per thread.
)doc")
      .def(py::init<const CheckedFaceDetectorOptions&>(), py::arg("options") = CheckedFaceDetectorOptions())
      .def(
          "detect",
          [](CheckedFaceDetector& self, const py::array& image) {
            const cv::Mat view = mat_view(image, "image", {CV_8U}, {1, 3, 4});
            std::vector<CheckedFaceDetection> faces;
            {
              py::gil_scoped_release release;
              faces = self.detect(view);
            }
            return faces;
          },
          py::arg("image"), R"doc(
List of CheckedFaceDetection, each unpacking as (x, y, w, h, score, evidence), with confidence,
primary_score and checker_score: evidence "both", "checker_only" or "primary_only" (that
order), the largest first within each; score is alt2's level weight, or LBP's for
"checker_only". A "checker_only" box may extend past the image border.)doc");
}

/// Python's LandmarkDetector: the committed SDM model, a loaded one, or a wrapped callable.
struct PyLandmarkDetector {
  std::shared_ptr<const LandmarkDetector> impl;
  std::shared_ptr<const SdmLandmarkDetector> sdm;  // null for a wrapped callable
  std::string path;
};

PyLandmarkDetector load_sdm(const std::string& path) {
  auto sdm = std::make_shared<const SdmLandmarkDetector>(SdmLandmarkDetector::load(path));
  return {sdm, sdm, path};
}

std::string default_model_path() {
  return packaged_model_path("RIGSENSE_LANDMARK_MODEL", "landmarks/sdm_fgnet.rsm",
                             default_landmark_model_path);
}

std::string turned_model_path() {
  return packaged_model_path("RIGSENSE_TURNED_LANDMARK_MODEL", "landmarks/sdm_fgnet_turned.rsm",
                             turned_landmark_model_path);
}

cv::Rect box_from(const py::sequence& box) {
  require(py::len(box) == 4, "box", "must be (x, y, w, h), got ", py::len(box), " values");
  const double x = box[0].cast<double>(), y = box[1].cast<double>();
  const double w = box[2].cast<double>(), h = box[3].cast<double>();
  require(std::isfinite(x) && std::isfinite(y) && std::isfinite(w) && std::isfinite(h), "box",
          "must be finite");
  require(w >= 1 && h >= 1, "box", "is empty (w = ", w, ", h = ", h, ")");
  return cv::Rect(int(std::lround(x)), int(std::lround(y)), int(std::lround(w)), int(std::lround(h)));
}

void register_landmarks(py::module_ m) {
  py::class_<PyLandmarkDetector>(m, "LandmarkDetector", R"doc(
68 facial landmarks (FG-NET order, landmarks.hpp) from an image and a face box.

SDM (Xiong and De la Torre, CVPR 2013; report 001 ref [3]): x_{k+1} = x_k + R_k phi(x_k) + b_k
from the mean shape in the box, phi = SIFT-like descriptors at the current points in a
similarity-normalised frame. ``default()`` loads the committed model (FG-NET subjects 001-050);
``from_function`` plugs in landmarks from elsewhere. Thread-safe: fit keeps no state.
)doc")
      .def_static(
          "default", [] { return load_sdm(default_model_path()); },
          "The committed model: $RIGSENSE_LANDMARK_MODEL, else the package's copy, else "
          "landmarks/sdm_fgnet.rsm under $RIGSENSE_MODEL_DIR, the installed models or the source tree.")
      .def_static(
          "turned", [] { return load_sdm(turned_model_path()); },
          "The committed model also trained on turned faces (FG-NET 001-050 turned by +-15 and +-30 deg of\n"
          "yaw): a better head pose from side cameras, but uncalibrated gaze is worse with it (use it with\n"
          "calibrate_gaze; docs/face-frontend.md). $RIGSENSE_TURNED_LANDMARK_MODEL, else\n"
          "models/landmarks/sdm_fgnet_turned.rsm.")
      .def_static("load", &load_sdm, py::arg("path"),
                  "Reads an SDM model file; rigsense.FileError naming the file when it cannot.")
      .def_static(
          "named",
          [](const std::string& name_or_file) {
            // "" is the default too, as for face::landmark_model_path and the runner's setting
            if (name_or_file.empty() || name_or_file == "default") return load_sdm(default_model_path());
            if (name_or_file == "turned") return load_sdm(turned_model_path());
            return load_sdm(name_or_file);
          },
          py::arg("name_or_file"),
          "'default' (or '') or 'turned' (the committed models), else a model file: what the runner's\n"
          "landmark_model setting and the eval scripts' --landmark-model take.")
      .def_static(
          "from_function",
          [](py::function function) {
            auto held = std::make_shared<py::function>(std::move(function));
            auto impl = std::make_shared<const FunctionLandmarkDetector>([held](const cv::Mat& image,
                                                                                const cv::Rect& box) {
              py::gil_scoped_acquire acquire;
              const py::array view(py::dtype::of<uint8_t>(),
                                   image.channels() == 1
                                       ? std::vector<py::ssize_t>{image.rows, image.cols}
                                       : std::vector<py::ssize_t>{image.rows, image.cols, image.channels()},
                                   image.data);
              return landmarks_from((*held)(view, py::make_tuple(box.x, box.y, box.width, box.height)),
                                    "function result");
            });
            return PyLandmarkDetector{impl, nullptr, ""};
          },
          py::arg("function"), "Wraps function(image, (x, y, w, h)) -> (68, 2) landmarks (e.g. a Facemark).")
      .def_property_readonly("path", [](const PyLandmarkDetector& d) { return d.path; })
      .def_property_readonly(
          "num_stages",
          [](const PyLandmarkDetector& d) { return d.sdm ? int(d.sdm->model().stages.size()) : 0; })
      .def(
          "fit",
          [](const PyLandmarkDetector& self, const py::array& image, const py::sequence& box) {
            const cv::Mat view = mat_view(image, "image", {CV_8U}, {1, 3, 4});
            const cv::Rect rect = box_from(box);
            if (!self.sdm) return Eigen::MatrixX2d(self.impl->fit(view, rect));
            py::gil_scoped_release release;
            return Eigen::MatrixX2d(self.sdm->fit(view, rect));
          },
          py::arg("image"), py::arg("box"), R"doc(
Landmarks of the face in ``box``.

Parameters
----------
image : (H, W) grey or (H, W, 3) BGR uint8
box : (x, y, w, h) pixels, e.g. from detect_faces

Returns
-------
(68, 2) float64 array of (u, v) pixels in FG-NET order (31 and 36 the pupils).

Raises
------
ValueError
    empty image, wrong dtype, or an empty box.
)doc")
      .def(
          "initial_shape",
          [](const PyLandmarkDetector& self, const py::sequence& box) {
            require(bool(self.sdm), "initial_shape", "needs an SDM model (not a wrapped function)");
            return Eigen::MatrixX2d(self.sdm->initial_shape(box_from(box)));
          },
          py::arg("box"), "The mean shape placed in the box (SDM's start, and the evaluation's baseline).");
}

void register_pose(py::module_ m) {
  py::enum_<HeadPoseMethod>(m, "HeadPoseMethod")
      .value("posit_refined", HeadPoseMethod::posit_refined)
      .value("epnp_refined", HeadPoseMethod::epnp_refined)
      .value("posit", HeadPoseMethod::posit);

  py::class_<HeadPoseResult>(m, "HeadPoseResult")
      .def_readonly("success", &HeadPoseResult::success)
      .def_readonly("yaw_rad", &HeadPoseResult::yaw_rad)
      .def_readonly("pitch_rad", &HeadPoseResult::pitch_rad)
      .def_readonly("roll_rad", &HeadPoseResult::roll_rad)
      .def_readonly("rms_residual_px", &HeadPoseResult::rms_residual_px)
      .def_readonly("rms_residual_per_iod", &HeadPoseResult::rms_residual_per_iod)
      .def_readonly("message", &HeadPoseResult::message)
      .def_property_readonly(
          "R", [](const HeadPoseResult& r) { return Eigen::Matrix3d(r.pose.R()); }, "cam_from_head rotation")
      .def_property_readonly(
          "t_m", [](const HeadPoseResult& r) { return Eigen::Vector3d(r.pose.t()); },
          "cam_from_head translation, metres")
      // The degrees the repr prints, under the names it prints them (issue 29: it printed
      // yaw_deg while only yaw_rad existed).
      .def_property_readonly(
          "yaw_deg", [](const HeadPoseResult& r) { return r.yaw_rad * 180 / M_PI; }, "yaw_rad in degrees")
      .def_property_readonly(
          "pitch_deg", [](const HeadPoseResult& r) { return r.pitch_rad * 180 / M_PI; },
          "pitch_rad in degrees")
      .def_property_readonly(
          "roll_deg", [](const HeadPoseResult& r) { return r.roll_rad * 180 / M_PI; }, "roll_rad in degrees")
      .def(py::pickle(
          [](const HeadPoseResult& r) {
            return py::make_tuple(r.success, Eigen::Matrix3d(r.pose.R()), Eigen::Vector3d(r.pose.t()),
                                  r.yaw_rad, r.pitch_rad, r.roll_rad, r.rms_residual_px,
                                  r.rms_residual_per_iod, r.message);
          },
          [](const py::tuple& state) {
            require(state.size() == 9, "HeadPoseResult", "pickled state must have 9 fields, got ",
                    state.size());
            HeadPoseResult r;
            r.success = state[0].cast<bool>();
            r.pose.cam_from_world = geometry::RigidTransform<double>(state[1].cast<Eigen::Matrix3d>(),
                                                                     state[2].cast<Eigen::Vector3d>());
            r.yaw_rad = state[3].cast<double>();
            r.pitch_rad = state[4].cast<double>();
            r.roll_rad = state[5].cast<double>();
            r.rms_residual_px = state[6].cast<double>();
            r.rms_residual_per_iod = state[7].cast<double>();
            r.message = state[8].cast<std::string>();
            return r;
          }))
      .def("__repr__", [](const HeadPoseResult& r) {
        return "HeadPoseResult(success=" + std::string(r.success ? "True" : "False") +
               ", yaw_deg=" + std::to_string(r.yaw_rad * 180 / M_PI) +
               ", pitch_deg=" + std::to_string(r.pitch_rad * 180 / M_PI) +
               ", roll_deg=" + std::to_string(r.roll_rad * 180 / M_PI) + ")";
      });

  m.def(
      "face_model_points",
      []() {
        const auto model = FaceModel3D::fgnet_generic();
        return py::make_tuple(model.landmark_indices, Eigen::MatrixX3d(model.points_in_head_m));
      },
      "(FG-NET landmark indices, (11, 3) model points in metres, head frame) of the generic face model.");

  m.def(
      "head_pose",
      [](const py::object& landmarks, const py::object& K, HeadPoseMethod method) {
        const Landmarks points = landmarks_from(landmarks, "landmarks");
        const auto intrinsics = intrinsics_from(matrix3_argument(K, "K"), "K");
        HeadPoseOptions options;
        options.method = method;
        return head_pose(points, intrinsics, FaceModel3D::fgnet_generic(), options);
      },
      py::arg("landmarks"), py::arg("K"), py::arg("method") = HeadPoseMethod::posit_refined, R"doc(
Head pose from landmarks and the generic 3-D face model (face_model_3d.hpp).

POSIT (DeMenthon and Davis 1995) or EPnP, then Levenberg-Marquardt on the reprojection error.
Angles: R_cam_from_head = Rz(roll) Ry(yaw) Rx(pitch); yaw = asin(-R[2,0]),
pitch = atan2(R[2,1], R[2,2]), roll = atan2(R[1,0], R[0,0]); all 0 for a face looking into the
camera, yaw > 0 turns the nose to the image's left, pitch > 0 tilts the head down.

Parameters
----------
landmarks : (68, 2) FG-NET landmarks or (11, 2) in the model's order, pixels
K : (3, 3) camera matrix

Returns
-------
HeadPoseResult (success, yaw_rad, pitch_rad, roll_rad, rms_residual_px, R, t_m)
)doc");
  py::class_<MultiViewHeadPoseResult>(m, "MultiViewHeadPoseResult", "What head_pose_multi_view returns.")
      .def_readonly("success", &MultiViewHeadPoseResult::success)
      .def_readonly("world_from_head", &MultiViewHeadPoseResult::world_from_head,
                    "(3, 3) rotation of the head frame (face_model_3d.hpp) in the world")
      .def_readonly("view_used", &MultiViewHeadPoseResult::view_used)
      .def_readonly("head_in_camera_m", &MultiViewHeadPoseResult::head_in_camera_m,
                    "per view, the head's origin in that camera (NaN where the view was left out)")
      .def_readonly("reference_view", &MultiViewHeadPoseResult::reference_view)
      .def_readonly("views_used", &MultiViewHeadPoseResult::views_used)
      .def_readonly("rms_residual_px", &MultiViewHeadPoseResult::rms_residual_px)
      .def_readonly("iterations", &MultiViewHeadPoseResult::iterations)
      .def_readonly("message", &MultiViewHeadPoseResult::message);
  m.def(
      "head_pose_multi_view",
      [](const py::sequence& views, double max_view_disagreement_deg, int reference_view) {
        std::vector<HeadPoseView> in;
        for (size_t k = 0; k < py::len(views); ++k) {
          const std::string name = "views[" + std::to_string(k) + "]";
          const py::object view = views[k];
          require(py::isinstance<py::sequence>(view) && py::len(view) == 3, name.c_str(),
                  "must be (landmarks, K, world_from_camera)");
          const py::sequence triple = view.cast<py::sequence>();
          HeadPoseView v;
          v.landmarks = landmarks_from(triple[0], (name + " landmarks").c_str());
          v.intrinsics =
              intrinsics_from(matrix3_argument(triple[1], (name + " K").c_str()), (name + " K").c_str());
          v.world_from_camera =
              geometry::RigidTransform<double>::from_matrix(triple[2].cast<Eigen::Matrix4d>(), 1e-6);
          in.push_back(std::move(v));
        }
        MultiViewHeadPoseOptions options;
        options.max_view_disagreement_deg = max_view_disagreement_deg;
        options.reference_view = reference_view;
        py::gil_scoped_release release;
        return head_pose_multi_view(in, FaceModel3D::fgnet_generic(), options);
      },
      py::arg("views"), py::arg("max_view_disagreement_deg") = 30.0, py::arg("reference_view") = -1, R"doc(
One head rotation in the world from the landmarks of several calibrated cameras
(head_pose_multi_view.hpp): min over R, t_1..t_N of sum_k sum_i |pi(K_k (R_k R X_i + t_k)) - u_ki|^2,
a position per camera, because the generic model's scale is not the face's.

Parameters
----------
views : sequence of (landmarks (68, 2) or (11, 2), K (3, 3), world_from_camera (4, 4)), one per
    camera that sees the face
max_view_disagreement_deg : a view whose own face direction is further from the reference
    view's is left out (a false face or failed fit)
reference_view : the view that starts the fit and that the others must agree with (a camera
    chosen already, e.g. by CameraSelector); -1: the most frontal (smallest |yaw|)

Returns
-------
MultiViewHeadPoseResult: success, world_from_head (3, 3), view_used, head_in_camera_m,
reference_view (the one that started the fit: the caller's, else the most frontal), views_used,
rms_residual_px, message
)doc");
  m.def(
      "euler_from_rotation",
      [](const Eigen::Matrix3d& R) {
        const auto a = euler_from_rotation(R);
        return py::make_tuple(a.yaw_rad, a.pitch_rad, a.roll_rad);
      },
      py::arg("R"), "(yaw, pitch, roll) in radians of R = Rz(roll) Ry(yaw) Rx(pitch).");
  m.def("rotation_from_euler", &rotation_from_euler, py::arg("yaw_rad"), py::arg("pitch_rad"),
        py::arg("roll_rad"));
}

void register_selection(py::module_ m) {
  py::enum_<FrontalMeasure>(
      m, "FrontalMeasure",
      "How frontal a view is: line_of_sight (angle between the face's forward axis and "
      "the ray to the camera centre, the default) or yaw (head yaw from the optical axis)")
      .value("line_of_sight", FrontalMeasure::line_of_sight)
      .value("yaw", FrontalMeasure::yaw);
  py::class_<CameraSelectorOptions>(m, "CameraSelectorOptions")
      .def(py::init(&options_from_kwargs<CameraSelectorOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_property(
          "frontal_measure", [](const CameraSelectorOptions& o) { return o.score.frontal_measure; },
          [](CameraSelectorOptions& o, FrontalMeasure v) { o.score.frontal_measure = v; })
      .def_readwrite("switch_margin", &CameraSelectorOptions::switch_margin)
      .def_readwrite("switch_frames", &CameraSelectorOptions::switch_frames)
      .def_property(
          "w_detection", [](const CameraSelectorOptions& o) { return o.score.w_detection; },
          [](CameraSelectorOptions& o, double v) { o.score.w_detection = v; })
      .def_property(
          "w_yaw", [](const CameraSelectorOptions& o) { return o.score.w_yaw; },
          [](CameraSelectorOptions& o, double v) { o.score.w_yaw = v; })
      .def_property(
          "w_shape", [](const CameraSelectorOptions& o) { return o.score.w_shape; },
          [](CameraSelectorOptions& o, double v) { o.score.w_shape = v; })
      .def_property(
          "shape_sigma", [](const CameraSelectorOptions& o) { return o.score.shape_sigma; },
          [](CameraSelectorOptions& o, double v) { o.score.shape_sigma = v; })
      .def("check", &CameraSelectorOptions::check);

  py::class_<CameraSelection>(m, "CameraSelection")
      .def_readonly("id", &CameraSelection::id)
      .def_readonly("state", &CameraSelection::state)
      .def_readonly("score", &CameraSelection::score)
      .def_readonly("switched", &CameraSelection::switched)
      .def_property_readonly("scores",
                             [](const CameraSelection& s) {
                               std::map<int, double> out;
                               for (const auto& [id, c] : s.scores) out[id] = c.score;
                               return out;
                             })
      .def_property_readonly("frontal_angles_rad",
                             [](const CameraSelection& s) {
                               std::map<int, double> out;
                               for (const auto& [id, c] : s.scores)
                                 if (c.face) out[id] = c.frontal_angle_rad;
                               return out;
                             })
      .def_property_readonly("yaws_rad",
                             [](const CameraSelection& s) {
                               std::map<int, double> out;
                               for (const auto& [id, c] : s.scores)
                                 if (c.face) out[id] = c.head_pose.yaw_rad;
                               return out;
                             })
      .def(
          "as_list",
          [](const CameraSelection& s) {
            return std::vector<int>{s.id, s.state};
          },
          "[id, state] as the seed's /cameraSelection/cameraID:o port");

  py::class_<CameraSelector>(m, "CameraSelector", R"doc(
Best camera by face confidence score with hysteresis (report 001 §5.1.1).

score = detection^w_detection * max(cos angle, 0)^w_yaw * exp(-(r/shape_sigma)^2)^w_shape, r the
rms residual of a similarity fit onto the frontal template per pupil distance; angle = |yaw|
(options.frontal_measure = FrontalMeasure.yaw, the default) or the angle between the face's
forward axis and the ray to the camera centre (FrontalMeasure.line_of_sight).

Parameters
----------
cameras : dict {camera_id: (3, 3) K}
options : CameraSelectorOptions
)doc")
      .def(py::init([](const std::map<int, Eigen::Matrix3d>& cameras,
                       const std::optional<CameraSelectorOptions>& options) {
             std::map<int, geometry::Intrinsics<double>> intrinsics;
             for (const auto& [id, K] : cameras) intrinsics[id] = intrinsics_from(K, "cameras");
             return CameraSelector(intrinsics, options.value_or(CameraSelectorOptions()));
           }),
           py::arg("cameras"), py::arg("options") = py::none())
      .def(
          "update",
          [](CameraSelector& self, const py::dict& views) {
            std::map<int, CameraObservation> observations;
            for (const auto& [key, value] : views) {
              const int id = key.cast<int>();
              CameraObservation obs;
              if (!value.is_none()) {
                if (py::isinstance<py::tuple>(value)) {
                  const auto pair = value.cast<py::tuple>();
                  require(pair.size() == 2, "views",
                          "a tuple value must be (landmarks, detection_confidence)");
                  obs.landmarks = landmarks_from(pair[0], "views");
                  obs.detection_confidence = pair[1].cast<double>();
                } else {
                  obs.landmarks = landmarks_from(py::reinterpret_borrow<py::object>(value), "views");
                }
              }
              observations[id] = obs;
            }
            return self.update(observations);
          },
          py::arg("views"), R"doc(
Scores one frame set and updates the selection.

Parameters
----------
views : dict {camera_id: landmarks (N, 2) | (landmarks, detection_confidence) | None}
    None or a missing camera means no face in that view. Images are not accepted yet (no
    landmark detector in this module yet): detect and fit landmarks first.

Returns
-------
CameraSelection with id, state ([id, state] via as_list(); state 0 when no camera sees a face).
)doc")
      .def("reset", &CameraSelector::reset);
}

void register_tracker(py::module_ m) {
  py::class_<FaceTrackerOptions>(m, "FaceTrackerOptions", "Options of FaceTracker (face_tracker.hpp).")
      .def(py::init(&options_from_kwargs<FaceTrackerOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("detect_every", &FaceTrackerOptions::detect_every, "frames between full detections")
      .def_readwrite("min_confidence", &FaceTrackerOptions::min_confidence,
                     "tracking confidence below which the frame re-detects")
      .def_readwrite("max_forward_backward_px", &FaceTrackerOptions::max_forward_backward_px)
      .def_readwrite("klt_window_px", &FaceTrackerOptions::klt_window_px)
      .def_readwrite("klt_pyramid_levels", &FaceTrackerOptions::klt_pyramid_levels)
      .def_readwrite("tracking_margin", &FaceTrackerOptions::tracking_margin)
      .def_readwrite("detector", &FaceTrackerOptions::detector,
                     "FaceDetectorOptions of the detection stage (max_detection_width_px = 640)")
      .def_readwrite("landmark_model", &FaceTrackerOptions::landmark_model,
                     "SDM model file ('' : LandmarkDetector.default()'s)")
      .def("check", &FaceTrackerOptions::check);

  py::class_<FaceTrackerResult>(m, "FaceTrackerResult")
      .def_property_readonly("stage",
                             [](const FaceTrackerResult& r) { return std::string(to_string(r.stage)); })
      .def_property_readonly("landmarks",
                             [](const FaceTrackerResult& r) -> py::object {
                               if (!r.has_face()) return py::none();
                               return py::cast(Eigen::MatrixX2d(r.landmarks));
                             })
      .def_property_readonly("box",
                             [](const FaceTrackerResult& r) -> py::object {
                               if (!r.has_face()) return py::none();
                               return py::make_tuple(r.box.x, r.box.y, r.box.width, r.box.height);
                             })
      .def_readonly("confidence", &FaceTrackerResult::confidence)
      .def_readonly("tracking_confidence", &FaceTrackerResult::tracking_confidence)
      .def_readonly("time_ms", &FaceTrackerResult::time_ms)
      .def("__repr__", [](const FaceTrackerResult& r) {
        return "FaceTrackerResult(stage='" + std::string(to_string(r.stage)) +
               "', confidence=" + std::to_string(r.confidence) + ", time_ms=" + std::to_string(r.time_ms) +
               ")";
      });

  py::class_<FaceTracker>(m, "FaceTracker", R"doc(
Detection and tracking stages on one camera's frames (issue 4).

Detection (cascade + SDM fit) every ``detect_every`` frames, after a lost face, or when the
tracking confidence falls below ``min_confidence``; in between, pyramidal KLT of the previous
68 landmarks with a forward-backward check, then one SDM refine. Tracking confidence = the
fraction of points whose backward track returns within 1 px. Not thread-safe; one per camera.
)doc")
      .def(py::init([](const std::optional<FaceTrackerOptions>& options) {
             FaceTrackerOptions o = options.value_or(FaceTrackerOptions());
             if (o.landmark_model.empty()) o.landmark_model = default_model_path();
             return std::make_unique<FaceTracker>(o);
           }),
           py::arg("options") = py::none())
      .def(
          "update",
          [](FaceTracker& self, const py::array& image) {
            const cv::Mat view = mat_view(image, "image", {CV_8U}, {1, 3, 4});
            py::gil_scoped_release release;
            return self.update(view);
          },
          py::arg("image"), R"doc(
One frame: (H, W) grey or (H, W, 3) BGR uint8.

Returns
-------
FaceTrackerResult: stage ("detection", "tracking" or "lost"), landmarks ((68, 2) or None),
box ((x, y, w, h) or None), confidence, tracking_confidence (-1 when tracking did not run),
time_ms (steady-clock time of the stage(s) run).

Raises
------
ValueError
    empty image or wrong dtype / channels.
)doc")
      .def("reset", &FaceTracker::reset, "Forget the face: the next update detects.")
      .def("set_expected_face_px", &FaceTracker::set_expected_face_px, py::arg("point_px"),
           "Where the face that matters is expected (pixels, e.g. the child's head projected); None: "
           "none. A detection takes the face there of several (else the detector's first).");
}

}  // namespace
}  // namespace rigsense::python

PYBIND11_MODULE(_face_frontend, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense face front end: detection, landmarks, head pose, camera scoring and selection";
  rigsense::python::register_detection(m);
  rigsense::python::register_checked_detection(m);
  rigsense::python::neural_face_bindings::register_neural_face_detector(m);
  rigsense::python::register_landmarks(m);
  rigsense::python::register_pose(m);
  rigsense::python::register_selection(m);
  rigsense::python::register_tracker(m);
}
