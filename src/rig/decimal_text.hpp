#pragma once
// Numbers in the modules' notes ("probability 0.65"): fixed-point with two decimals.
#include <cstdio>
#include <string>

namespace rigsense::rig {

inline std::string two_decimals(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", value);
  return text;
}

}  // namespace rigsense::rig
