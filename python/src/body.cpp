// rigsense._body: bindings of include/rigsense/body/.
#include "module_common.hpp"
#include "numpy_views.hpp"

PYBIND11_MODULE(_body, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.body compiled kernels (use rigsense.body)";
}
