// rigsense._pose: bindings (filled in by its module's issue).
#include "module_common.hpp"
#include "numpy_views.hpp"

PYBIND11_MODULE(_pose, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense pose compiled kernels";
}
