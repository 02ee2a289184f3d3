// rigsense._tracking: bindings of include/rigsense/tracking/.
#include "module_common.hpp"
#include "numpy_views.hpp"

PYBIND11_MODULE(_tracking, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.tracking compiled kernels (use rigsense.tracking)";
}
