#pragma once
// Private to src/face: the container format of the saved recognisers. A file is a sequence of
//   <name> <payload bytes> <FNV-1a 64 of the payload, hex>\n<payload>\n
// sections, so truncation and corruption are detected before any payload is parsed (libsvm's
// own loader is not robust to damaged input). Floats are raw little-endian IEEE 754.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <istream>
#include <map>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::face::serial {

inline std::string exact(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

inline uint64_t fnv1a(const std::string& bytes) {
  uint64_t hash = 1469598103934665603ull;
  for (unsigned char byte : bytes) hash = (hash ^ byte) * 1099511628211ull;
  return hash;
}

inline void append_floats(std::string& blob, const float* values, size_t count) {
  blob.append(reinterpret_cast<const char*>(values), count * sizeof(float));
}
inline void append_floats(std::string& blob, const std::vector<float>& values) {
  append_floats(blob, values.data(), values.size());
}
inline void append_ints(std::string& blob, const std::vector<int32_t>& values) {
  blob.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(int32_t));
}

inline void write_section(std::ostream& out, const std::string& name, const std::string& payload) {
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a(payload)));
  out << name << ' ' << payload.size() << ' ' << hash << '\n';
  out.write(payload.data(), std::streamsize(payload.size()));
  out << '\n';
}

/// "key value" lines of a header section.
class KeyValues {
 public:
  KeyValues(std::map<std::string, std::string> values, std::string source)
      : values_(std::move(values)), source_(std::move(source)) {}
  const std::string& text(const std::string& key) const {
    const auto it = values_.find(key);
    if (it == values_.end()) throw FileError(source_ + ": missing field '" + key + "'");
    return it->second;
  }
  double number(const std::string& key) const {
    const std::string& value = text(key);
    char* end = nullptr;
    const double out = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0')
      throw FileError(source_ + ": field '" + key + "' is not a number");
    return out;
  }
  long integer(const std::string& key) const {
    const std::string& value = text(key);
    char* end = nullptr;
    const long out = std::strtol(value.c_str(), &end, 10);
    if (end == value.c_str() || *end != '\0')
      throw FileError(source_ + ": field '" + key + "' is not an integer");
    return out;
  }
  bool has(const std::string& key) const { return values_.count(key) != 0; }

 private:
  std::map<std::string, std::string> values_;
  std::string source_;
};

class Reader {
 public:
  Reader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

  /// The payload of the next section, which must be called `name`; throws FileError otherwise.
  std::string section(const std::string& name) {
    std::string line;
    if (!std::getline(in_, line)) fail("ends before section '" + name + "'");
    if (line.size() > 200 || line.compare(0, name.size() + 1, name + " ") != 0) {
      fail("expected section '" + name + "' (not a rigsense model file, or a damaged one)");
    }
    std::istringstream fields(line.substr(name.size() + 1));
    unsigned long long bytes = 0;
    std::string hash;
    if (!(fields >> bytes >> hash) || bytes > (1ull << 34)) fail("bad header of section '" + name + "'");
    std::string payload(size_t(bytes), '\0');
    in_.read(payload.data(), std::streamsize(bytes));
    if (size_t(in_.gcount()) != bytes || in_.get() != '\n') fail("section '" + name + "' is truncated");
    char expected[24];
    std::snprintf(expected, sizeof expected, "%016llx", static_cast<unsigned long long>(fnv1a(payload)));
    if (hash != expected) fail("section '" + name + "' is corrupt (checksum mismatch)");
    return payload;
  }

  KeyValues key_values(const std::string& name) {
    std::istringstream lines(section(name));
    std::map<std::string, std::string> values;
    std::string line;
    while (std::getline(lines, line)) {
      const auto space = line.find(' ');
      if (space == std::string::npos) fail("bad line in section '" + name + "': " + line);
      values[line.substr(0, space)] = line.substr(space + 1);
    }
    return KeyValues(std::move(values), source_);
  }

  [[noreturn]] void fail(const std::string& what) const { throw FileError(source_ + ": " + what); }

 private:
  std::istream& in_;
  std::string source_;
};

/// A private file in the temporary directory, removed on destruction (libsvm reads and writes
/// models only through file names).
class TemporaryFile {
 public:
  explicit TemporaryFile(const std::string& stem) {
    std::string pattern = (std::filesystem::temp_directory_path() / (stem + "-XXXXXX")).string();
    const int fd = mkstemp(pattern.data());
    if (fd < 0) throw FileError("cannot create a temporary file like " + pattern);
    ::close(fd);
    path_ = pattern;
  }
  ~TemporaryFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Writes a model file through `write(std::ostream&)`; FileError naming the file when it cannot be
/// opened or written.
template <typename Write>
void save_model_file(const std::string& path, Write&& write) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw FileError(path + ": cannot open for writing");
  write(out);
  if (!out) throw FileError(path + ": write failed");
}

/// Reads a model file through `read(std::istream&, path)`; FileError naming the file when it
/// cannot be opened (the reader names the file in its own errors).
template <typename Read>
auto load_model_file(const std::string& path, Read&& read) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open");
  return read(in, path);
}

inline std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_whole_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) throw FileError(path + ": write failed");
}

}  // namespace rigsense::face::serial
