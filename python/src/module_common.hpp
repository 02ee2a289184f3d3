#pragma once
// What every extension module shares. Exceptions map the same way everywhere:
//   rigsense::InvalidArgument (a std::invalid_argument) -> ValueError (pybind11's default)
//   rigsense::FileError -> rigsense.FileError (an OSError), registered once by rigsense._geometry
//   with a translator that pybind11 shares between the modules of one process.
#include <pybind11/pybind11.h>

#include "rigsense/core/errors.hpp"

namespace rigsense::python {
/// Call first in every module but _geometry: loads _geometry (its types and FileError).
inline void register_common(pybind11::module_ m) {
  (void)m;
  pybind11::module_::import("rigsense._geometry");
}
}  // namespace rigsense::python
