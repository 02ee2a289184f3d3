// rigsense._face: bindings of include/rigsense/face/.
#include "module_common.hpp"
#include "numpy_views.hpp"

PYBIND11_MODULE(_face, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.face compiled kernels (use rigsense.face)";
}
