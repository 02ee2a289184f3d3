#pragma once
// Where rigsense's models are found: the committed ones (landmarks, pupil refiner) and those
// scripts/fetch-pose-model builds (pose, face detection), for a build tree and an installed one.
#include <string>
#include <vector>

namespace rigsense {

/// The folders searched, in order: $RIGSENSE_MODEL_DIR when set; the install tree's
/// <datadir>/rigsense/models, where `cmake --install` puts models/ (fixed when the library was
/// configured: CMAKE_INSTALL_PREFIX); the source tree's models/ the library was built from.
std::vector<std::string> model_search_dirs();

/// The model `relative` (a file, or a folder when `folder`) under the first of
/// model_search_dirs() that has it. $`env_variable`, when set, names it directly and must exist.
/// FileError names `what`, every place tried and `hint` (how to get the model).
std::string find_model(const char* env_variable, const std::string& relative, bool folder,
                       const std::string& what, const std::string& hint);

}  // namespace rigsense
