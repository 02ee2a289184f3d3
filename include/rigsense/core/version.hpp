#pragma once
#include <string>

namespace rigsense {
/// The library version, "major.minor.patch" (compiled into rigsense::core).
std::string version();
}  // namespace rigsense
