#pragma once
// ZeroMQ endpoints and their security. The default bind is loopback; a non-loopback bind must be
// asked for explicitly (allow_remote), and then CURVE encrypts and authenticates when keys are
// given (Z85 text, as zmq_curve_keypair / `rigsense-runner keygen` print them).
#include <string>
#include <utility>
#include <vector>

namespace rigsense::rig {

struct CurveKeys {
  std::string server_public;  ///< Z85, 40 characters
  std::string server_secret;  ///< the binding side only
  std::string client_public;  ///< the connecting side only
  std::string client_secret;
  /// The binding side: the public keys of the clients it serves (ZAP). A bind with keys and no
  /// list is refused (check_bind) unless allow_any_client: CURVE alone authenticates only the
  /// server, and its public key is no secret.
  std::vector<std::string> allowed_clients;
  /// The binding side: serve any client that knows the server's public key (encryption without
  /// client authentication); the runner warns of it in an event.
  bool allow_any_client = false;
  bool enabled() const { return !server_public.empty(); }
};

struct EndpointOptions {
  EndpointOptions() = default;
  EndpointOptions(std::string endpoint_, bool allow_remote_ = false, CurveKeys curve_ = {})
      : endpoint(std::move(endpoint_)), allow_remote(allow_remote_), curve(std::move(curve_)) {}
  std::string endpoint;       ///< "tcp://127.0.0.1:5560", "ipc:///tmp/rigsense.pub"
  bool allow_remote = false;  ///< must be true to bind a non-loopback address
  /// A non-loopback bind without CURVE keys is refused unless this is true too: anyone on that
  /// network could then read every message and send commands (the runner warns in an event).
  bool allow_plaintext = false;
  CurveKeys curve;
  /// A non-loopback bind in plain text (allowed by allow_plaintext): what the runner warns of.
  bool remote_plaintext() const {
    return allow_plaintext && !curve.enabled() && endpoint.rfind("tcp://", 0) == 0;
  }
};

/// True for tcp://127.x.x.x, tcp://localhost, tcp://[::1], ipc:// and inproc://.
bool is_loopback_endpoint(const std::string& endpoint);
/// Throws InvalidArgument(`argument`) for a non-loopback bind without allow_remote, one without
/// CURVE keys unless allow_plaintext, keys of the wrong length, CURVE keys without
/// curve.allowed_clients unless curve.allow_any_client, a tcp port outside 1-65535 (or "*"), or an
/// ipc:// path that exists and is not a stale socket: a file, or a socket another program listens
/// on (ZeroMQ would unlink either and bind in its place). A socket nobody listens on (connect()
/// is refused: its program ended without removing it) is replaced.
void check_bind(const EndpointOptions& options, const char* argument);

/// CURVE clients refused so far in this process: a key not in a socket's allowed_clients.
long long curve_clients_refused();

/// A fresh CURVE key pair {public, secret} in Z85.
std::pair<std::string, std::string> curve_keypair();

}  // namespace rigsense::rig
