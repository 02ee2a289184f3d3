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
  /// nice_increment > 0: the work runs that much nicer than the frame thread (Linux schedules
  /// threads one by one), so on a loaded rig the sets keep their CPU and the work takes what is
  /// left. 0 (the recognisers, whose results tests and users wait for): the same priority.
  explicit BackgroundTask(int nice_increment = 0) : nice_increment_(nice_increment) {}
  BackgroundTask(const BackgroundTask&) = delete;
  BackgroundTask& operator=(const BackgroundTask&) = delete;
  ~BackgroundTask() { wait(); }

  bool busy() const { return in_flight_.valid(); }
  void wait() {
    if (in_flight_.valid()) in_flight_.wait();
  }

  /// Runs `work()` on a thread of its own (nice_increment nicer). Call only when not busy().
  template <typename Work>
  void start(Work work) {
    in_flight_ = std::async(std::launch::async, [work = std::move(work), nice = nice_increment_]() mutable {
      if (nice > 0) lower_this_threads_priority(nice);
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
  /// The calling thread (a new one per start()) alone. Best effort: a process already at nice 19
  /// stays there, and OpenCV's own worker threads (its parallel_for_ pool) keep their priority.
  static void lower_this_threads_priority(int increment) {
    const auto tid = id_t(::syscall(SYS_gettid));
    errno = 0;
    const int nice = ::getpriority(PRIO_PROCESS, tid);
    if (errno == 0) ::setpriority(PRIO_PROCESS, tid, std::min(19, nice + increment));
  }

  int nice_increment_ = 0;
  std::future<Result> in_flight_;
};

}  // namespace rigsense::rig
