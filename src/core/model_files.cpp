#include "rigsense/core/model_files.hpp"

#include <cstdlib>
#include <filesystem>

#include "rigsense/core/errors.hpp"

#ifndef RIGSENSE_INSTALLED_MODEL_DIR
#error "RIGSENSE_INSTALLED_MODEL_DIR: set by cmake/RigsenseModules.cmake"
#endif
#ifndef RIGSENSE_SOURCE_MODEL_DIR
#error "RIGSENSE_SOURCE_MODEL_DIR: set by cmake/RigsenseModules.cmake"
#endif
#ifndef RIGSENSE_MODEL_DIR_FROM_EXECUTABLE
#error "RIGSENSE_MODEL_DIR_FROM_EXECUTABLE: set by cmake/RigsenseModules.cmake"
#endif

namespace rigsense {

std::vector<std::string> model_search_dirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("RIGSENSE_MODEL_DIR"); env && *env) dirs.push_back(env);
  dirs.push_back(RIGSENSE_INSTALLED_MODEL_DIR);
  // The running program's own prefix: <prefix>/bin/../share/rigsense/models, wherever the prefix is.
  std::error_code error;
  const std::filesystem::path program = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    const std::string beside =
        (program.parent_path() / RIGSENSE_MODEL_DIR_FROM_EXECUTABLE).lexically_normal().string();
    if (beside != dirs.back()) dirs.push_back(beside);
  }
  dirs.push_back(RIGSENSE_SOURCE_MODEL_DIR);
  return dirs;
}

std::string find_model(const char* env_variable, const std::string& relative, bool folder,
                       const std::string& what, const std::string& hint) {
  namespace fs = std::filesystem;
  const auto exists = [folder](const fs::path& p) {
    return folder ? fs::is_directory(p) : fs::is_regular_file(p);
  };
  if (const char* env = std::getenv(env_variable); env && *env) {
    if (!exists(env))
      throw FileError(std::string(env_variable) + "=" + env + ": not a " + (folder ? "folder" : "file"));
    return env;
  }
  std::string tried;
  for (const std::string& dir : model_search_dirs()) {
    const fs::path candidate = fs::path(dir) / relative;
    if (exists(candidate)) return candidate.string();
    tried += (tried.empty() ? "" : ", ") + candidate.string();
  }
  throw FileError(what + ": not found in " + tried + " (" + hint + "; or set " + env_variable + ")");
}

}  // namespace rigsense
