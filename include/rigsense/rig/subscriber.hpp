#pragma once
// A SUB socket that yields decoded messages: the fuser reads its nodes with it, tests read the
// runner. Connects to one or more endpoints; topics are prefixes ("" = everything).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/rig/endpoint.hpp"
#include "rigsense/rig/message.hpp"

namespace rigsense::rig {

class Subscriber {
 public:
  Subscriber(const std::vector<std::string>& endpoints, const std::vector<std::string>& topics,
             const CurveKeys& curve = {});
  ~Subscriber();
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;
  /// The next message within `timeout_s`; nullopt on timeout. A payload that does not parse is
  /// skipped and counted in malformed().
  std::optional<Message> receive(double timeout_s);
  std::int64_t malformed() const { return malformed_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::int64_t malformed_ = 0;
};

}  // namespace rigsense::rig
