#pragma once
// Where the bindings find a committed model: $`env_variable`, else the copy installed inside the
// package (rigsense/models/<relative>, put there by python/CMakeLists.txt, so a pip-installed
// rigsense has it), else the C++ default (the source tree's models/<relative>).
#include <pybind11/pybind11.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace rigsense::python {

template <typename CppDefault>
std::string packaged_model_path(const char* env_variable, const std::filesystem::path& relative,
                                CppDefault cpp_default) {
  namespace fs = std::filesystem;
  const char* env = std::getenv(env_variable);
  if (!(env && *env)) {
    const auto package = pybind11::module_::import("rigsense").attr("__file__").cast<std::string>();
    const fs::path beside = fs::path(package).parent_path() / "models" / relative;
    if (fs::is_regular_file(beside)) return beside.string();
  }
  return cpp_default();
}

}  // namespace rigsense::python
