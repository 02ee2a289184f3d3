// rigsense._geometry_pose: camera pose from 2D-3D pairs (include/rigsense/geometry/{epnp,pnp_refine,
// pnp_resampled,pnp_robust,posit,p3p}.hpp) and rig calibration (rig_calibration.hpp).
// Arrays come in as numpy (N, 3) / (N, 2) or OpenCV's (N, 1, 3) / (N, 1, 2), K (3, 3) and
// OpenCV's 4, 5 or 8 distortion coefficients (the pixels are undistorted before solving);
// anything else raises ValueError naming the argument, the expected and the received shape.
// RigidTransform is rigsense._geometry's type.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <optional>
#include <sstream>

#include "array_arguments.hpp"
#include "module_common.hpp"
#include "numpy_views.hpp"
#include "options_arguments.hpp"
#include "rigsense/geometry/epnp.hpp"
#include "rigsense/geometry/p3p.hpp"
#include "rigsense/geometry/pnp_refine.hpp"
#include "rigsense/geometry/pnp_resampled.hpp"
#include "rigsense/geometry/pnp_robust.hpp"
#include "rigsense/geometry/pnp_synthetic.hpp"
#include "rigsense/geometry/posit.hpp"
#include "rigsense/geometry/rig_calibration.hpp"

namespace rigsense::python {
namespace {
namespace py = pybind11;
using namespace rigsense::geometry;
using Transform = RigidTransform<double>;

/// OpenCV's distCoeffs: 4, 5 or 8 numbers (k1 k2 p1 p2 [k3 [k4 k5 k6]]) in any of its layouts,
/// (k,), (1, k) or (k, 1); None or all zeros: no distortion.
std::optional<Distortion<double>> distortion_argument(const py::object& object,
                                                      const char* name = "dist_coeffs") {
  if (object.is_none()) return std::nullopt;
  const DoubleArray array = DoubleArray::ensure(object);
  const py::ssize_t k = array ? array.size() : 0;
  const bool vector_like =
      bool(array) &&
      (array.ndim() == 1 || (array.ndim() == 2 && (array.shape(0) == 1 || array.shape(1) == 1)));
  require(vector_like && (k == 4 || k == 5 || k == 8), name,
          "must be OpenCV's 4, 5 or 8 distortion coefficients (k1, k2, p1, p2[, k3[, k4, k5, k6]]) of shape "
          "(k,), (1, k) or (k, 1), got ",
          shape_text(object));
  Distortion<double> distortion;
  for (py::ssize_t i = 0; i < k; ++i) distortion.coefficients[size_t(i)] = array.data()[i];
  distortion.check(name);
  if (distortion.is_zero()) return std::nullopt;
  return distortion;
}

/// The pixels, undistorted (PinholeCamera::undistort_pixel: where a camera with the same K and
/// no distortion sees them) when there are distortion coefficients; else a view of the array.
struct PixelsArgument {
  RowsArgument<2> given;
  PnPPixels<double> undistorted;
  bool distorted = false;

  PixelsArgument(const py::object& object, const char* name, const Intrinsics<double>& intrinsics,
                 const std::optional<Distortion<double>>& distortion)
      : given(object, name) {
    if (!distortion) return;
    distorted = true;
    const PinholeCamera<double> camera(intrinsics, *distortion);
    const auto pixels = given.rows();
    undistorted.resize(pixels.rows(), 2);
    for (Eigen::Index i = 0; i < pixels.rows(); ++i) {
      const Eigen::Vector2d pixel = pixels.row(i).transpose();
      if (!pixel.allFinite()) {  // reported by the solver's own input check
        undistorted.row(i) = pixel.transpose();
        continue;
      }
      const Eigen::Vector2d ideal = camera.undistort_pixel(pixel);
      require(ideal.allFinite(), name, "row ", i, " cannot be undistorted with dist_coeffs");
      undistorted.row(i) = ideal.transpose();
    }
  }
  RowsArgument<2>::View rows() const {
    return distorted ? RowsArgument<2>::View(undistorted.data(), undistorted.rows(), 2) : given.rows();
  }
};

Intrinsics<double> intrinsics_argument(const py::object& object, const char* name = "K") {
  const Eigen::Matrix3d K = matrix3_argument(object, name);
  try {
    return Intrinsics<double>::from_matrix(K);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(name) + ": " + e.what());
  }
}

RobustLoss loss_from(const std::string& name) {
  if (name == "squared") return RobustLoss::squared;
  if (name == "huber") return RobustLoss::huber;
  if (name == "cauchy") return RobustLoss::cauchy;
  throw InvalidArgument("loss: must be 'squared', 'huber' or 'cauchy', got '" + name + "'");
}

/// The pose of a successful result; ValueError with the result's message otherwise.
const Pose<double>& successful_pose(const PoseResult<double>& result) {
  require(result.success, "pose", "success is False (", result.message, "); check success before using it");
  return result.pose;
}

/// A Pose, or the pose of a successful PoseResult (what epnp returns).
Pose<double> pose_argument(const py::object& object, const char* name) {
  if (py::isinstance<PoseResult<double>>(object))
    return successful_pose(object.cast<const PoseResult<double>&>());
  require(py::isinstance<Pose<double>>(object), name, "must be a Pose or a PoseResult, got ",
          std::string(py::str(py::type::of(object).attr("__name__"))));
  return object.cast<Pose<double>>();
}

/// Pickled as (R, t): the transform is rebuilt through RigidTransform's own checks.
py::tuple pose_state(const Pose<double>& pose) {
  return py::make_tuple(Eigen::Matrix3d(pose.R()), Eigen::Vector3d(pose.t()));
}
Pose<double> pose_from_state(const py::tuple& state, const char* name) {
  require(state.size() == 2, name, "pickled pose must be (R, t), got ", state.size(), " fields");
  return Pose<double>{Transform(state[0].cast<Eigen::Matrix3d>(), state[1].cast<Eigen::Vector3d>())};
}

std::string format_pose(const Pose<double>& pose) {
  std::ostringstream out;
  const Eigen::IOFormat f(6, 0, ", ", "; ", "", "", "[", "]");
  out << "Pose(cam_from_world: R=" << pose.R().format(f) << ", t=" << pose.t().transpose().format(f) << ")";
  return out.str();
}

void register_pose(py::module_ m) {
  py::class_<Pose<double>>(m, "Pose", R"doc(
A camera pose, ``cam_from_world``: ``x_cam = R x_world + t`` (OpenCV's solvePnP direction).

Report 001 eq 5-3 ``P = R P' + t`` is the inverse, ``world_from_cam``.
)doc")
      .def(py::init([](const Transform& cam_from_world) { return Pose<double>{cam_from_world}; }),
           py::arg("cam_from_world"))
      .def(py::init([](const PoseResult<double>& result) { return successful_pose(result); }),
           py::arg("result"), "The pose of a successful PoseResult (ValueError when success is False).")
      .def_property_readonly("R", &Pose<double>::R, "(3, 3) rotation of cam_from_world")
      .def_property_readonly("t", &Pose<double>::t, "(3,) translation of cam_from_world, metres")
      .def_readonly("cam_from_world", &Pose<double>::cam_from_world)
      .def_property_readonly("world_from_cam", &Pose<double>::world_from_cam)
      .def_property_readonly("centre_in_world", &Pose<double>::centre_in_world, "camera centre -R^T t")
      .def("__repr__", &format_pose)
      .def(py::pickle([](const Pose<double>& pose) { return pose_state(pose); },
                      [](const py::tuple& state) { return pose_from_state(state, "Pose"); }));

  py::class_<PoseResult<double>>(m, "PoseResult", R"doc(
What every pose estimator returns. ``success`` False (see ``message``) means: do not use ``pose``.

``inlier_mask`` (N,) bool, ``reprojection_errors_px`` (N,) float64 (inf behind the camera),
``iterations`` (loops / hypotheses / LM steps / POSIT rounds), ``num_inliers``,
``rms_inlier_error_px``.
)doc")
      .def_readonly("success", &PoseResult<double>::success)
      .def_readonly("pose", &PoseResult<double>::pose)
      .def_readonly("inlier_mask", &PoseResult<double>::inlier_mask)
      .def_readonly("reprojection_errors_px", &PoseResult<double>::reprojection_errors_px)
      .def_readonly("num_inliers", &PoseResult<double>::num_inliers)
      .def_readonly("iterations", &PoseResult<double>::iterations)
      .def_readonly("rms_inlier_error_px", &PoseResult<double>::rms_inlier_error_px)
      .def_readonly("message", &PoseResult<double>::message)
      // Pose's own accessors, so a result stands where a Pose did (epnp returned a bare Pose
      // until issue 29): they raise ValueError with the message when success is False, where a
      // bare pose would be a silent wrong number.
      .def_property_readonly(
          "R", [](const PoseResult<double>& r) { return successful_pose(r).R(); },
          "pose.R; raises ValueError when success is False")
      .def_property_readonly(
          "t", [](const PoseResult<double>& r) { return successful_pose(r).t(); },
          "pose.t; raises ValueError when success is False")
      .def_property_readonly(
          "cam_from_world", [](const PoseResult<double>& r) { return successful_pose(r).cam_from_world; },
          "pose.cam_from_world; raises ValueError when success is False")
      .def_property_readonly(
          "world_from_cam", [](const PoseResult<double>& r) { return successful_pose(r).world_from_cam(); },
          "pose.world_from_cam; raises ValueError when success is False")
      .def_property_readonly(
          "centre_in_world", [](const PoseResult<double>& r) { return successful_pose(r).centre_in_world(); },
          "pose.centre_in_world; raises ValueError when success is False")
      .def("__bool__", [](const PoseResult<double>& r) { return r.success; })
      .def(py::pickle(
          [](const PoseResult<double>& r) {
            return py::make_tuple(r.success, pose_state(r.pose), r.inlier_mask, r.reprojection_errors_px,
                                  r.num_inliers, r.iterations, r.rms_inlier_error_px, r.message);
          },
          [](const py::tuple& state) {
            require(state.size() == 8, "PoseResult", "pickled state must have 8 fields, got ", state.size());
            PoseResult<double> r;
            r.success = state[0].cast<bool>();
            r.pose = pose_from_state(state[1].cast<py::tuple>(), "PoseResult");
            r.inlier_mask = state[2].cast<PnPMask>();
            r.reprojection_errors_px = state[3].cast<Eigen::VectorXd>();
            r.num_inliers = state[4].cast<int>();
            r.iterations = state[5].cast<int>();
            r.rms_inlier_error_px = state[6].cast<double>();
            r.message = state[7].cast<std::string>();
            return r;
          }))
      .def("__repr__", [](const PoseResult<double>& r) {
        std::ostringstream out;
        out << "PoseResult(success=" << (r.success ? "True" : "False") << ", inliers=" << r.num_inliers << "/"
            << r.inlier_mask.size() << ", iterations=" << r.iterations << ", " << format_pose(r.pose);
        if (!r.message.empty()) out << ", message='" << r.message << "'";
        out << ")";
        return out.str();
      });

  py::class_<RobustPnPOptions>(m, "RobustPnPOptions", R"doc(
Options of solve_pnp_robust (LO-MSAC over Lambda Twist P3P samples). Fields: threshold_px (8),
noise_sigma_px (0: unknown; when positive the threshold is the inlier_probability (0.99)
quantile of an inlier's error, noise_sigma_px * sqrt(-2 ln(1 - p)) = 3.03 sigma, and
threshold_px is not used), confidence (0.9999), min_iterations (10), max_iterations (10000),
min_inliers (6), seed (0), sprt (True: SPRT hypothesis verification for n >= 50),
local_optimisation (True), local_refinement_iterations (2), refinement_max_iterations (50).
inlier_threshold() is the threshold in use.
)doc")
      .def(py::init(&options_from_kwargs<RobustPnPOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("threshold_px", &RobustPnPOptions::threshold_px)
      .def_readwrite("noise_sigma_px", &RobustPnPOptions::noise_sigma_px)
      .def_readwrite("inlier_probability", &RobustPnPOptions::inlier_probability)
      .def("inlier_threshold", &RobustPnPOptions::inlier_threshold, "The inlier threshold tau in pixels.")
      .def_readwrite("confidence", &RobustPnPOptions::confidence)
      .def_readwrite("min_iterations", &RobustPnPOptions::min_iterations)
      .def_readwrite("max_iterations", &RobustPnPOptions::max_iterations)
      .def_readwrite("min_inliers", &RobustPnPOptions::min_inliers)
      .def_readwrite("seed", &RobustPnPOptions::seed)
      .def_readwrite("sprt", &RobustPnPOptions::sprt)
      .def_readwrite("local_optimisation", &RobustPnPOptions::local_optimisation)
      .def_readwrite("local_refinement_iterations", &RobustPnPOptions::local_refinement_iterations)
      .def_property(
          "refinement_max_iterations", [](const RobustPnPOptions& o) { return o.refinement.max_iterations; },
          [](RobustPnPOptions& o, int value) { o.refinement.max_iterations = value; })
      .def("check", &RobustPnPOptions::check, "Raises ValueError naming the bad field.");

  m.def(
      "epnp",
      [](const py::object& points_world, const py::object& pixels, const py::object& K, bool gauss_newton,
         int control_point_signs, const py::object& dist_coeffs) {
        const RowsArgument<3> points(points_world, "points_world");
        const Intrinsics<double> intrinsics = intrinsics_argument(K);
        const PixelsArgument image(pixels, "pixels", intrinsics, distortion_argument(dist_coeffs));
        EPnPOptions options;
        options.gauss_newton = gauss_newton;
        options.control_point_signs = control_point_signs;
        options.check();
        PoseResult<double> result;
        {
          py::gil_scoped_release release;
          result = epnp<double>(points.rows(), image.rows(), intrinsics, options);
        }
        return result;
      },
      py::arg("points_world"), py::arg("pixels"), py::arg("K"), py::arg("gauss_newton") = true,
      py::arg("control_point_signs") = 0, py::arg("dist_coeffs") = py::none(), R"doc(
EPnP (Lepetit, Moreno-Noguer, Fua 2009): cam_from_world from n >= 4 pairs, non-planar or planar.

Each point is X_i = sum_j alpha_ij c_j (4 control points, 3 when planar); the camera-frame
control points are sum_k beta_k v_k over the null space of M^T M (eqs 7-8), the betas fixed by
the control-point distances (eqs 9-13) for N = 1..4 and polished by Gauss-Newton (§3.4).

Parameters
----------
points_world : (N, 3) or OpenCV's (N, 1, 3), metres
pixels : (N, 2) or (N, 1, 2), pixels (u, v)
K : (3, 3) camera matrix
gauss_newton : polish the betas (default True)
control_point_signs : 3-bit mask; bit j puts control point j+1 on the negative side of PCA
    axis j. Under noise the answer depends on it (docs/geometry-pose.md); 0 is rigsense's fixed choice.
dist_coeffs : None, or OpenCV's 4, 5 or 8 coefficients (k1, k2, p1, p2[, k3[, k4, k5, k6]]);
    the pixels are undistorted first (PinholeCamera.undistort_pixel), so reprojection_errors_px
    are in the undistorted image. Every PnP function here takes it.

Returns
-------
PoseResult: success False with a message for coincident or collinear points, or when no pose
puts every point in front of the camera (an expected miss). It has Pose's R, t,
cam_from_world, world_from_cam and centre_in_world (they raise ValueError when success is
False) and converts to a Pose (refine_pose takes it). Raises ValueError, naming the argument,
for bad shapes, NaN or fewer than 4 pairs.
)doc");

  m.def(
      "refine_pose",
      [](const py::object& initial_object, const py::object& points_world, const py::object& pixels,
         const py::object& K, const std::string& loss, double loss_scale_px, int max_iterations,
         std::optional<PnPMask> mask, const py::object& dist_coeffs) {
        const RowsArgument<3> points(points_world, "points_world");
        const Intrinsics<double> intrinsics = intrinsics_argument(K);
        const PixelsArgument image(pixels, "pixels", intrinsics, distortion_argument(dist_coeffs));
        const Pose<double> initial = pose_argument(initial_object, "pose");
        PoseRefinementOptions options;
        options.loss = loss_from(loss);
        options.loss_scale_px = loss_scale_px;
        options.max_iterations = max_iterations;
        py::gil_scoped_release release;
        return refine_pose<double>(initial, points.rows(), image.rows(), intrinsics, options,
                                   mask.value_or(PnPMask()));
      },
      py::arg("pose"), py::arg("points_world"), py::arg("pixels"), py::arg("K"), py::arg("loss") = "squared",
      py::arg("loss_scale_px") = 2.0, py::arg("max_iterations") = 50, py::arg("mask") = py::none(),
      py::arg("dist_coeffs") = py::none(), R"doc(
Levenberg-Marquardt on the pixel reprojection error, min sum_i rho(|pi(K(R X_i + t)) - u_i|):
the maximum-likelihood pose under Gaussian pixel noise (what OpenCV's ITERATIVE minimises).

Parameters
----------
pose : the starting Pose, or a successful PoseResult (e.g. from epnp or posit)
loss : 'squared', 'huber' or 'cauchy' (scale loss_scale_px)
mask : optional (N,) bool, the pairs to use

Returns
-------
PoseResult (iterations = LM steps).
)doc");

  m.def(
      "solve_pnp_resampled",
      [](const py::object& points_world, const py::object& pixels, const py::object& K, double threshold_px,
         uint64_t seed, double max_outlier_fraction, double subset_fraction, int max_loops,
         const py::object& dist_coeffs) {
        const RowsArgument<3> points(points_world, "points_world");
        const Intrinsics<double> intrinsics = intrinsics_argument(K);
        const PixelsArgument image(pixels, "pixels", intrinsics, distortion_argument(dist_coeffs));
        ResampledPnPOptions options;
        options.threshold_px = threshold_px;
        options.seed = seed;
        options.max_outlier_fraction = max_outlier_fraction;
        options.subset_fraction = subset_fraction;
        options.max_loops = max_loops;
        py::gil_scoped_release release;
        return solve_pnp_resampled<double>(points.rows(), image.rows(), intrinsics, options);
      },
      py::arg("points_world"), py::arg("pixels"), py::arg("K"), py::arg("threshold_px") = 8.0,
      py::arg("seed") = 0, py::arg("max_outlier_fraction") = 0.4, py::arg("subset_fraction") = 0.6,
      py::arg("max_loops") = 100, py::arg("dist_coeffs") = py::none(), R"doc(
EPnP with resampling as reports 001 §5.2.1 / 000 §2.2.2 describe it: EPnP on all pairs, count
pairs reprojecting worse than threshold_px; while they exceed max_outlier_fraction (40 %) of
all pairs, EPnP again on a random subset_fraction (60 %) of them, up to max_loops.

It almost never finds a clean subset at 30-50 % outliers (docs/geometry-pose.md has the measured
rates); use solve_pnp_robust. success is False when the loop limit ended it.

Returns
-------
PoseResult (iterations = loops).
)doc");

  m.def(
      "solve_pnp_robust",
      [](const py::object& points_world, const py::object& pixels, const py::object& K,
         std::optional<double> threshold_px, std::optional<uint64_t> seed,
         std::optional<RobustPnPOptions> options, const py::object& dist_coeffs) {
        const RowsArgument<3> points(points_world, "points_world");
        const Intrinsics<double> intrinsics = intrinsics_argument(K);
        const PixelsArgument image(pixels, "pixels", intrinsics, distortion_argument(dist_coeffs));
        RobustPnPOptions chosen = options.value_or(RobustPnPOptions{});
        if (threshold_px) chosen.threshold_px = *threshold_px;
        if (seed) chosen.seed = *seed;
        py::gil_scoped_release release;
        return solve_pnp_robust<double>(points.rows(), image.rows(), intrinsics, chosen);
      },
      py::arg("points_world"), py::arg("pixels"), py::arg("K"), py::arg("threshold_px") = py::none(),
      py::arg("seed") = py::none(), py::arg("options") = py::none(), py::arg("dist_coeffs") = py::none(),
      R"doc(
Robust PnP: LO-MSAC over P3P minimal samples, score sum_i min(e_i^2, tau^2), adaptive
hypothesis count k = log(1 - confidence) / log(1 - w^3), local optimisation (a few LM steps on
the inliers) of each new maximum of the inlier count, then LM refinement on the final inliers.
Seeded. With a known pixel noise set options.noise_sigma_px: a tau below 3 sigma drops true
inliers and costs accuracy.

Parameters
----------
threshold_px : inlier threshold tau (default 8; overrides options.threshold_px when given)
seed : random seed (default 0; overrides options.seed when given)
options : RobustPnPOptions

Returns
-------
PoseResult with pose, inlier_mask (N,) bool, iterations (hypotheses drawn), success.
)doc");

  m.def(
      "posit",
      [](const py::object& points_model, const py::object& pixels, const py::object& K, int max_iterations,
         double epsilon_tolerance, int reference_index, const py::object& dist_coeffs) {
        const RowsArgument<3> points(points_model, "points_model");
        const Intrinsics<double> intrinsics = intrinsics_argument(K);
        const PixelsArgument image(pixels, "pixels", intrinsics, distortion_argument(dist_coeffs));
        PositOptions options;
        options.max_iterations = max_iterations;
        options.epsilon_tolerance = epsilon_tolerance;
        options.reference_index = reference_index;
        py::gil_scoped_release release;
        return posit<double>(points.rows(), image.rows(), intrinsics, options);
      },
      py::arg("points_model"), py::arg("pixels"), py::arg("K"), py::arg("max_iterations") = 100,
      py::arg("epsilon_tolerance") = 1e-8, py::arg("reference_index") = 0,
      py::arg("dist_coeffs") = py::none(),
      R"doc(
POSIT (DeMenthon and Davis 1995) for head pose from landmarks and a 3-D face model
(report 001 §3.1). With B = pinv([M_i - M_0]) iterate I = B(x_i(1+eps_i) - x_0),
J = B(y_i(1+eps_i) - y_0), k = i x j, Z_0 = 1/sqrt(|I||J|), eps_i = (M_i - M_0).k / Z_0.

Parameters
----------
points_model : (N, 3) non-coplanar model points, N >= 4 (metres)
pixels : (N, 2) their pixels
K : (3, 3)

Returns
-------
PoseResult (cam_from_model; iterations = POSIT rounds). Refine with refine_pose for the ML pose.
)doc");

  m.def(
      "p3p",
      [](const py::object& points_world, const py::object& bearings) {
        const RowsArgument<3> points(points_world, "points_world", 3);
        const RowsArgument<3> rays(bearings, "bearings", 3);
        std::array<Eigen::Vector3d, 3> X, f;
        for (int i = 0; i < 3; ++i) {
          X[i] = points.rows().row(i).transpose();
          f[i] = rays.rows().row(i).transpose();
        }
        std::array<Transform, 4> poses;
        const int count = p3p<double>(X, f, poses);
        return std::vector<Transform>(poses.begin(), poses.begin() + count);
      },
      py::arg("points_world"), py::arg("bearings"),
      "Up to four cam_from_world poses from 3 points (3, 3) and their bearing rays (3, 3) (Lambda Twist,\n"
      "Persson and Nordberg 2018).");

  m.def(
      "calibrate_rig",
      [](const Rig& rig, const py::array& depth, const py::object& pairs, const std::string& kinect_id,
         const std::string& method, double threshold_px, uint64_t seed, int depth_window_px) {
        std::vector<MarkedPair> marked;
        if (py::isinstance<py::str>(pairs)) {
          marked = load_marked_pairs(pairs.cast<std::string>());
        } else {
          for (const py::handle row : pairs) {
            const auto fields = row.cast<py::sequence>();
            require(fields.size() == 5, "pairs",
                    "rows must be (camera_id, camera_u, camera_v, kinect_u, kinect_v)");
            marked.push_back({fields[0].cast<std::string>(),
                              {fields[1].cast<double>(), fields[2].cast<double>()},
                              {fields[3].cast<double>(), fields[4].cast<double>()}});
          }
        }
        const cv::Mat depth_view = mat_view(depth, "depth", {CV_16U, CV_32F}, {1});
        RigCalibrationOptions options;
        options.kinect_id = kinect_id;
        options.method = pose_method_from_name(method);
        options.robust.threshold_px = options.resampled.threshold_px = threshold_px;
        options.robust.seed = options.resampled.seed = seed;
        options.depth_window_px = depth_window_px;
        RigCalibrationResult result;
        {
          py::gil_scoped_release release;
          result = calibrate_rig(rig, depth_view, marked, options);
        }
        py::list cameras;
        for (const CameraCalibration& camera : result.cameras) {
          py::dict entry;
          entry["camera_id"] = camera.camera_id;
          entry["success"] = camera.success;
          entry["message"] = camera.message;
          entry["estimate"] = camera.estimate;
          entry["kinect_from_cam"] = camera.kinect_from_cam;
          Eigen::VectorXd errors(camera.pairs.size());
          PnPMask inliers(camera.pairs.size()), has_depth(camera.pairs.size());
          for (size_t k = 0; k < camera.pairs.size(); ++k) {
            errors(k) = camera.pairs[k].reprojection_error_px;
            inliers(k) = camera.pairs[k].inlier;
            has_depth(k) = camera.pairs[k].has_depth;
          }
          entry["reprojection_errors_px"] = errors;
          entry["inlier_mask"] = inliers;
          entry["has_depth"] = has_depth;
          cameras.append(entry);
        }
        return py::make_tuple(result.rig, cameras, pair_report_csv(result));
      },
      py::arg("rig"), py::arg("depth"), py::arg("pairs"), py::arg("kinect_id") = "kinect0",
      py::arg("method") = "robust", py::arg("threshold_px") = 8.0, py::arg("seed") = 0,
      py::arg("depth_window_px") = 2, R"doc(
Every camera's pose relative to the Kinect from marked pairs (report 001 §5.2): Kinect depth ->
colour grid, marked Kinect pixels back-projected (eq 5-2), camera pose by robust PnP (or the
reports' 'resampled' EPnP, or plain 'epnp'); the camera's world_from_sensor becomes world_from_cam.

Parameters
----------
rig : Rig (load_rig); its intrinsics of the cameras and the Kinect are used
depth : (H, W) uint16 raw or float32 metres, the Kinect depth (its depth grid if the rig has a
    depth camera, else already registered to colour)
pairs : path of the CSV (camera_id,camera_u,camera_v,kinect_u,kinect_v) or a list of such rows

Returns
-------
(rig, cameras, report_csv): the updated Rig (save with save_rig), one dict per camera
(camera_id, success, message, estimate, kinect_from_cam, reprojection_errors_px, inlier_mask,
has_depth), and the per-pair CSV text.
)doc");

  m.def(
      "synthetic_pnp",
      [](int num_points, double noise_sigma_px, double outlier_fraction, bool planar, uint64_t seed) {
        SyntheticPnPOptions options;
        options.num_points = num_points;
        options.noise_sigma_px = noise_sigma_px;
        options.outlier_fraction = outlier_fraction;
        options.planar = planar;
        const SyntheticPnP problem = make_synthetic_pnp(options, seed);
        py::dict out;
        out["points_world"] = problem.points_world;
        out["pixels"] = problem.pixels;
        out["K"] = problem.intrinsics.matrix();
        out["cam_from_world"] = problem.cam_from_world;
        out["is_outlier"] = problem.is_outlier;
        return out;
      },
      py::arg("num_points") = 20, py::arg("noise_sigma_px") = 0.0, py::arg("outlier_fraction") = 0.0,
      py::arg("planar") = false, py::arg("seed") = 0,
      "The standard synthetic PnP protocol (f = 800, 640x480, points in [-2,2]^2 x [4,8] m): a dict with "
      "points_world, pixels, K, cam_from_world, is_outlier.");
}

}  // namespace
}  // namespace rigsense::python

PYBIND11_MODULE(_geometry_pose, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense pose compiled kernels (use rigsense.geometry)";
  rigsense::python::register_pose(m);
}
