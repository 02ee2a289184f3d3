#pragma once
// The runner's edge of the world state (report 001 §2, §4.4): modules write typed entries into
// world::WorldState and say which sensors each came from (EntrySources); once per frame set the
// runner takes one snapshot and evaluates F1-F25 (world/primitives.hpp) plus the camera
// selection's camID on it. A primitive's state is 0 when its result failed, when none of its
// inputs has ever been written ("no module writes ..."), when it is stale, or when a sensor behind
// one of its inputs is down (the runner checks the sensors; this file only lists them).
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/world/primitives.hpp"
#include "rigsense/world/state.hpp"

namespace rigsense::rig {

/// Where a world entry's latest value came from, and why it is invalid when it is.
struct EntrySource {
  std::vector<std::string> sensors;
  std::string note;
};

/// Per world entry name (as world::WorldState::invalidate names them): its sensors and note.
class EntrySources {
 public:
  void set(const std::string& entry, std::vector<std::string> sensors, std::string note = {}) {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_[entry] = {std::move(sensors), std::move(note)};
  }
  std::optional<EntrySource> get(const std::string& entry) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = entries_.find(entry);
    if (it == entries_.end()) return std::nullopt;
    return it->second;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, EntrySource> entries_;
};

/// The arguments the published primitives are evaluated with (the seed's ports take none: these
/// are rigsense's choices, docs/runner.md).
struct PublishedPrimitiveArguments {
  world::PrimitiveOptions options;
  std::optional<double> sound_threshold_db;       ///< F16: the control socket's sound_level, in dBFS
  world::Hand tracked_hand = world::Hand::right;  ///< F24 (the hand the seed's waving uses)
};

/// One evaluated primitive: Table 2.1's function name, the seed's vector, and the world entries
/// it read.
struct EvaluatedPrimitive {
  std::string function;
  bool success = false;
  double timestamp_s = 0;
  std::vector<double> vector;
  std::string text;  ///< recognizeSpeech
  std::string note;  ///< why it failed, where the inputs alone do not say
  std::vector<std::string> inputs;
};

/// F1-F25 in kPrimitiveTopics order, then "selectedCamera" ([rig index of the camera]).
/// Arguments the seed leaves implicit: F11 meets the table plane; F14's region is the table's
/// neighbourhood (0.3 m above to 0.05 m below it, the whole table area); F15 and F25 take the
/// lowest object id; F19 asks which object is at the right hand.
std::vector<EvaluatedPrimitive> evaluate_primitives(const world::WorldSnapshot& snapshot,
                                                    const PublishedPrimitiveArguments& arguments);

}  // namespace rigsense::rig
