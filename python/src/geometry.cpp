// Bindings of rigsense::geometry (include/rigsense/geometry/).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "array_arguments.hpp"
#include "geometry_dream_bindings.hpp"
#include "module_common.hpp"
#include "numpy_views.hpp"
#include "rigsense/core/version.hpp"
#include "rigsense/geometry/backproject.hpp"
#include "rigsense/geometry/reference_depth.hpp"
#include "rigsense/geometry/register_depth.hpp"
#include "rigsense/geometry/rig.hpp"
#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::python {
namespace {
namespace py = pybind11;
using namespace rigsense::geometry;
using Transform = RigidTransform<double>;
using PointsD = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using PixelsD = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// A (3, 3) camera matrix from an array or nested lists (a wrong shape named, never printed).
Intrinsics<double> intrinsics_from(const py::object& K_object, const char* argument, int width = 0,
                                   int height = 0) {
  const Eigen::Matrix3d K = matrix3_argument(K_object, argument);
  try {
    return Intrinsics<double>::from_matrix(K, width, height);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(argument) + ": " + e.what());
  }
}

/// Up to 8 coefficients in OpenCV's order, as a list or an array of shape (k,), (1, k) or (k, 1)
/// (OpenCV's calibrateCamera returns (1, 5)); None: no distortion.
Distortion<double> distortion_from(const py::object& coefficients, const char* argument) {
  Distortion<double> d;
  if (coefficients.is_none()) return d;
  const DoubleArray array = DoubleArray::ensure(coefficients);
  const bool vector_like =
      bool(array) &&
      (array.ndim() == 1 || (array.ndim() == 2 && (array.shape(0) == 1 || array.shape(1) == 1)));
  require(vector_like, argument,
          "must be up to 8 coefficients (k1 k2 p1 p2 k3 k4 k5 k6) of shape (k,), (1, k) or (k, 1), got ",
          shape_text(coefficients));
  require(array.size() <= 8, argument, "takes up to 8 coefficients (k1 k2 p1 p2 k3 k4 k5 k6), got ",
          array.size());
  std::copy(array.data(), array.data() + array.size(), d.coefficients.begin());
  d.check(argument);
  return d;
}

Transform transform_from(const py::object& object, const char* argument) {
  if (py::isinstance<Transform>(object)) return object.cast<Transform>();
  const auto matrix = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(object);
  require(bool(matrix) && matrix.ndim() == 2 && matrix.shape(0) == 4 && matrix.shape(1) == 4, argument,
          "must be a RigidTransform or a 4x4 matrix");
  try {
    return Transform::from_matrix(
        Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(matrix.data()));
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(argument) + ": " + e.what());
  }
}

DepthEncoding encoding_from(double depth_scale, double min_depth_m, double max_depth_m) {
  DepthEncoding encoding{depth_scale, min_depth_m, max_depth_m};
  encoding.check();
  return encoding;
}

void register_geometry(py::module_ m) {
  py::class_<Transform>(m, "RigidTransform", R"doc(
A rigid transform named by its frames: ``x_in_a = a_from_b * x_in_b``.

Report 001 eq 5-3 ``P = R P' + t`` is ``world_from_cam``; OpenCV's solvePnP gives ``cam_from_world``.

Parameters
----------
R : (3, 3) float64, orthonormal with det +1 (identity if omitted)
t : (3,) float64, metres (zero if omitted)
)doc")
      .def(py::init([](std::optional<Eigen::Matrix3d> R, std::optional<Eigen::Vector3d> t) {
             return Transform(R.value_or(Eigen::Matrix3d::Identity()), t.value_or(Eigen::Vector3d::Zero()));
           }),
           py::arg("R") = py::none(), py::arg("t") = py::none())
      .def_static(
          "from_approximate_rotation",
          [](const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double tolerance) {
            return Transform::from_approximate_rotation(R, t, tolerance);
          },
          py::arg("R"), py::arg("t"), py::arg("tolerance") = 1e-2,
          "The nearest rotation to R (SVD), for matrices printed with few decimals.")
      .def_static(
          "from_matrix", [](const Eigen::Matrix4d& T) { return Transform::from_matrix(T); }, py::arg("T"),
          "From a 4x4 homogeneous matrix.")
      .def_static(
          "from_quaternion",
          [](const Eigen::Vector4d& wxyz, const Eigen::Vector3d& t) {
            return Transform::from_quaternion(Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]), t);
          },
          py::arg("wxyz"), py::arg("t"), "From a quaternion (w, x, y, z) and a translation.")
      .def_static("from_axis_angle", &Transform::from_axis_angle, py::arg("rotvec"), py::arg("t"),
                  "From an axis-angle vector (radians, OpenCV's rvec) and a translation.")
      .def_property_readonly("R", &Transform::rotation)
      .def_property_readonly("t", &Transform::translation)
      .def_property_readonly("matrix", &Transform::matrix, "The 4x4 homogeneous matrix.")
      .def_property_readonly(
          "quaternion",
          [](const Transform& T) {
            const auto q = T.quaternion();
            return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
          },
          "(w, x, y, z)")
      .def_property_readonly("axis_angle", &Transform::axis_angle, "Rotation vector in radians.")
      .def("inverse", &Transform::inverse, "b_from_a from a_from_b.")
      .def(
          "__mul__", [](const Transform& a, const Transform& b) { return a * b; }, py::is_operator())
      .def(
          "__mul__",
          [](const Transform& T,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& points) -> py::object {
            if (points.ndim() == 1) {
              require(points.shape(0) == 3, "points", "a single point must have 3 coordinates");
              return py::cast(Eigen::Vector3d(T * Eigen::Vector3d(points.at(0), points.at(1), points.at(2))));
            }
            require((points.ndim() == 2 && points.shape(1) == 3) ||
                        (points.ndim() == 3 && points.shape(1) == 1 && points.shape(2) == 3),
                    "points", "must have shape (N, 3), (N, 1, 3) or (3,), got ", shape_text(points));
            return py::cast(T.apply(Eigen::Map<const PointsD>(points.data(), points.shape(0), 3)));
          },
          py::is_operator())
      .def(
          "apply",
          [](const Transform& T, const py::object& points) {
            return T.apply(RowsArgument<3>(points, "points").rows());
          },
          py::arg("points"), "Moves (N, 3) (or OpenCV's (N, 1, 3)) points: returns (N, 3).")
      .def("rotation_angle_to", &Transform::rotation_angle_to, py::arg("other"),
           "Angle (radians) between rotations.")
      .def("__repr__", [](const Transform& T) {
        std::ostringstream out;
        out << "RigidTransform(R=" << T.rotation().format(Eigen::IOFormat(6, 0, ", ", "; ", "", "", "[", "]"))
            << ", t="
            << T.translation().transpose().format(Eigen::IOFormat(6, 0, ", ", ", ", "", "", "[", "]")) << ")";
        return out.str();
      });

  py::class_<PinholeCamera<double>>(m, "PinholeCamera", R"doc(
Pinhole camera with OpenCV's distortion model (k1 k2 p1 p2 k3 k4 k5 k6).

Parameters
----------
K : (3, 3) camera matrix [[fx, s, cx], [0, fy, cy], [0, 0, 1]]
dist : up to 8 distortion coefficients in OpenCV's order (none: no distortion)
width, height : image size in pixels
)doc")
      .def(py::init([](const py::object& K, const py::object& dist, int width, int height) {
             return PinholeCamera<double>(intrinsics_from(K, "K", width, height),
                                          distortion_from(dist, "dist"));
           }),
           py::arg("K"), py::arg("dist") = py::none(), py::arg("width") = 0, py::arg("height") = 0)
      .def_property_readonly("K", [](const PinholeCamera<double>& c) { return c.intrinsics().matrix(); })
      .def_property_readonly("dist",
                             [](const PinholeCamera<double>& c) { return c.distortion().coefficients; })
      .def_property_readonly("width", [](const PinholeCamera<double>& c) { return c.intrinsics().width; })
      .def_property_readonly("height", [](const PinholeCamera<double>& c) { return c.intrinsics().height; })
      .def(
          "project",
          [](const PinholeCamera<double>& c, const py::object& points_object) {
            const RowsArgument<3> points(points_object, "points_in_cam");
            const auto points_in_cam = points.rows();
            PixelsD pixels(points_in_cam.rows(), 2);
            for (Eigen::Index i = 0; i < points_in_cam.rows(); ++i)
              pixels.row(i) = c.project(points_in_cam.row(i).transpose());
            return pixels;
          },
          py::arg("points_in_cam"),
          "(N, 3) points in the camera frame -> (N, 2) pixels (NaN behind the camera).")
      .def(
          "unproject",
          [](const PinholeCamera<double>& c, const py::object& pixels_object,
             std::optional<Eigen::VectorXd> depth) {
            const RowsArgument<2> given(pixels_object, "pixels");
            const auto pixels = given.rows();
            require(!depth || depth->size() == pixels.rows(), "depth", "must have one value per pixel");
            PointsD out(pixels.rows(), 3);
            for (Eigen::Index i = 0; i < pixels.rows(); ++i) {
              out.row(i) = c.unproject(pixels.row(i).transpose(), depth ? (*depth)(i) : 1.0).transpose();
            }
            return out;
          },
          py::arg("pixels"), py::arg("depth") = py::none(),
          "(N, 2) pixels -> (N, 3) points at the given depths (z), or rays (x, y, 1) without depth. Eq 5-2.")
      .def(
          "undistort_pixels",
          [](const PinholeCamera<double>& c, const py::object& pixels_object) {
            const RowsArgument<2> given(pixels_object, "pixels");
            const auto pixels = given.rows();
            PixelsD out(pixels.rows(), 2);
            for (Eigen::Index i = 0; i < pixels.rows(); ++i)
              out.row(i) = c.undistort_pixel(pixels.row(i).transpose());
            return out;
          },
          py::arg("pixels"));

  m.def(
      "backproject",
      [](const py::array& depth, const py::object& K, double depth_scale, double min_depth_m,
         double max_depth_m, const py::object& dist) {
        const cv::Mat depth_view = mat_view(depth, "depth", {CV_16U, CV_32F}, {1});
        Intrinsics<double> intrinsics = intrinsics_from(K, "K", depth_view.cols, depth_view.rows);
        const DepthBackprojector backprojector(
            PinholeCamera<double>(intrinsics, distortion_from(dist, "dist")),
            encoding_from(depth_scale, min_depth_m, max_depth_m));
        cv::Mat cloud;
        {
          py::gil_scoped_release release;
          backprojector.backproject(depth_view, cloud);
        }
        return to_numpy<float>(std::move(cloud));
      },
      py::arg("depth"), py::arg("K"), py::arg("depth_scale") = 1000.0, py::arg("min_depth_m") = 0.0,
      py::arg("max_depth_m") = std::numeric_limits<double>::infinity(), py::arg("dist") = py::none(),
      R"doc(
Depth image -> organised point cloud in the depth camera frame (report 001 eq 5-2).

``x = (u - cx) z / fx, y = (v - cy) z / fy``; with ``dist`` the ray of each pixel is undistorted.

Parameters
----------
depth : (H, W) uint16 (raw, z = raw / depth_scale) or float32 (metres)
K : (3, 3) depth camera matrix
depth_scale : raw units per metre for uint16 (1000 = millimetres, 5000 = TUM)
min_depth_m, max_depth_m : readings outside (min, max] are invalid

Returns
-------
(H, W, 3) float32 metres; invalid pixels (0, NaN, out of range) are NaN.
)doc");

  m.def(
      "register_depth",
      [](const py::array& depth, const py::object& K_depth, const py::object& K_color,
         const py::object& color_from_depth, std::pair<int, int> color_size, double depth_scale,
         const py::object& dist_depth, const py::object& dist_color, bool fill_cracks, double min_depth_m,
         double max_depth_m) {
        const cv::Mat depth_view = mat_view(depth, "depth", {CV_16U, CV_32F}, {1});
        require(color_size.first > 0 && color_size.second > 0, "color_size",
                "must be (width, height) > 0, got (", color_size.first, ", ", color_size.second, ")");
        const PinholeCamera<double> depth_camera(
            intrinsics_from(K_depth, "K_depth", depth_view.cols, depth_view.rows),
            distortion_from(dist_depth, "dist_depth"));
        const PinholeCamera<double> colour_camera(
            intrinsics_from(K_color, "K_color", color_size.first, color_size.second),
            distortion_from(dist_color, "dist_color"));
        RegistrationOptions options;
        options.encoding = encoding_from(depth_scale, min_depth_m, max_depth_m);
        options.fill_cracks = fill_cracks;
        const DepthToColourRegistration registration(depth_camera, colour_camera,
                                                     transform_from(color_from_depth, "color_from_depth"),
                                                     cv::Size(color_size.first, color_size.second), options);
        cv::Mat registered;
        {
          py::gil_scoped_release release;
          registration.register_depth(depth_view, registered);
        }
        return to_numpy<float>(std::move(registered));
      },
      py::arg("depth"), py::arg("K_depth"), py::arg("K_color"), py::arg("color_from_depth"),
      py::arg("color_size"), py::arg("depth_scale") = 1000.0, py::arg("dist_depth") = py::none(),
      py::arg("dist_color") = py::none(), py::arg("fill_cracks") = false, py::arg("min_depth_m") = 0.0,
      py::arg("max_depth_m") = std::numeric_limits<double>::infinity(),
      R"doc(
Depth image -> depth on the colour camera's grid, z-buffered (the nearest surface wins).

Each depth pixel is back-projected (eq 5-2), moved by ``color_from_depth`` and projected into the
colour camera (with ``dist_color``).

Parameters
----------
depth : (H, W) uint16 (raw) or float32 (metres), the depth camera's image
K_depth, K_color : (3, 3) camera matrices
color_from_depth : RigidTransform or 4x4, x_in_color = color_from_depth * x_in_depth (metres)
color_size : (width, height) of the colour image

Returns
-------
(height, width) float32 metres (z in the colour camera frame); NaN where nothing landed.
)doc");

  m.def(
      "point_at_reference_depth",
      [](const Eigen::Vector2d& pixel, const PinholeCamera<double>& camera, const Transform& world_from_cam,
         const Eigen::Vector3d& reference_in_world) {
        return point_at_reference_depth<double>(pixel, camera, world_from_cam, reference_in_world);
      },
      py::arg("pixel"), py::arg("camera"), py::arg("world_from_cam"), py::arg("reference_in_world"),
      "Report 001 eq 5-4: the world point of a pixel at the depth of a known reference point (None if "
      "behind).");

  py::class_<SensorCalibration>(m, "SensorCalibration")
      .def_readonly("id", &SensorCalibration::id)
      .def_readonly("kind", &SensorCalibration::kind)
      .def_readonly("colour", &SensorCalibration::colour)
      .def_readonly("depth", &SensorCalibration::depth)
      .def_readonly("colour_from_depth", &SensorCalibration::colour_from_depth)
      .def_property_readonly("depth_scale",
                             [](const SensorCalibration& s) { return s.depth_encoding.depth_scale; })
      .def_readonly("world_from_sensor", &SensorCalibration::world_from_sensor)
      .def_readonly("cam_id", &SensorCalibration::cam_id,
                    "report 001's camera code for camID (0 middle, 1 left, 2 right), or None");
  py::class_<Rig>(m, "Rig")
      .def_readonly("version", &Rig::version)
      .def_readonly("world_frame", &Rig::world_frame)
      .def_readonly("sensors", &Rig::sensors)
      .def("sensor", py::overload_cast<const std::string&>(&Rig::sensor, py::const_), py::arg("id"),
           py::return_value_policy::reference_internal)
      .def("to_json", [](const Rig& rig) { return rig_to_json(rig); });
  m.def("load_rig", &load_rig, py::arg("path"), "Reads a rig file (docs/rig-file.md).");
  m.def("parse_rig", &parse_rig, py::arg("json_text"), py::arg("origin") = "<string>");
  m.def("save_rig", &save_rig, py::arg("rig"), py::arg("path"));
  m.def(
      "cam_id_of", &cam_id_of, py::arg("rig"), py::arg("index"),
      "The camID of sensor `index` of the rig: its cam_id, else its place among the rig's cameras; -1 for a "
      "sensor that is neither.");
  register_dream(m);
}

}  // namespace
}  // namespace rigsense::python

PYBIND11_MODULE(_geometry, m) {
  pybind11::register_exception<rigsense::FileError>(m, "FileError", PyExc_OSError);
  m.doc() = "rigsense.geometry compiled kernels (use rigsense.geometry)";
  m.attr("__version__") = rigsense::version();
  rigsense::python::register_geometry(m);
}
