// Bindings of the eyes-and-gaze kernels (include/rigsense/face/{eye_region,ido,daugman,
// timm_barth,eye_centre,gaze_*,mutual_gaze}.hpp), extension rigsense._eyes.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include "module_common.hpp"
#include "numpy_views.hpp"
#include "rigsense/face/eye_centre.hpp"
#include "rigsense/face/eye_region.hpp"

namespace rigsense::python {
namespace {
namespace py = pybind11;
using namespace rigsense::face;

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

/// An options object of type T from None, a T, or a dict of its fields (unknown keys rejected).
template <typename T>
T options_from(const py::object& object, const char* argument) {
  if (object.is_none()) return T{};
  if (py::isinstance<T>(object)) return object.cast<T>();
  require(py::isinstance<py::dict>(object), argument, "must be None, a dict or ",
          std::string(py::str(py::type::of<T>().attr("__name__"))));
  py::object options = py::type::of<T>()();
  for (auto item : object.cast<py::dict>()) {
    const std::string key = py::str(item.first);
    require(py::hasattr(options, key.c_str()) && key.rfind("_", 0) != 0, argument, "unknown option '", key,
            "'");
    options.attr(key.c_str()) = item.second;
  }
  return options.cast<T>();
}

py::tuple result_tuple(const EyeCentreResult& result) {
  return py::make_tuple(result.centre_px.x, result.centre_px.y, result.radius_px, result.confidence);
}

void register_eye_centres(py::module_ m) {
  py::enum_<ConvolutionMode>(m, "ConvolutionMode", "How the improved IDO convolves: by FFT or directly.")
      .value("automatic", ConvolutionMode::automatic)
      .value("direct", ConvolutionMode::direct)
      .value("fft", ConvolutionMode::fft);

  py::class_<ImprovedIdoOptions>(m, "ImprovedIdoOptions", "Weights and ranges of the improved IDO (eq 3-3).")
      .def(py::init<>())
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
      .def_readwrite("subpixel", &ImprovedIdoOptions::subpixel)
      .def_readwrite("min_contrast", &ImprovedIdoOptions::min_contrast)
      .def_readwrite("contrast_for_full_confidence", &ImprovedIdoOptions::contrast_for_full_confidence)
      .def_readwrite("convolution", &ImprovedIdoOptions::convolution)
      .def("check", &ImprovedIdoOptions::check, "Raises ValueError naming a bad field.");

  py::class_<DaugmanOptions>(m, "DaugmanOptions", "The classic Daugman IDO (eq 3-1/3-2).")
      .def(py::init<>())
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
      .def(py::init<>())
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
        return result_tuple(result);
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
(x, y, radius, confidence) : image pixels, iris radius in pixels (0 for 'gradient'),
    confidence in [0, 1]; a miss is the region's centre with confidence 0 (never NaN).
)doc");
}

}  // namespace
}  // namespace rigsense::python

PYBIND11_MODULE(_eyes, m) {
  rigsense::python::register_common(m);
  m.doc() =
      "rigsense eyes compiled kernels: eye centres (improved IDO, Daugman, Timm-Barth), gaze, mutual gaze";
  rigsense::python::register_eye_centres(m);
}
