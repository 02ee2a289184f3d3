#pragma once
// Test support: one degree in radians, declared once for the test files that use it (a test
// module's files share one translation unit in a unity build, where a constant defined in each
// file's anonymous namespace would be a redefinition).
#include <cmath>

namespace rigsense::testing {

inline constexpr double kDeg = M_PI / 180.0;

}  // namespace rigsense::testing
