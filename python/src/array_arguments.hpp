#pragma once
// Array arguments as users of OpenCV hand them (issue 29): point arrays (N, k) or OpenCV's
// (N, 1, k), a (3, 3) matrix from anything numpy reads as one. A wrong shape raises ValueError
// naming the argument, the shape expected and the shape received, never the array's values
// (pybind11's own TypeError for an Eigen::Matrix3d parameter prints the whole array).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

#include <Eigen/Core>
#include <string>

#include "rigsense/core/errors.hpp"

namespace rigsense::python {
namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// "(10, 1, 2)" for anything numpy reads as an array of at least one dimension, else the
/// Python type's name ("str", "NoneType", "float").
inline std::string shape_text(const py::object& object) {
  if (!object.is_none() && !py::isinstance<py::str>(object) && !py::isinstance<py::bytes>(object)) {
    const py::array array = py::array::ensure(object);
    if (array && array.ndim() > 0) {
      std::string shape = "(";
      for (py::ssize_t d = 0; d < array.ndim(); ++d)
        shape += (d ? ", " : "") + std::to_string(array.shape(d));
      return shape + (array.ndim() == 1 ? ",)" : ")");
    }
  }
  return std::string(py::str(py::type::of(object).attr("__name__")));
}

/// (N, cols) or OpenCV's (N, 1, cols), as float64 (converted if needed), viewed row-major
/// without a copy: both layouts are the same C-contiguous buffer. `rows` >= 0 fixes N.
template <int Cols>
struct RowsArgument {
  using View = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Cols, Eigen::RowMajor>>;
  DoubleArray array;

  RowsArgument(const py::object& object, const char* name, py::ssize_t rows = -1) {
    if (!object.is_none()) array = DoubleArray::ensure(object);
    const bool shape_ok = bool(array) &&
                          ((array.ndim() == 2 && array.shape(1) == Cols) ||
                           (array.ndim() == 3 && array.shape(1) == 1 && array.shape(2) == Cols)) &&
                          (rows < 0 || array.shape(0) == rows);
    const std::string n = rows < 0 ? "N" : std::to_string(rows);
    require(shape_ok, name, "must have shape (", n, ", ", Cols, ") or (", n, ", 1, ", Cols, "), got ",
            bool(array) ? shape_text(array) : shape_text(object));
  }
  View rows() const { return View(array.data(), array.shape(0), Cols); }
};

/// A (3, 3) float64 matrix (a camera matrix K, a rotation) from an array or nested lists.
inline Eigen::Matrix3d matrix3_argument(const py::object& object, const char* name,
                                        const char* what = "camera matrix") {
  const DoubleArray array = object.is_none() ? DoubleArray() : DoubleArray::ensure(object);
  require(bool(array) && array.ndim() == 2 && array.shape(0) == 3 && array.shape(1) == 3, name,
          "must be a (3, 3) ", what, ", got ", shape_text(object));
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(array.data());
}

}  // namespace rigsense::python
