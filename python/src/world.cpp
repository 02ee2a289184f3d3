// rigsense._world: bindings of include/rigsense/world/.
#include "module_common.hpp"
#include "numpy_views.hpp"

PYBIND11_MODULE(_world, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.world compiled kernels (use rigsense.world)";
}
