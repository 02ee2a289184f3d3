#pragma once
// Private to src/rig: ZeroMQ's authentication protocol (ZAP, RFC 27) for CURVE servers that name
// the clients they accept. CURVE alone authenticates the server: any client that knows the
// server's public key was served (issue 31: a random key pair received everything and its
// "stop" worked). A socket whose CurveKeys list allowed_clients gets a ZAP domain of its own, and
// this process-wide handler (inproc://zeromq.zap.01 on the process's context) accepts a CURVE
// client in that domain only when its public key is listed. Domains without a list are accepted
// as before.
#include <string>
#include <vector>

#include <zmq.hpp>

namespace rigsense::rig::detail {

/// Starts the handler if needed, registers `allowed_clients_z85` (40-character Z85 public keys)
/// for a new domain, and sets that domain on `socket` (before it binds). Throws InvalidArgument
/// naming a key that is not Z85.
void require_allowed_clients(zmq::socket_t& socket, const std::vector<std::string>& allowed_clients_z85,
                             const std::string& what);

/// How many CURVE clients the handler has refused so far (all domains), for tests and status.
long long refused_clients();

}  // namespace rigsense::rig::detail
