#pragma once
// Where the real data (../shared/data) and the reference oracles live. RIGSENSE_DATA /
// RIGSENSE_REFERENCE override the configured defaults; tests skip with a clear message when a
// path is absent, since that data may not be republished with the project.
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "tree_paths.hpp"

namespace rigsense::testing {

inline std::filesystem::path env_or(const char* variable, const char* fallback) {
  const char* value = std::getenv(variable);
  return std::filesystem::path(value && *value ? value : fallback);
}

/// `relative` under the data folder, or nullopt when it is not there.
inline std::optional<std::filesystem::path> data_path(const std::string& relative) {
  const auto path = env_or("RIGSENSE_DATA", default_data_dir()) / relative;
  if (!std::filesystem::exists(path)) return std::nullopt;
  return path;
}

inline std::optional<std::filesystem::path> reference_path(const std::string& relative) {
  const auto path = env_or("RIGSENSE_REFERENCE", default_reference_dir()) / relative;
  if (!std::filesystem::exists(path)) return std::nullopt;
  return path;
}

}  // namespace rigsense::testing

/// Skips the current test when `relative` is absent from the data folder; binds the path.
#define RIGSENSE_REQUIRE_DATA(variable, relative)                                                  \
  const auto variable##_optional = ::rigsense::testing::data_path(relative);                       \
  if (!variable##_optional) {                                                                      \
    GTEST_SKIP() << "real data absent: " << relative << " not found under RIGSENSE_DATA (default " \
                 << ::rigsense::testing::default_data_dir() << ")";                                \
  }                                                                                                \
  const std::filesystem::path variable = *variable##_optional
