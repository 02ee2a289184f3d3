#pragma once
// Where modules leave their results for the primitives: per primitive function name (Table 2.1's,
// e.g. "getArmAngle"), the seed's vector, its time, a valid flag, and the sensors it came from (so
// a sensor that drops out turns its primitives' state to 0). It stands in for the world state of
// report 001 §2 (V1-V29) at the runner's edge: modules write, the publisher reads one consistent
// snapshot per frame set.
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace rigsense::rig {

struct BoardEntry {
  std::vector<double> vector;
  double timestamp_s = 0;
  bool valid = false;
  std::string text;                  ///< recognizeSpeech
  std::vector<std::string> sensors;  ///< where it came from
  std::string note;                  ///< why invalid, when it is
};

class PrimitiveBoard {
 public:
  void write(const std::string& function, BoardEntry entry) {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_[function] = std::move(entry);
  }
  std::optional<BoardEntry> read(const std::string& function) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = entries_.find(function);
    if (it == entries_.end()) return std::nullopt;
    return it->second;
  }
  std::map<std::string, BoardEntry> snapshot() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return entries_;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, BoardEntry> entries_;
};

}  // namespace rigsense::rig
