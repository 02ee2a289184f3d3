#pragma once
// rigsense._body: the pose network and keypoint lifting (include/rigsense/body/pose_estimator.hpp,
// lift_keypoints.hpp). Included by body.cpp, registered from register_body.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "module_common.hpp"
#include "numpy_views.hpp"
#include "options_arguments.hpp"
#include "packaged_model.hpp"
#include "rigsense/body/lift_keypoints.hpp"
#include "rigsense/body/pose_estimator.hpp"
#include "rigsense/body/pose_skeleton.hpp"

namespace rigsense::python {
namespace pose_bindings {
namespace py = pybind11;
using namespace rigsense::body;

/// The folder of the pose models: $RIGSENSE_POSE_MODEL_DIR, else rigsense/models/pose beside the
/// package when a copy is there, else the source tree's models/pose (default_pose_model_dir()).
inline std::string model_dir() {
  return packaged_model_dir("RIGSENSE_POSE_MODEL_DIR", "pose", "pose_detection.onnx",
                            [] { return default_pose_model_dir(); });
}

inline py::array_t<double> keypoints_array(const Keypoints2d& k) {
  py::array_t<double> out(std::vector<py::ssize_t>{k.rows(), 3});
  std::copy(k.data(), k.data() + k.size(), out.mutable_data());
  return out;
}

inline py::tuple roi_tuple(const PoseRoi& r) {
  return py::make_tuple(r.centre_px.x(), r.centre_px.y(), r.size_px, r.rotation_rad);
}

inline PoseRoi roi_of(const py::sequence& s) {
  require(py::len(s) == 4, "roi", "must be (centre_x, centre_y, size, rotation_rad), got ", py::len(s),
          " values");
  PoseRoi r;
  r.centre_px = {s[0].cast<double>(), s[1].cast<double>()};
  r.size_px = s[2].cast<double>();
  r.rotation_rad = s[3].cast<double>();
  return r;
}

inline void register_pose(py::module_& m) {
  py::class_<PoseEstimatorOptions>(m, "PoseEstimatorOptions",
                                   "Options of PoseEstimator (pose_estimator.hpp).")
      .def(py::init(&options_from_kwargs<PoseEstimatorOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("model_dir", &PoseEstimatorOptions::model_dir)
      .def_property(
          "variant",
          [](const PoseEstimatorOptions& o) { return std::string(pose_model_variant_name(o.variant)); },
          [](PoseEstimatorOptions& o, const std::string& name) {
            o.variant = pose_model_variant_from_name(name);
          })
      .def_readwrite("detection_threshold", &PoseEstimatorOptions::detection_threshold)
      .def_readwrite("presence_threshold", &PoseEstimatorOptions::presence_threshold)
      .def_readwrite("nms_iou", &PoseEstimatorOptions::nms_iou)
      .def_readwrite("roi_scale", &PoseEstimatorOptions::roi_scale)
      .def_readwrite("max_people", &PoseEstimatorOptions::max_people)
      .def_readwrite("detector_tiles", &PoseEstimatorOptions::detector_tiles)
      .def_readwrite("refine_from_heatmap", &PoseEstimatorOptions::refine_from_heatmap)
      .def_readwrite("detection_passes", &PoseEstimatorOptions::detection_passes)
      .def_readwrite("redetect_interval", &PoseEstimatorOptions::redetect_interval)
      .def_readwrite("empty_redetect_interval", &PoseEstimatorOptions::empty_redetect_interval)
      .def_readwrite("threads", &PoseEstimatorOptions::threads)
      .def("check", &PoseEstimatorOptions::check);

  py::class_<DetectedPerson>(m, "DetectedPerson", "One person: keypoints (K, 3) x, y, confidence in pixels.")
      .def_property_readonly("keypoints",
                             [](const DetectedPerson& p) { return keypoints_array(p.keypoints); })
      .def_property_readonly("names", [](const DetectedPerson& p) { return p.names(); })
      .def_property_readonly(
          "box",
          [](const DetectedPerson& p) { return py::make_tuple(p.box.x, p.box.y, p.box.width, p.box.height); })
      .def_readonly("score", &DetectedPerson::score)
      .def_readonly("detection_score", &DetectedPerson::detection_score)
      .def_property_readonly("roi", [](const DetectedPerson& p) { return roi_tuple(p.roi); })
      .def_property_readonly("next_roi", [](const DetectedPerson& p) { return roi_tuple(p.next_roi); })
      .def("__repr__", [](const DetectedPerson& p) {
        return "DetectedPerson(score=" + std::to_string(p.score) +
               ", keypoints=" + std::to_string(p.keypoints.rows()) + ")";
      });

  py::class_<PoseEstimator>(m, "PoseEstimator",
                            "BlazePose person detector + landmark network by OpenCV dnn (docs/body-pose.md).")
      .def(py::init([](const PoseEstimatorOptions& o) {
             PoseEstimatorOptions options = o;
             if (options.model_dir.empty()) options.model_dir = model_dir();
             return PoseEstimator(options);
           }),
           py::arg("options") = PoseEstimatorOptions())
      .def_static(
          "default",
          [](const std::string& variant) {
            PoseEstimatorOptions options;
            options.variant = pose_model_variant_from_name(variant);
            options.model_dir = model_dir();
            return PoseEstimator(options);
          },
          py::arg("variant") = "full")
      .def(
          "detect",
          [](PoseEstimator& self, const py::array& bgr) {
            const cv::Mat image = mat_view(bgr, "bgr", {CV_8U}, {1, 3});
            py::gil_scoped_release release;
            return self.detect(image);
          },
          py::arg("bgr"))
      .def(
          "track",
          [](PoseEstimator& self, const py::array& bgr) {
            const cv::Mat image = mat_view(bgr, "bgr", {CV_8U}, {1, 3});
            py::gil_scoped_release release;
            return self.track(image);
          },
          py::arg("bgr"))
      .def("reset_tracking", &PoseEstimator::reset_tracking)
      .def_property_readonly("detector_runs", &PoseEstimator::detector_runs,
                             "How many times the person detector has run (detect, track)")
      .def(
          "landmarks_in",
          [](PoseEstimator& self, const py::array& bgr, const py::sequence& roi) {
            const cv::Mat image = mat_view(bgr, "bgr", {CV_8U}, {1, 3});
            const PoseRoi r = roi_of(roi);
            py::gil_scoped_release release;
            return self.landmarks_in(image, r);
          },
          py::arg("bgr"), py::arg("roi"))
      .def_property_readonly("options", &PoseEstimator::options);

  m.def(
      "skeleton_from_pose",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& joints,
         const py::object& joint_set, double tracked_confidence, double min_confidence) {
        require(joints.ndim() == 2 && joints.shape(1) == 4, "joints",
                "must be a (33, 4) array (lift_keypoints)");
        const JointSet set = py::isinstance<JointSet>(joint_set)
                                 ? joint_set.cast<JointSet>()
                                 : joint_set_from_name(joint_set.cast<std::string>());
        PoseSkeletonOptions o;
        o.tracked_confidence = tracked_confidence;
        o.min_confidence = min_confidence;
        const Skeleton s =
            skeleton_from_pose(Eigen::Map<const Joints3dc>(joints.data(), joints.shape(0), 4), set, 0, 0, o);
        py::array_t<double> xyz(std::vector<py::ssize_t>{s.size(), 3});
        py::array_t<std::uint8_t> states(std::vector<py::ssize_t>{s.size()});
        py::array_t<double> confidence(std::vector<py::ssize_t>{s.size()});
        for (int j = 0; j < s.size(); ++j) {
          for (int c = 0; c < 3; ++c) xyz.mutable_at(j, c) = s.usable(j) ? s.positions_m(j, c) : std::nan("");
          states.mutable_at(j) = std::uint8_t(s.states[std::size_t(j)]);
          confidence.mutable_at(j) = s.confidence(j);
        }
        py::dict out;
        out["joints"] = xyz;
        out["states"] = states;
        out["confidence"] = confidence;
        return out;
      },
      py::arg("joints"), py::arg("joint_set") = "upper_body", py::arg("tracked_confidence") = 0.5,
      py::arg("min_confidence") = 0.1,
      "(33, 4) lifted keypoints -> {'joints': (J, 3) m (NaN: not tracked), 'states': (J,) uint8, "
      "'confidence': (J,)} "
      "of a joint set (pose_skeleton.hpp).");
  m.def("pose_keypoint_names", &pose_keypoint_names,
        "The 33 keypoint names, COCO's where COCO has the joint.");
  m.def(
      "roi_from_box",
      [](const py::sequence& box, double scale) {
        require(py::len(box) == 4, "box", "must be (x, y, width, height)");
        return roi_tuple(roi_from_box(cv::Rect2d(box[0].cast<double>(), box[1].cast<double>(),
                                                 box[2].cast<double>(), box[3].cast<double>()),
                                      scale));
      },
      py::arg("box"), py::arg("scale") = 1.25);
  m.def("default_pose_model_dir", &model_dir);
  m.def("pose_depth_offsets_m", &pose_depth_offsets_m, py::arg("keypoint_count"));
  m.def(
      "lift_keypoints",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& keypoints,
         const py::array& depth_m, const Eigen::Matrix3d& K,
         const std::optional<std::vector<double>>& depth_offset_m, int window_radius_px,
         double background_margin_m, const std::optional<Eigen::Vector4d>& table_plane) {
        require(keypoints.ndim() == 2 && keypoints.shape(1) == 3, "keypoints_xyc", "must be a (K, 3) array");
        const cv::Mat depth = mat_view(depth_m, "depth_m", {CV_32F}, {1});
        KeypointsXyc k = Eigen::Map<const KeypointsXyc>(keypoints.data(), keypoints.shape(0), 3);
        LiftOptions o;
        o.window_radius_px = window_radius_px;
        o.background_margin_m = background_margin_m;
        if (depth_offset_m) o.depth_offset_m = *depth_offset_m;
        o.table_plane = table_plane;
        Joints3dc out;
        {
          py::gil_scoped_release release;
          out = lift_keypoints(k, depth, K, o);
        }
        py::array_t<double> result(std::vector<py::ssize_t>{out.rows(), 4});
        std::copy(out.data(), out.data() + out.size(), result.mutable_data());
        return result;
      },
      py::arg("keypoints_xyc"), py::arg("depth_m"), py::arg("K"), py::arg("depth_offset_m") = py::none(),
      py::arg("window_radius_px") = 4, py::arg("background_margin_m") = 0.5,
      py::arg("table_plane") = py::none(),
      R"doc(Keypoints (K, 3) x, y, confidence + a registered depth image (float32 metres, NaN/0 = none) + the
pinhole K (3, 3) -> (K, 4) x, y, z metres in the camera frame + confidence, NaN where no depth.
Nearest depth cluster in a window, background rejection, per-joint offset along the ray to the
joint centre (docs/body-pose.md, "Lifting").)doc");
}

}  // namespace pose_bindings
}  // namespace rigsense::python
