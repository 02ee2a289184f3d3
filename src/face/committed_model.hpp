#pragma once
// Private to src/face: where a model committed under models/ of the source tree is found, with an
// environment variable that overrides it (the default_*_path() functions of the public headers).
#include <cstdlib>
#include <filesystem>
#include <string>

#include "rigsense/core/errors.hpp"

namespace rigsense::face::detail {

/// $`env_variable` when set (it must name a file), else models/`relative` of the source tree this
/// library was built from. Throws FileError naming what was tried.
inline std::string committed_model_path(const char* env_variable, const std::filesystem::path& relative,
                                        const std::string& what) {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv(env_variable); env && *env) {
    if (!fs::is_regular_file(env)) throw FileError(std::string(env_variable) + "=" + env + ": not a file");
    return env;
  }
  // This file is src/face/committed_model.hpp of the source tree.
  const fs::path source_tree = fs::path(__FILE__).parent_path().parent_path().parent_path();
  const fs::path committed = source_tree / "models" / relative;
  if (fs::is_regular_file(committed)) return committed.string();
  throw FileError(what + " " + committed.string() + ": not found (set " + env_variable + " to a model file)");
}

}  // namespace rigsense::face::detail
