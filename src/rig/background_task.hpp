#pragma once
// One piece of a module's work at a time off the frame thread (the recognisers take far longer
// than a frame period, and a set must never wait for them). The destructor waits for the work in
// flight, because it uses its module's recogniser: declare the task after what its work uses.
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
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

  /// Runs `work()` on a thread of its own, at a lower scheduling priority (nice + kNiceIncrement)
  /// than the frame thread's: on a loaded rig the sets keep their CPU and the background work
  /// takes what is left. Call only when not busy().
  template <typename Work>
  void start(Work work) {
    in_flight_ = std::async(std::launch::async, [work = std::move(work)]() mutable {
      lower_this_threads_priority();
      return work();
    });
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
  static constexpr int kNiceIncrement = 10;
  /// Linux schedules threads one by one: the calling thread (a new one per start()) alone.
  static void lower_this_threads_priority() {
    const auto tid = id_t(::syscall(SYS_gettid));
    errno = 0;
    const int nice = ::getpriority(PRIO_PROCESS, tid);
    if (errno == 0) ::setpriority(PRIO_PROCESS, tid, std::min(19, nice + kNiceIncrement));  // best effort
  }

  std::future<Result> in_flight_;
};

}  // namespace rigsense::rig
