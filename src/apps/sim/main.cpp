// rigsense-sim: writes a simulated session with ground truth (docs/world.md). The scenario and the
// renderer live in the Python package (rigsense.sim: numpy + OpenCV + the scikit-image face
// texture); this tool runs it with the same arguments, so C++-only users and scripts get one
// command:  rigsense-sim --out DIR --seconds S --seed N [--fps F]
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << "usage: rigsense-sim --out DIR [--seconds S] [--seed N] [--fps F]\n"
                   "Writes a session of the report 001 rig with the ground truth of every primitive\n"
                   "(runs /usr/bin/python3 -m rigsense.sim; docs/world.md).\n";
      return 0;
    }
  }
  // In a build tree the package sits in <build>/python beside src/apps/<tool>; prefer it.
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    for (const fs::path& candidate : {exe.parent_path() / "../../python", exe.parent_path() / "../python"}) {
      if (fs::exists(candidate / "rigsense" / "sim" / "__init__.py")) {
        const char* old = std::getenv("PYTHONPATH");
        const std::string value =
            fs::canonical(candidate).string() + (old && *old ? std::string(":") + old : "");
        setenv("PYTHONPATH", value.c_str(), 1);
        break;
      }
    }
  }
  const char* python = std::getenv("RIGSENSE_PYTHON");
  const std::string interpreter = python && *python ? python : "/usr/bin/python3";
  std::vector<std::string> args = {interpreter, "-m", "rigsense.sim"};
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  std::vector<char*> raw;
  for (auto& s : args) raw.push_back(s.data());
  raw.push_back(nullptr);
  execv(interpreter.c_str(), raw.data());
  std::cerr << "rigsense-sim: cannot run " << interpreter << " (set RIGSENSE_PYTHON)\n";
  return 127;
}
