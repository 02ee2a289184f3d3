#pragma once
// Private to src/face: where a model committed under models/ is found (the default_*_path()
// functions of the public headers): $`env_variable` when set, else the first of
// rigsense::model_search_dirs() that has it (an installed tree's, then the source tree's).
#include <filesystem>
#include <string>

#include "rigsense/core/model_files.hpp"

namespace rigsense::face::detail {

inline std::string committed_model_path(const char* env_variable, const std::filesystem::path& relative,
                                        const std::string& what) {
  return find_model(env_variable, relative.string(), false, what,
                    "committed under models/ of the source tree");
}

}  // namespace rigsense::face::detail
