// rigsense._lbp: bindings (filled in by its module's issue).
#include "module_common.hpp"
#include "numpy_views.hpp"

PYBIND11_MODULE(_lbp, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense lbp compiled kernels";
}
