#pragma once
// Three tiers of failure (docs/CONVENTIONS.md):
//  - a broken precondition inside the library is a bug: RIGSENSE_ASSERT;
//  - bad input or configuration throws InvalidArgument (a std::invalid_argument, so pybind11
//    raises ValueError) with a message naming the argument and the offending value;
//  - an expected miss (no face, too few inliers, silence) is success=false or std::optional.
// The library never prints.
#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "rigsense/core/printable_text.hpp"

namespace rigsense {

/// Bad input or configuration: the message names the argument and what was wrong with it.
/// Messages are printable_text: what they quote from the input cannot make them unreadable.
class InvalidArgument : public std::invalid_argument {
 public:
  explicit InvalidArgument(const std::string& message) : std::invalid_argument(printable_text(message)) {}
  explicit InvalidArgument(const char* message) : InvalidArgument(std::string(message)) {}
};

/// A file that cannot be read or parsed: the message names the file (and the line where known).
/// Messages are printable_text: a corrupted file's bytes quoted in them are escaped.
class FileError : public std::runtime_error {
 public:
  explicit FileError(const std::string& message) : std::runtime_error(printable_text(message)) {}
  explicit FileError(const char* message) : FileError(std::string(message)) {}
};

namespace detail {
template <typename... Parts>
std::string concat(Parts&&... parts) {
  std::ostringstream out;
  (out << ... << std::forward<Parts>(parts));
  return out.str();
}
}  // namespace detail

/// Throws InvalidArgument("<argument>: <message parts...>") unless `condition` holds.
template <typename... Parts>
void require(bool condition, const char* argument, Parts&&... message) {
  if (!condition) {
    throw InvalidArgument(detail::concat(argument, ": ", std::forward<Parts>(message)...));
  }
}

/// Throws InvalidArgument naming `argument` unless `value` is finite.
template <typename Scalar>
void require_finite(Scalar value, const char* argument) {
  require(std::isfinite(value), argument, "must be finite, got ", value);
}

}  // namespace rigsense

#define RIGSENSE_ASSERT(condition) assert(condition)
