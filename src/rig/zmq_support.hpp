#pragma once
// Private to src/rig: the process's ZeroMQ context and socket set-up shared by the transport files.
#include <cerrno>
#include <chrono>
#include <zmq.hpp>

#include "rigsense/rig/endpoint.hpp"
#include "zap_handler.hpp"

namespace rigsense::rig::detail {

/// One context per process. Deliberately never destroyed: zmq_ctx_term at exit would block on any
/// socket a caller forgot to close, and a runner must be able to exit on SIGTERM.
inline zmq::context_t& zmq_context() {
  static auto* context = new zmq::context_t(1);
  return *context;
}

/// Linger 0 everywhere: unsent messages are not worth hanging a shutdown for (the JSONL log has them).
inline void configure_common(zmq::socket_t& socket) { socket.set(zmq::sockopt::linger, 0); }

inline void configure_curve_server(zmq::socket_t& socket, const CurveKeys& keys, const std::string& what) {
  if (!keys.enabled()) return;
  socket.set(zmq::sockopt::curve_server, 1);
  socket.set(zmq::sockopt::curve_secretkey, keys.server_secret);
  if (!keys.allowed_clients.empty()) require_allowed_clients(socket, keys.allowed_clients, what);
}

inline void configure_curve_client(zmq::socket_t& socket, const CurveKeys& keys) {
  if (!keys.enabled()) return;
  socket.set(zmq::sockopt::curve_serverkey, keys.server_public);
  socket.set(zmq::sockopt::curve_publickey, keys.client_public);
  socket.set(zmq::sockopt::curve_secretkey, keys.client_secret);
}

/// zmq::poll that treats a signal (EINTR: SIGINT/SIGTERM arriving) as "nothing yet", so the caller
/// loops back and sees its stop flag instead of dying on an exception.
inline int poll(zmq::pollitem_t* items, std::size_t count, std::chrono::milliseconds timeout) {
  try {
    return zmq::poll(items, count, timeout);
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return 0;
    throw;
  }
}

/// Binds and returns the endpoint actually bound (a "*" port resolved).
inline std::string bind(zmq::socket_t& socket, const std::string& endpoint) {
  socket.bind(endpoint);
  return socket.get(zmq::sockopt::last_endpoint);
}

}  // namespace rigsense::rig::detail
