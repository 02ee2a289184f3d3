#pragma once
// Where the bindings find a committed model: $`env_variable`, else the copy installed inside the
// package (rigsense/models/<relative>, put there by python/CMakeLists.txt, so a pip-installed
// rigsense has it), else the C++ default (rigsense::find_model: $RIGSENSE_MODEL_DIR, the installed
// models, the source tree's models/).
#include <pybind11/pybind11.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace rigsense::python {

/// rigsense/models beside the imported package.
inline std::filesystem::path package_models_dir() {
  const auto package = pybind11::module_::import("rigsense").attr("__file__").cast<std::string>();
  return std::filesystem::path(package).parent_path() / "models";
}

template <typename CppDefault>
std::string packaged_model_path(const char* env_variable, const std::filesystem::path& relative,
                                CppDefault cpp_default) {
  const char* env = std::getenv(env_variable);
  if (!(env && *env)) {
    const std::filesystem::path beside = package_models_dir() / relative;
    if (std::filesystem::is_regular_file(beside)) return beside.string();
  }
  return cpp_default();
}

/// The same for a folder of models: rigsense/models/`folder` beside the package when it is there
/// (and holds `required_file`, unless that is empty), else the C++ default (which reads
/// $`env_variable` itself).
template <typename CppDefault>
std::string packaged_model_dir(const char* env_variable, const std::filesystem::path& folder,
                               const std::string& required_file, CppDefault cpp_default) {
  const char* env = std::getenv(env_variable);
  if (!(env && *env)) {
    const std::filesystem::path beside = package_models_dir() / folder;
    if (required_file.empty() ? std::filesystem::is_directory(beside)
                              : std::filesystem::is_regular_file(beside / required_file))
      return beside.string();
  }
  return cpp_default();
}

}  // namespace rigsense::python
