#pragma once
// Summary statistics the tests state their bounds in.
#include <algorithm>
#include <stdexcept>
#include <vector>

namespace rigsense::testing {

/// The median of `v` (taken by value: it is reordered); of an even count, the upper of the two
/// middle values, so a bound on it is never looser than on the mean of the two.
inline double median(std::vector<double> v) {
  if (v.empty()) throw std::invalid_argument("median of no values");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace rigsense::testing
