// rigsense._rig: bindings of include/rigsense/rig/.
#include "module_common.hpp"
#include "numpy_views.hpp"

PYBIND11_MODULE(_rig, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.rig compiled kernels (use rigsense.rig)";
}
