#pragma once
// One piece of a module's work at a time off the frame thread (the recognisers take far longer
// than a frame period, and a set must never wait for them). The destructor waits for the work in
// flight, because it uses its module's recogniser: declare the task after what its work uses.
#include <chrono>
#include <exception>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/rig/primitive_evaluation.hpp"

namespace rigsense::rig {

template <typename Result>
class BackgroundTask {
 public:
  BackgroundTask() = default;
  BackgroundTask(const BackgroundTask&) = delete;
  BackgroundTask& operator=(const BackgroundTask&) = delete;
  ~BackgroundTask() { wait(); }

  bool busy() const { return in_flight_.valid(); }
  void wait() {
    if (in_flight_.valid()) in_flight_.wait();
  }

  /// Runs `work()` on a thread of its own; call only when not busy().
  template <typename Work>
  void start(Work work) {
    in_flight_ = std::async(std::launch::async, std::move(work));
  }

  /// The finished result, if one is ready. When the work threw: none, and each of `entries`
  /// says "recognition failed: ..." with `sensors` (the next work still runs).
  std::optional<Result> take_finished(EntrySources& sources, const std::vector<std::string>& entries,
                                      const std::vector<std::string>& sensors) {
    if (!busy() || in_flight_.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
      return std::nullopt;
    try {
      return in_flight_.get();
    } catch (const std::exception& e) {
      for (const auto& entry : entries)
        sources.set(entry, sensors, std::string("recognition failed: ") + e.what());
      return std::nullopt;
    }
  }

 private:
  std::future<Result> in_flight_;
};

}  // namespace rigsense::rig
