#pragma once
// Results that were bare tuples before issue 29 (eye_centre's (x, y, radius, confidence),
// detect_faces' (x, y, w, h, score)) are named classes now, with `success` and what the tuple
// lacked; they still behave as the old tuple where a caller used one: `x, y, r, c = result`,
// result[0], result[:2], len(result), result == (x, y, r, c), tuple(result). The extra fields
// are attributes only, so unpacking keeps the old length and order.
#include <pybind11/pybind11.h>

namespace rigsense::python {
namespace py = pybind11;

/// Gives `cls` the sequence protocol of `as_tuple(self)` (the old tuple, in its order).
template <typename T, typename... Options, typename AsTuple>
void add_tuple_protocol(py::class_<T, Options...>& cls, AsTuple as_tuple) {
  cls.def("__len__", [as_tuple](const T& self) { return py::len(as_tuple(self)); })
      .def("__getitem__",
           [as_tuple](const T& self, const py::object& index) {
             return as_tuple(self).attr("__getitem__")(index);
           })
      .def("__iter__", [as_tuple](const T& self) { return py::iter(as_tuple(self)); })
      .def("__eq__",
           [as_tuple](const T& self, const py::object& other) -> py::object {
             if (py::isinstance<T>(other))
               return py::bool_(as_tuple(self).equal(as_tuple(other.cast<const T&>())));
             if (py::isinstance<py::tuple>(other)) return py::bool_(as_tuple(self).equal(other));
             return py::reinterpret_borrow<py::object>(Py_NotImplemented);
           })
      .def("__ne__",
           [as_tuple](const T& self, const py::object& other) -> py::object {
             if (py::isinstance<T>(other))
               return py::bool_(!as_tuple(self).equal(as_tuple(other.cast<const T&>())));
             if (py::isinstance<py::tuple>(other)) return py::bool_(!as_tuple(self).equal(other));
             return py::reinterpret_borrow<py::object>(Py_NotImplemented);
           })
      .def("__hash__", [as_tuple](const T& self) { return py::hash(as_tuple(self)); });
}

}  // namespace rigsense::python
