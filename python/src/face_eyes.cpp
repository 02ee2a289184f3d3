// Bindings of the eyes-and-gaze kernels (include/rigsense/face/{eye_region,ido,daugman,
// timm_barth,eye_centre,gaze_*,mutual_gaze}.hpp), extension rigsense._face_eyes.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "array_arguments.hpp"
#include "module_common.hpp"
#include "named_result.hpp"
#include "numpy_views.hpp"
#include "options_arguments.hpp"
#include "packaged_model.hpp"
#include "rigsense/face/eye_centre.hpp"
#include "rigsense/face/eye_region.hpp"
#include "rigsense/face/gaze_angles.hpp"
#include "rigsense/face/gaze_calibration.hpp"
#include "rigsense/face/gaze_ray.hpp"
#include "rigsense/face/mutual_gaze.hpp"
#include "rigsense/face/pupil_refiner.hpp"

namespace rigsense::python {
namespace {
namespace py = pybind11;
using namespace rigsense::face;

// The eye cascade of the last path this thread asked for: loading it on every call cost about
// 2 ms per eye (scripts/eval-eyes --protocol b: 7.91 -> 5.99 ms per eye), and detectMultiScale
// is not re-entrant, so one per thread.
EyeCascadeRegions& cached_eye_cascade(const std::string& path) {
  thread_local std::string cached_path;
  thread_local std::unique_ptr<EyeCascadeRegions> cached;
  if (!cached || cached_path != path) {
    cached = std::make_unique<EyeCascadeRegions>(path);  // a failed load keeps the old pair
    cached_path = path;
  }
  return *cached;
}

cv::Rect region_from(const py::sequence& region) {
  require(py::len(region) == 4, "region", "must be (x, y, w, h), got ", py::len(region), " values");
  double v[4];
  for (int i = 0; i < 4; ++i) {
    v[i] = region[i].cast<double>();
    require(std::isfinite(v[i]), "region", "values must be finite");
  }
  require(v[2] >= 1 && v[3] >= 1, "region", "must have a positive size, got ", v[2], "x", v[3]);
  return {int(std::lround(v[0])), int(std::lround(v[1])), int(std::lround(v[2])), int(std::lround(v[3]))};
}

cv::Point2d point_from(const py::sequence& xy, const char* argument) {
  require(py::len(xy) == 2, argument, "must be (x, y), got ", py::len(xy), " values");
  return {xy[0].cast<double>(), xy[1].cast<double>()};
}

/// The tuple eye_centre returned before issue 29, in its order: what EyeCentreResult unpacks as.
py::tuple result_tuple(const EyeCentreResult& result) {
  return py::make_tuple(result.centre_px.x, result.centre_px.y, result.radius_px, result.confidence);
}

void register_eye_centre_result(py::module_ m) {
  py::class_<EyeCentreResult> cls(m, "EyeCentreResult", R"doc(
What eye_centre (and each eye of eye_centres_in_face) returns.

``success`` False (see ``message``) is a miss: the region was too small, outside the image,
uniform or featureless; ``x``, ``y`` are then the region's centre, ``radius_px`` and
``confidence`` 0 (never NaN). It unpacks as the tuple it replaced,
``x, y, radius, confidence = eye_centre(...)`` (also ``result[0]``, ``len(result) == 4``, and
``==`` with that tuple).
)doc");
  cls.def_readonly("success", &EyeCentreResult::success)
      .def_property_readonly(
          "x", [](const EyeCentreResult& r) { return r.centre_px.x; }, "image pixels, right")
      .def_property_readonly(
          "y", [](const EyeCentreResult& r) { return r.centre_px.y; }, "image pixels, down")
      .def_property_readonly(
          "centre_px", [](const EyeCentreResult& r) { return py::make_tuple(r.centre_px.x, r.centre_px.y); },
          "(x, y)")
      .def_readonly("radius_px", &EyeCentreResult::radius_px, "iris radius (0 for 'gradient' and on a miss)")
      .def_readonly("confidence", &EyeCentreResult::confidence, "in [0, 1]; 0 on a miss")
      .def_property_readonly(
          "message",
          [](const EyeCentreResult& r) {
            return std::string(r.success
                                   ? ""
                                   : "no eye centre in the region (too small, outside the image, uniform "
                                     "or featureless)");
          },
          "why success is False (empty on success)")
      .def("__bool__", [](const EyeCentreResult& r) { return r.success; })
      .def("__repr__", [](const EyeCentreResult& r) {
        return "EyeCentreResult(success=" + std::string(r.success ? "True" : "False") +
               ", x=" + std::string(py::repr(py::float_(r.centre_px.x))) +
               ", y=" + std::string(py::repr(py::float_(r.centre_px.y))) +
               ", radius_px=" + std::string(py::repr(py::float_(r.radius_px))) +
               ", confidence=" + std::string(py::repr(py::float_(r.confidence))) + ")";
      });
  add_tuple_protocol(cls, result_tuple);
  cls.def(py::pickle(
      [](const EyeCentreResult& r) {
        return py::make_tuple(r.success, r.centre_px.x, r.centre_px.y, r.radius_px, r.confidence);
      },
      [](const py::tuple& state) {
        require(state.size() == 5, "EyeCentreResult", "pickled state must have 5 fields, got ", state.size());
        EyeCentreResult r;
        r.success = state[0].cast<bool>();
        r.centre_px = {state[1].cast<double>(), state[2].cast<double>()};
        r.radius_px = state[3].cast<double>();
        r.confidence = state[4].cast<double>();
        return r;
      }));
}

void register_eye_centres(py::module_ m) {
  register_eye_centre_result(m);
  py::enum_<ConvolutionMode>(m, "ConvolutionMode", "How the improved IDO convolves: by FFT or directly.")
      .value("automatic", ConvolutionMode::automatic)
      .value("direct", ConvolutionMode::direct)
      .value("fft", ConvolutionMode::fft);

  py::class_<ImprovedIdoOptions>(m, "ImprovedIdoOptions", "Weights and ranges of the improved IDO (eq 3-3).")
      .def(py::init(&options_from_kwargs<ImprovedIdoOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("r_min_px", &ImprovedIdoOptions::r_min_px)
      .def_readwrite("r_max_px", &ImprovedIdoOptions::r_max_px, "0: both radii from the region width")
      .def_readwrite("r_min_per_region_width", &ImprovedIdoOptions::r_min_per_region_width)
      .def_readwrite("r_max_per_region_width", &ImprovedIdoOptions::r_max_per_region_width)
      .def_readwrite("centre_weight", &ImprovedIdoOptions::centre_weight)
      .def_readwrite("arc_half_angle_deg", &ImprovedIdoOptions::arc_half_angle_deg)
      .def_readwrite("ring_thickness_px", &ImprovedIdoOptions::ring_thickness_px)
      .def_readwrite("denominator_offset", &ImprovedIdoOptions::denominator_offset)
      .def_readwrite("pre_blur_sigma_px", &ImprovedIdoOptions::pre_blur_sigma_px)
      .def_readwrite("glint_removal_radius_px", &ImprovedIdoOptions::glint_removal_radius_px)
      .def_readwrite("centre_blur_sigma_px", &ImprovedIdoOptions::centre_blur_sigma_px)
      .def_readwrite("black_level_percentile", &ImprovedIdoOptions::black_level_percentile)
      .def_readwrite("position_prior_weight", &ImprovedIdoOptions::position_prior_weight,
                     "weight of the Gaussian position prior after eq 3-3 (0: plain eq 3-3)")
      .def_readwrite("position_prior_sigma_per_region_size",
                     &ImprovedIdoOptions::position_prior_sigma_per_region_size,
                     "the prior's sigma as a share of the region's width and height")
      .def_readwrite("subpixel", &ImprovedIdoOptions::subpixel)
      .def_readwrite("min_contrast", &ImprovedIdoOptions::min_contrast)
      .def_readwrite("contrast_for_full_confidence", &ImprovedIdoOptions::contrast_for_full_confidence)
      .def_readwrite("convolution", &ImprovedIdoOptions::convolution)
      .def("check", &ImprovedIdoOptions::check, "Raises ValueError naming a bad field.");

  py::class_<DaugmanOptions>(m, "DaugmanOptions", "The classic Daugman IDO (eq 3-1/3-2).")
      .def(py::init(&options_from_kwargs<DaugmanOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("r_min_px", &DaugmanOptions::r_min_px)
      .def_readwrite("r_max_px", &DaugmanOptions::r_max_px)
      .def_readwrite("r_min_per_region_width", &DaugmanOptions::r_min_per_region_width)
      .def_readwrite("r_max_per_region_width", &DaugmanOptions::r_max_per_region_width)
      .def_readwrite("radius_step_px", &DaugmanOptions::radius_step_px)
      .def_readwrite("angle_step_deg", &DaugmanOptions::angle_step_deg)
      .def_readwrite("arc_half_angle_deg", &DaugmanOptions::arc_half_angle_deg)
      .def_readwrite("gaussian_sigma_steps", &DaugmanOptions::gaussian_sigma_steps)
      .def_readwrite("pre_blur_sigma_px", &DaugmanOptions::pre_blur_sigma_px)
      .def_readwrite("subpixel", &DaugmanOptions::subpixel)
      .def_readwrite("min_contrast", &DaugmanOptions::min_contrast)
      .def_readwrite("contrast_for_full_confidence", &DaugmanOptions::contrast_for_full_confidence)
      .def("check", &DaugmanOptions::check);

  py::class_<TimmBarthOptions>(m, "TimmBarthOptions", "Gradient means of Timm and Barth 2011.")
      .def(py::init(&options_from_kwargs<TimmBarthOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("scaled_width_px", &TimmBarthOptions::scaled_width_px)
      .def_readwrite("gradient_margin_per_region_width", &TimmBarthOptions::gradient_margin_per_region_width)
      .def_readwrite("gradient_threshold_std", &TimmBarthOptions::gradient_threshold_std)
      .def_readwrite("weight_blur_sigma_px", &TimmBarthOptions::weight_blur_sigma_px)
      .def_readwrite("use_dark_centre_weight", &TimmBarthOptions::use_dark_centre_weight)
      .def_readwrite("subpixel", &TimmBarthOptions::subpixel)
      .def_readwrite("objective_for_full_confidence", &TimmBarthOptions::objective_for_full_confidence)
      .def("check", &TimmBarthOptions::check);

  m.def(
      "eye_region_from_corners",
      [](const py::sequence& outer_xy, const py::sequence& inner_xy, double width_per_corner_distance,
         double height_per_corner_distance, double up_shift_per_corner_distance) {
        EyeRegionFromCornersOptions options{width_per_corner_distance, height_per_corner_distance,
                                            up_shift_per_corner_distance};
        const cv::Rect r = eye_region_from_corners(point_from(outer_xy, "outer_xy"),
                                                   point_from(inner_xy, "inner_xy"), options);
        return py::make_tuple(r.x, r.y, r.width, r.height);
      },
      py::arg("outer_xy"), py::arg("inner_xy"), py::arg("width_per_corner_distance") = 0.7,
      py::arg("height_per_corner_distance") = 0.45, py::arg("up_shift_per_corner_distance") = 0.08, R"doc(
The region of one eye's possible centres from its two corners.

Centred ``0.08 L`` above the corners' midpoint (normal to the corner line), ``width = 0.7 L``,
``height = 0.45 L`` for the corner distance ``L``: the band where FG-NET's true pupils lie
(report 001 §3.1.2 uses anthropometric eye regions; these ratios are measured).

Parameters
----------
outer_xy, inner_xy : (x, y) pixels of the outer and inner eye corner

Returns
-------
(x, y, w, h) : int pixel box (may reach outside the image; the kernels pad by replication)
)doc");

  m.def(
      "eye_region_from_contour",
      [](const py::object& contour_object) {
        const RowsArgument<2> given(contour_object, "contour_xy");
        const auto contour_xy = given.rows();
        std::vector<cv::Point2d> contour;
        for (Eigen::Index i = 0; i < contour_xy.rows(); ++i)
          contour.emplace_back(contour_xy(i, 0), contour_xy(i, 1));
        const cv::Rect r = eye_region_from_contour(contour);
        return py::make_tuple(py::make_tuple(r.x, r.y, r.width, r.height), eye_height_from_contour(contour));
      },
      py::arg("contour_xy"), R"doc(
The region of one eye from a landmark detector's eye contour ((N, 2) pixels, its two farthest
points taken as the corners), and the eye height H (extent across the corner line) for eq 3-4.

Returns
-------
((x, y, w, h), eye_height_px)
)doc");

  m.def(
      "eye_regions_from_face_box",
      [](const py::sequence& face_box) {
        const auto [left, right] = eye_regions_from_face_box(region_from(face_box));
        return py::make_tuple(py::make_tuple(left.x, left.y, left.width, left.height),
                              py::make_tuple(right.x, right.y, right.width, right.height));
      },
      py::arg("face_box"), R"doc(
Both eye regions from a face box (x, y, w, h) by anthropometric ratios: (image-left eye, image-right eye).
)doc");

  m.def(
      "eye_centres_in_face",
      [](const py::array& gray, const py::sequence& face_box, const std::string& method,
         const py::object& options, const std::optional<std::string>& eye_cascade_path) {
        require(gray.ndim() == 2, "gray", "must be a 2-D uint8 array, got ", gray.ndim(), " dimensions");
        EyeCascadeRegions* cascade = eye_cascade_path ? &cached_eye_cascade(*eye_cascade_path) : nullptr;
        const cv::Mat image = mat_view(gray, "gray", {CV_8U}, {1});
        const cv::Rect box = region_from(face_box);
        const EyeCentreMethod kind = eye_centre_method_from_name(method);
        ImprovedIdoOptions ido;
        DaugmanOptions daugman;
        TimmBarthOptions gradient;
        if (kind == EyeCentreMethod::improved_ido) ido = options_from<ImprovedIdoOptions>(options, "options");
        if (kind == EyeCentreMethod::daugman) daugman = options_from<DaugmanOptions>(options, "options");
        if (kind == EyeCentreMethod::gradient) gradient = options_from<TimmBarthOptions>(options, "options");
        std::pair<EyeCentreResult, EyeCentreResult> found;
        {
          py::gil_scoped_release release;
          found = locate_eyes_in_face_box(image, box, kind, {}, ido, daugman, gradient, cascade);
        }
        return py::make_tuple(found.first, found.second);
      },
      py::arg("gray"), py::arg("face_box"), py::arg("method") = "ido", py::arg("options") = py::none(),
      py::arg("eye_cascade_path") = py::none(), R"doc(
Both eye centres from a face box alone (no landmarks).

Eye regions by the anthropometric ratios of ``eye_regions_from_face_box`` (measured for OpenCV's
``haarcascade_frontalface_default``), or, with ``eye_cascade_path`` (e.g.
``/usr/share/opencv4/haarcascades/haarcascade_eye.xml``), around the eye cascade's detections
where it finds one; radii from the corner distance the box implies.

Returns
-------
(EyeCentreResult, EyeCentreResult) : the image's left eye, then its right; each unpacks as
    (x, y, radius, confidence) and has ``success``.
)doc");

  m.def(
      "eye_centre",
      [](const py::array& gray, const py::sequence& region, const std::string& method,
         const py::object& options) {
        require(gray.ndim() == 2, "gray", "must be a 2-D uint8 array, got ", gray.ndim(), " dimensions");
        const cv::Mat image = mat_view(gray, "gray", {CV_8U}, {1});
        const cv::Rect box = region_from(region);
        const EyeCentreMethod kind = eye_centre_method_from_name(method);
        ImprovedIdoOptions ido;
        DaugmanOptions daugman;
        TimmBarthOptions gradient;
        if (kind == EyeCentreMethod::improved_ido) ido = options_from<ImprovedIdoOptions>(options, "options");
        if (kind == EyeCentreMethod::daugman) daugman = options_from<DaugmanOptions>(options, "options");
        if (kind == EyeCentreMethod::gradient) gradient = options_from<TimmBarthOptions>(options, "options");
        EyeCentreResult result;
        {
          py::gil_scoped_release release;
          result = locate_eye_centre(image, box, kind, ido, daugman, gradient);
        }
        return result;
      },
      py::arg("gray"), py::arg("region"), py::arg("method") = "ido", py::arg("options") = py::none(), R"doc(
Eye centre inside ``region`` of a grey image.

Methods: ``'ido'`` the improved integro-differential operator (report 001 eq 3-3:
``D_r = (K'_{r+1} * I) / (K_r * I)``, argmax over r, x, y), ``'daugman'`` the classic IDO
(eq 3-1/3-2), ``'gradient'`` the gradient means of Timm and Barth 2011.

Parameters
----------
gray : (H, W) uint8
region : (x, y, w, h) pixels, e.g. from ``eye_region_from_corners``
method : 'ido' | 'daugman' | 'gradient'
options : None, the method's options object (ImprovedIdoOptions, DaugmanOptions,
    TimmBarthOptions) or a dict of its fields

Returns
-------
EyeCentreResult : ``success``, ``x``, ``y`` (image pixels), ``radius_px`` (the iris radius, 0 for
    'gradient'), ``confidence`` in [0, 1], ``message``; a miss is ``success`` False at the
    region's centre with confidence 0 (never NaN). Unpacks as (x, y, radius, confidence).
)doc");
}

Eigen::Vector3d vector3_from(const py::object& object, const char* argument) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(object);
  require(bool(a) && a.size() == 3, argument, "must be 3 numbers");
  const Eigen::Vector3d v(a.data()[0], a.data()[1], a.data()[2]);
  require(v.allFinite(), argument, "must be finite");
  return v;
}

/// A 3x3 rotation from None (identity), a (3, 3) array, a (4, 4) matrix or a RigidTransform.
Eigen::Matrix3d rotation_from(const py::object& object, const char* argument) {
  if (object.is_none()) return Eigen::Matrix3d::Identity();
  py::object source = py::hasattr(object, "matrix") ? object.attr("matrix") : object;
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(source);
  require(bool(a) && a.ndim() == 2 &&
              ((a.shape(0) == 3 && a.shape(1) == 3) || (a.shape(0) == 4 && a.shape(1) == 4)),
          argument, "must be a (3, 3) rotation, a (4, 4) transform or a RigidTransform");
  const int n = int(a.shape(1));
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = a.data()[r * n + c];
  require(
      R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0,
      argument, "must hold an orthonormal rotation with determinant +1");
  return R;
}

geometry::RigidTransform<double> transform_from(const py::object& object, const char* argument) {
  if (object.is_none()) return {};
  py::object source = py::hasattr(object, "matrix") ? object.attr("matrix") : object;
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(source);
  require(bool(a) && a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4, argument,
          "must be a (4, 4) transform or a RigidTransform");
  try {
    return geometry::RigidTransform<double>::from_matrix(
        Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(a.data()));
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(argument) + ": " + e.what());
  }
}

Ray ray_from(const py::object& origin, const py::object& direction) {
  Ray ray{vector3_from(origin, "origin"), vector3_from(direction, "direction")};
  require(ray.direction_in_world.norm() > 0, "direction", "must not be zero");
  ray.direction_in_world.normalize();
  return ray;
}

void register_gaze(py::module_ m) {
  m.def(
      "pupil_displacement",
      [](const py::sequence& pupil_xy, const py::sequence& corner_a_xy, const py::sequence& corner_b_xy,
         double eye_height_px) {
        const Eigen::Vector2d d = normalised_pupil_displacement(
            point_from(pupil_xy, "pupil_xy"), point_from(corner_a_xy, "corner_a_xy"),
            point_from(corner_b_xy, "corner_b_xy"), eye_height_px);
        return py::make_tuple(d.x(), d.y());
      },
      py::arg("pupil_xy"), py::arg("corner_a_xy"), py::arg("corner_b_xy"), py::arg("eye_height_px") = 0.0,
      R"doc(
The pupil's offset from the corners' midpoint along the corner line / L and across it / H
(eq 3-4's ``|p - c| cos(alpha) / L`` and ``|p - c| cos(beta) / H``; H = L when eye_height_px is 0).
)doc");

  m.def(
      "gaze_angles",
      [](const py::sequence& pupil_xy, const py::sequence& corner_a_xy, const py::sequence& corner_b_xy,
         double gamma, double epsilon, double theta_bias, double phi_bias, double eye_height_px) {
        const EyeAngles a =
            gaze_angles(point_from(pupil_xy, "pupil_xy"), point_from(corner_a_xy, "corner_a_xy"),
                        point_from(corner_b_xy, "corner_b_xy"),
                        GazeAngleParameters{gamma, epsilon, theta_bias, phi_bias}, eye_height_px);
        return py::make_tuple(a.theta_rad, a.phi_rad);
      },
      py::arg("pupil_xy"), py::arg("corner_a_xy"), py::arg("corner_b_xy"), py::arg("gamma") = 2.0,
      py::arg("epsilon") = 2.0, py::arg("theta_bias") = 0.0, py::arg("phi_bias") = 0.0,
      py::arg("eye_height_px") = 0.0, R"doc(
Eye angles by report 001 eq 3-4: ``theta = atan(gamma |p-c| cos(alpha) / L)``,
``phi = atan(epsilon |p-c| cos(beta) / H)``.

Returns
-------
(theta_rad, phi_rad) : theta > 0 towards the image's +x along the corner line, phi > 0 down.
)doc");

  m.def(
      "calibrate_gaze",
      [](const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>& displacements,
         const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>& true_angles_rad,
         bool fit_biases, bool fit_gains, double gamma, double epsilon) {
        std::vector<Eigen::Vector2d> d;
        std::vector<EyeAngles> t;
        for (Eigen::Index i = 0; i < displacements.rows(); ++i)
          d.emplace_back(displacements.row(i).transpose());
        for (Eigen::Index i = 0; i < true_angles_rad.rows(); ++i)
          t.push_back({true_angles_rad(i, 0), true_angles_rad(i, 1)});
        GazeCalibrationOptions options;
        options.fit_biases = fit_biases;
        options.fit_gains = fit_gains;
        options.fixed_gains.gamma = gamma;
        options.fixed_gains.epsilon = epsilon;
        const GazeCalibrationResult r = calibrate_gaze(d, t, options);
        py::dict out;
        out["success"] = r.success;
        out["message"] = r.message;
        out["gamma"] = r.parameters.gamma;
        out["epsilon"] = r.parameters.epsilon;
        out["theta_bias"] = r.parameters.theta_bias;
        out["phi_bias"] = r.parameters.phi_bias;
        out["rms_theta_rad"] = r.rms_theta_rad;
        out["rms_phi_rad"] = r.rms_phi_rad;
        return out;
      },
      py::arg("displacements"), py::arg("true_angles_rad"), py::arg("fit_biases") = false,
      py::arg("fit_gains") = true, py::arg("gamma") = 2.0, py::arg("epsilon") = 2.0, R"doc(
Least-squares gamma and epsilon of eq 3-4 from fixations on known targets:
``tan(theta) = gamma u (+ theta_bias)``, ``tan(phi) = epsilon v (+ phi_bias)``.

Parameters
----------
displacements : (N, 2) from ``pupil_displacement``
true_angles_rad : (N, 2) the targets' (theta, phi) relative to the head
fit_biases : also fit theta_bias, phi_bias
fit_gains : False fits the biases alone at the given ``gamma``, ``epsilon`` (the offset or drift
    correction; needs ``fit_biases``): what fixations support when the eyes barely turn in the head
gamma, epsilon : the gains kept when ``fit_gains`` is False

Returns
-------
dict: success, message (why it failed, else ''), gamma, epsilon, theta_bias, phi_bias,
rms_theta_rad, rms_phi_rad.

Raises
------
ValueError
    mismatched lengths, non-finite input, angles beyond 60 deg, or nothing to fit.
)doc");

  m.def(
      "gaze_direction",
      [](const py::sequence& angles_rad, const py::object& world_from_head) {
        require(py::len(angles_rad) == 2, "angles_rad", "must be (theta, phi)");
        const EyeAngles a{angles_rad[0].cast<double>(), angles_rad[1].cast<double>()};
        return Eigen::Vector3d(gaze_direction_in_world(rotation_from(world_from_head, "world_from_head"), a));
      },
      py::arg("angles_rad"), py::arg("world_from_head") = py::none(), R"doc(
The unit gaze direction: the head's rotation composed with the eye angles (head frame: z out of
the face, y to the chin, x = y cross z). Without ``world_from_head``: in the head frame.
)doc");

  m.def(
      "gaze_ray",
      [](const py::object& K_object, const py::sequence& pupil_xy, double depth_m,
         const py::object& world_from_cam, const py::object& world_from_head,
         const py::sequence& angles_rad) -> py::object {
        require(py::len(angles_rad) == 2, "angles_rad", "must be (theta, phi)");
        const Eigen::Matrix3d K = matrix3_argument(K_object, "K");
        geometry::Intrinsics<double> intrinsics;
        try {
          intrinsics = geometry::Intrinsics<double>::from_matrix(K);
        } catch (const InvalidArgument& e) {
          throw InvalidArgument(std::string("K: ") + e.what());
        }
        const auto ray = gaze_ray_in_world(
            geometry::PinholeCamera<double>(intrinsics), transform_from(world_from_cam, "world_from_cam"),
            point_from(pupil_xy, "pupil_xy"), depth_m, rotation_from(world_from_head, "world_from_head"),
            {angles_rad[0].cast<double>(), angles_rad[1].cast<double>()});
        if (!ray) return py::none();
        return py::make_tuple(Eigen::Vector3d(ray->origin_in_world),
                              Eigen::Vector3d(ray->direction_in_world));
      },
      py::arg("K"), py::arg("pupil_xy"), py::arg("depth_m"), py::arg("world_from_cam") = py::none(),
      py::arg("world_from_head") = py::none(), py::arg("angles_rad") = py::make_tuple(0.0, 0.0), R"doc(
The gaze ray in the world: origin = world_from_cam * (depth_m * K^-1 [u, v, 1]) (eq 5-2, 5-3),
direction = world_from_head rotation * eye direction. None when the depth is missing (<= 0, NaN).

Returns
-------
(origin (3,), direction (3,)) or None
)doc");

  m.def(
      "intersect_plane",
      [](const py::object& origin, const py::object& direction,
         const Eigen::Ref<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>& plane_points) -> py::object {
        const Plane plane = Plane::through(plane_points.row(0).transpose(), plane_points.row(1).transpose(),
                                           plane_points.row(2).transpose());
        const auto hit = intersect_plane(ray_from(origin, direction), plane);
        if (!hit) return py::none();
        return py::cast(Eigen::Vector3d(*hit));
      },
      py::arg("origin"), py::arg("direction"), py::arg("plane_points"), R"doc(
Where a head or eye ray meets the plane through three points (F11/F12, e.g. the desk points):
(3,) or None when the ray is parallel to it or the plane is behind.
)doc");

  m.def(
      "angle_to_target_deg",
      [](const py::object& origin, const py::object& direction, const py::object& target) {
        return angle_to_target_rad(ray_from(origin, direction), vector3_from(target, "target")) * 180 / M_PI;
      },
      py::arg("origin"), py::arg("direction"), py::arg("target"),
      "Angle (degrees) between the ray and the line from its origin to the target.");

  m.def(
      "mutual_gaze",
      [](const py::object& origin, const py::object& direction, const py::object& robot_head,
         double tolerance_deg) {
        return is_mutual_gaze(ray_from(origin, direction), vector3_from(robot_head, "robot_head"),
                              tolerance_deg);
      },
      py::arg("origin"), py::arg("direction"), py::arg("robot_head"), py::arg("tolerance_deg") = 10.0, R"doc(
F1 checkMutualGaze for one frame: the angle between the gaze ray and the line from the eye to the
robot's head is at most ``tolerance_deg``.
)doc");

  py::class_<MutualGazeTracker>(m, "MutualGazeTracker", R"doc(
F1 over frames with hysteresis: on at or below enter_tolerance_deg, off only above
exit_tolerance_deg, a change after frames_to_switch agreeing frames.
)doc")
      .def(py::init([](double enter_tolerance_deg, double exit_tolerance_deg, int frames_to_switch) {
             return MutualGazeTracker(
                 MutualGazeOptions{enter_tolerance_deg, exit_tolerance_deg, frames_to_switch});
           }),
           py::arg("enter_tolerance_deg") = 10.0, py::arg("exit_tolerance_deg") = 14.0,
           py::arg("frames_to_switch") = 2)
      .def(
          "update",
          [](MutualGazeTracker& tracker, const py::object& origin, const py::object& direction,
             const py::object& robot_head) {
            std::optional<Ray> gaze;
            if (!origin.is_none() && !direction.is_none()) gaze = ray_from(origin, direction);
            return tracker.update(gaze, vector3_from(robot_head, "robot_head"));
          },
          py::arg("origin"), py::arg("direction"), py::arg("robot_head"),
          "Feeds one frame (origin/direction None: no gaze this frame); returns the state.")
      .def_property_readonly("state", &MutualGazeTracker::state)
      .def_property_readonly("last_angle_deg", &MutualGazeTracker::last_angle_deg)
      .def("reset", &MutualGazeTracker::reset);
}

void register_pupil_refiner(py::module_ m) {
  py::class_<PupilRefinerGeometry>(m, "PupilRefinerGeometry",
                                   "The eye's normalised frame and the features of the pupil refiner.")
      .def(py::init<>())
      .def_readwrite("corner_distance_px", &PupilRefinerGeometry::corner_distance_px)
      .def_readwrite("patch_width_px", &PupilRefinerGeometry::patch_width_px)
      .def_readwrite("patch_height_px", &PupilRefinerGeometry::patch_height_px)
      .def_readwrite("hog_cell_px", &PupilRefinerGeometry::hog_cell_px)
      .def_readwrite("intensity_width_px", &PupilRefinerGeometry::intensity_width_px)
      .def_readwrite("intensity_height_px", &PupilRefinerGeometry::intensity_height_px)
      .def_readwrite("max_shift_per_corner_distance", &PupilRefinerGeometry::max_shift_per_corner_distance)
      .def_property_readonly("feature_count", &PupilRefinerGeometry::feature_count)
      .def("check", &PupilRefinerGeometry::check, "Raises ValueError naming a bad field.");

  py::class_<PupilRefinerTrainingOptions>(m, "PupilRefinerTrainingOptions",
                                          "How the pupil refiner is learned.")
      .def(py::init(&options_from_kwargs<PupilRefinerTrainingOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("geometry", &PupilRefinerTrainingOptions::geometry)
      .def_readwrite("stages", &PupilRefinerTrainingOptions::stages)
      .def_readwrite("starts_per_eye", &PupilRefinerTrainingOptions::starts_per_eye)
      .def_readwrite("start_jitter_px", &PupilRefinerTrainingOptions::start_jitter_px)
      .def_readwrite("ridge", &PupilRefinerTrainingOptions::ridge)
      .def_readwrite("seed", &PupilRefinerTrainingOptions::seed)
      .def("check", &PupilRefinerTrainingOptions::check, "Raises ValueError naming a bad field.");

  py::class_<PupilRefiner>(m, "PupilRefiner", R"doc(
A learned refinement of an eye centre after the improved IDO: a two-stage cascade of ridge
regressions on HOG and grey levels of a patch in the eye's corner-line frame (SDM for one point).
See docs/face-eyes.md for the features, the training and the FG-NET figures.
)doc")
      .def(py::init<>())
      .def_static(
          "train",
          [](const py::sequence& eyes, const py::object& options) {
            std::vector<PupilTrainingEye> samples;
            std::vector<py::array> images;  // the views' owners, for a sequence that makes its items
            samples.reserve(py::len(eyes));
            // An object, not a handle: a sequence may make its items on access (a numpy array, a
            // dataset class loading each eye), and a handle would outlive the only reference.
            for (const py::object item : eyes) {
              const bool is_sequence = py::isinstance<py::sequence>(item) && !py::isinstance<py::str>(item);
              require(is_sequence && py::len(item) == 5, "eyes",
                      "each must be (gray, outer_xy, inner_xy, start_xy, truth_xy), got ",
                      is_sequence ? std::to_string(py::len(item)) + " items"
                                  : "a " + std::string(py::str(py::type::of(item).attr("__name__"))));
              const py::sequence eye = item.cast<py::sequence>();
              const py::array gray = images.emplace_back(eye[0].cast<py::array>());
              require(gray.ndim() == 2, "eyes.gray", "must be a 2-D uint8 array, got ", gray.ndim(),
                      " dimensions");
              samples.push_back({mat_view(gray, "eyes.gray", {CV_8U}, {1}),
                                 point_from(eye[1].cast<py::sequence>(), "eyes.outer_xy"),
                                 point_from(eye[2].cast<py::sequence>(), "eyes.inner_xy"),
                                 point_from(eye[3].cast<py::sequence>(), "eyes.start_xy"),
                                 point_from(eye[4].cast<py::sequence>(), "eyes.truth_xy")});
            }
            const auto training = options_from<PupilRefinerTrainingOptions>(options, "options");
            py::gil_scoped_release release;  // the images are views into the arrays `images` holds
            return PupilRefiner::train(samples, training);
          },
          py::arg("eyes"), py::arg("options") = py::none(), R"doc(
Learns the refiner from eyes ``(gray, outer_xy, inner_xy, start_xy, truth_xy)``: a uint8 image,
the eye's corners, where the locator put its centre, and the true pupil (image pixels).
``options``: ``PupilRefinerTrainingOptions`` or a dict of its fields.
)doc")
      .def(
          "refine",
          [](const PupilRefiner& self, const py::array& gray, const py::sequence& outer_xy,
             const py::sequence& inner_xy, const py::sequence& start_xy) {
            require(gray.ndim() == 2, "gray", "must be a 2-D uint8 array, got ", gray.ndim(), " dimensions");
            const cv::Mat image = mat_view(gray, "gray", {CV_8U}, {1});
            const cv::Point2d outer = point_from(outer_xy, "outer_xy"),
                              inner = point_from(inner_xy, "inner_xy");
            const cv::Point2d start = point_from(start_xy, "start_xy");
            cv::Point2d out;
            {
              py::gil_scoped_release release;
              out = self.refine(image, outer, inner, start);
            }
            return py::make_tuple(out.x, out.y);
          },
          py::arg("gray"), py::arg("outer_xy"), py::arg("inner_xy"), py::arg("start_xy"),
          "The refined centre (x, y) from ``start_xy`` (e.g. ``eye_centre``'s x, y) in the eye with these "
          "corners.")
      .def_property_readonly("trained", &PupilRefiner::trained)
      .def_property_readonly("stages", &PupilRefiner::stages)
      .def_property_readonly("geometry", &PupilRefiner::geometry)
      .def("save", &PupilRefiner::save, py::arg("path"))
      .def_static("load", &PupilRefiner::load, py::arg("path"),
                  "Raises FileError naming the file and the fault.")
      .def_static(
          "default",
          [] {
            return PupilRefiner::load(packaged_model_path(
                "RIGSENSE_PUPIL_MODEL", "pupil/pupil_refiner_fgnet.rsm", default_pupil_refiner_path));
          },
          "The committed model ($RIGSENSE_PUPIL_MODEL, else models/pupil/pupil_refiner_fgnet.rsm), trained "
          "on\n"
          "FG-NET subjects 001-050 (research use only, as its data; models/pupil/README.md).");
}

}  // namespace
}  // namespace rigsense::python

PYBIND11_MODULE(_face_eyes, m) {
  rigsense::python::register_common(m);
  m.doc() =
      "rigsense eyes compiled kernels: eye centres (improved IDO, Daugman, Timm-Barth), gaze, mutual gaze";
  rigsense::python::register_eye_centres(m);
  rigsense::python::register_gaze(m);
  rigsense::python::register_pupil_refiner(m);
}
