#pragma once
// A SUB socket that yields decoded messages: the fuser reads its nodes with it, tests read the
// runner. Connects to one or more endpoints; topics are prefixes ("" = everything). Whatever a
// peer sends, receive() never throws: a message without its two parts, whose payload is over
// kMaxMessageBytes (not parsed) or is not a message's JSON is skipped and counted. ZeroMQ's
// ZMQ_MAXMSGSIZE is not used: a message over it cut the node off for good (the SUB did not
// reconnect, tested); an allowed-clients CURVE config is what keeps strangers out.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/rig/endpoint.hpp"
#include "rigsense/rig/message.hpp"

namespace rigsense::rig {

class Subscriber {
 public:
  static constexpr std::size_t kMaxMessageBytes = 1 << 20;  ///< node messages are a few kB

  /// `queue_messages`: ZeroMQ's receive high-water mark, the most messages queued before new
  /// ones are dropped: a reader that must stay current (the fuser) keeps it small, so a peer that
  /// floods it costs seconds of backlog at most, not minutes.
  Subscriber(const std::vector<std::string>& endpoints, const std::vector<std::string>& topics,
             const CurveKeys& curve = {}, int queue_messages = 100000);
  ~Subscriber();
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;
  /// The next message within `timeout_s`; nullopt on timeout, and after 1000 bad messages in a row
  /// (a flood of them must not hold the caller). A bad message is skipped and counted in
  /// malformed().
  std::optional<Message> receive(double timeout_s);
  /// Read from any thread (the runner's status).
  std::int64_t malformed() const { return malformed_.load(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<std::int64_t> malformed_{0};
};

}  // namespace rigsense::rig
