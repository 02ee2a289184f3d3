#pragma once
// A scratch folder for a test process's files, removed when the process exits. ctest runs every
// test case in its own process (gtest_discover_tests), so a folder named by the pid and dropped
// at exit leaves nothing behind in the temp folder, run after run, whether the test passed or
// failed. RIGSENSE_KEEP_SCRATCH=1 keeps it for a post-mortem.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace rigsense::testing {

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix)
      : path_(std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    const char* keep = std::getenv("RIGSENSE_KEEP_SCRATCH");
    if (keep && *keep && std::string(keep) != "0") return;
    std::error_code ignored;  // a destructor at exit must not throw; a leftover is harmless
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The process's scratch folder, made on the first call (whose prefix names it), removed at exit.
inline const std::filesystem::path& process_scratch_dir(const std::string& prefix) {
  static const ScratchDir dir(prefix);
  return dir.path();
}

}  // namespace rigsense::testing
