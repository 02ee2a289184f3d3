#pragma once
// Two clocks, named by what they are for:
//  - wall_time_s(): seconds since the Unix epoch (system_clock). Host timestamps use it, because
//    they must be comparable across machines (a fuser aligns the nodes' wall clocks);
//  - monotonic_time_s(): steady_clock seconds, for latencies, rates and timeouts, which must not
//    jump when NTP steps the wall clock.
#include <chrono>

namespace rigsense::rig {

inline double wall_time_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

inline double monotonic_time_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace rigsense::rig
