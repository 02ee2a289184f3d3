#include "rigsense/core/version.hpp"

namespace rigsense {
std::string version() { return RIGSENSE_VERSION_STRING; }
}  // namespace rigsense
