// rigsense._face_frontend: bindings (filled in by its module's issue).
#include "module_common.hpp"
#include "numpy_views.hpp"

PYBIND11_MODULE(_face_frontend, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense face_frontend compiled kernels";
}
