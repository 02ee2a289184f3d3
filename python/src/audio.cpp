// rigsense._audio: bindings of include/rigsense/audio/.
#include "module_common.hpp"
#include "numpy_views.hpp"

PYBIND11_MODULE(_audio, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.audio compiled kernels (use rigsense.audio)";
}
