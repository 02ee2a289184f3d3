#pragma once
// The runner's REP control socket, on its own thread. Requests and replies are JSON objects:
//   {"cmd": "status"}                               -> the status object
//   {"cmd": "start"} / {"cmd": "stop"}              -> publishing resumes / pauses (sources keep running)
//   {"cmd": "set_threshold", "name": N, "value": V} -> sets a named threshold (e.g. "sound_level")
//   {"cmd": "time"}                                 -> {"t_receive_s", "t_send_s"}: clock offset probes
//   {"cmd": "shutdown"}                             -> the runner stops as on SIGTERM
// A reply always has "ok" (true/false) and, when false, "error". No request can stop the server:
// bytes that are not JSON (or not UTF-8), a multipart message, a request over kMaxRequestBytes,
// a "cmd" that is not a string, or a handler that throws each get {"ok": false, "error": ...}; a
// request over 16 x kMaxRequestBytes is dropped by ZeroMQ before it is held.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "rigsense/rig/endpoint.hpp"

namespace rigsense::rig {

class ControlServer {
 public:
  static constexpr std::size_t kMaxRequestBytes = 64 * 1024;

  /// `handle` gets the request text and returns the reply text (JSON); it runs on the server's
  /// thread. `clock` gives the wall time used in "time" replies (a node may run a skewed clock).
  ControlServer(EndpointOptions bind, std::function<std::string(const std::string&)> handle,
                std::function<double()> clock);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;
  void stop();
  const std::string& endpoint() const { return endpoint_; }

 private:
  void run();
  std::string reply_to(const std::string& request, double t_receive_s);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::function<std::string(const std::string&)> handle_;
  std::function<double()> clock_;
  std::string endpoint_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// Sends one request to a control socket and waits for the reply; nullopt-like empty string on
/// timeout (the REQ socket is then discarded, as ZeroMQ's lazy-pirate pattern requires).
std::string control_request(const std::string& endpoint, const std::string& request, double timeout_s = 1.0,
                            const CurveKeys& curve = {});

/// One NTP-style probe of a control socket: returns {t0, t1, t2, t3} or empty on timeout.
/// `local_clock` is the caller's wall clock.
bool probe_clock(const std::string& endpoint, std::function<double()> local_clock, double timeout_s,
                 double& t0, double& t1, double& t2, double& t3, const CurveKeys& curve = {});

}  // namespace rigsense::rig
