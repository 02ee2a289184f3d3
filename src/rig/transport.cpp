// Messages as JSON, topic names, endpoint policy.
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>
#include <zmq.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "rigsense/core/errors.hpp"
#include "rigsense/rig/endpoint.hpp"
#include "rigsense/rig/message.hpp"
#include "rigsense/rig/primitive_topics.hpp"

namespace rigsense::rig {
namespace {
using nlohmann::json;

// JSON has no NaN: a missing number is null, and null reads back as NaN.
json number_or_null(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }
double number_from(const json& value) { return value.is_number() ? value.get<double>() : std::nan(""); }

/// The message in a parsed payload that has the required fields (json::type_error when one has the
/// wrong type).
Message message_fields(const json& j) {
  Message m;
  m.topic = j["topic"].get<std::string>();
  m.function = j.value("function", std::string());
  m.timestamp_s = number_from(j["timestamp_s"]);
  for (const auto& v : j["vector"]) m.vector.push_back(number_from(v));
  m.state = j["state"].get<int>();
  m.text = j.value("text", std::string());
  m.source = j.value("source", std::string());
  m.sequence = j.value("seq", std::int64_t(0));
  m.published_s = j.contains("published_s") ? number_from(j["published_s"]) : 0.0;
  if (j.contains("latency_ms") && j["latency_ms"].is_number())
    m.latency_s = j["latency_ms"].get<double>() / 1e3;
  m.note = j.value("note", std::string());
  return m;
}
/// Why binding `path` (an ipc:// endpoint's) would take another program's socket: "" when it is
/// stale (connect() refused: nobody listens), else the reason.
std::string live_socket(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.size() >= sizeof address.sun_path) return "the path is too long for a socket";
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::string("it cannot be probed (") + std::strerror(errno) + ")";
  const int connected = ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  const int error = errno;
  ::close(fd);
  if (connected == 0) return "another program listens on it";
  if (error == ECONNREFUSED) return "";
  return std::string("it is a socket that cannot be probed (") + std::strerror(error) + ")";
}

}  // namespace

std::string primitive_topic(int number) {
  require(number >= 1 && number <= 25, "number", "primitives are F1..F25, got F", number);
  return std::string(kPrimitiveTopics[std::size_t(number - 1)].topic);
}

std::string to_json(const Message& message) {
  json vector = json::array();
  for (double v : message.vector) vector.push_back(number_or_null(v));
  json j = {{"topic", message.topic},
            {"function", message.function},
            {"timestamp_s", message.timestamp_s},
            {"vector", vector},
            {"state", message.state},
            {"source", message.source},
            {"seq", message.sequence},
            {"published_s", message.published_s},
            {"latency_ms", std::isfinite(message.latency_s) ? json(message.latency_s * 1e3) : json(nullptr)}};
  if (!message.text.empty()) j["text"] = message.text;
  if (!message.note.empty()) j["note"] = message.note;
  // A text that is not UTF-8 (a driver's or a recogniser's bytes) is sent with U+FFFD in place of
  // the bad bytes; dump() would throw, and one message would stop the publisher.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

Message message_from_json(const std::string& payload) {
  json j;
  try {
    j = json::parse(payload);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number like 1e309
    throw InvalidArgument(std::string("payload: not JSON: ") + e.what());
  }
  require(j.is_object(), "payload", "must be a JSON object");
  for (const char* key : {"topic", "timestamp_s", "vector", "state"}) {
    require(j.contains(key), "payload", "missing field '", key, "'");
  }
  require(j["vector"].is_array(), "payload", "'vector' must be an array");
  try {
    return message_fields(j);
  } catch (const json::exception& e) {  // a field of the wrong type ("topic": 1, "state": "x")
    throw InvalidArgument(std::string("payload: a field has the wrong type: ") + e.what());
  }
}

bool is_loopback_endpoint(const std::string& endpoint) {
  if (endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0) return true;
  for (const char* prefix : {"tcp://127.", "tcp://localhost:", "tcp://[::1]:", "tcp://lo:"}) {
    if (endpoint.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

void check_bind(const EndpointOptions& options, const char* argument) {
  require(!options.endpoint.empty(), argument, "needs an endpoint like tcp://127.0.0.1:5560");
  require(
      options.allow_remote || is_loopback_endpoint(options.endpoint), argument, "'", options.endpoint,
      "' is not a loopback address: binding elsewhere must be explicit (allow_remote: true, and CURVE keys "
      "to authenticate)");
  require(is_loopback_endpoint(options.endpoint) || options.curve.enabled() || options.allow_plaintext,
          argument, "'", options.endpoint,
          "' is not a loopback address and has no CURVE keys: anyone on that network could read and command "
          "the rig. Give \"curve\" keys (rigsense-runner keygen), or \"allow_plaintext\": true to bind it "
          "in plain text anyway");
  require(options.curve.allowed_clients.empty() || options.curve.enabled(), argument,
          "curve.allowed_clients needs the server's keys (server_public, server_secret) as well");
  require(
      !options.curve.enabled() || !options.curve.allowed_clients.empty() || options.curve.allow_any_client,
      argument, "'", options.endpoint, "' has CURVE keys (server_public ", options.curve.server_public,
      ") but no curve.allowed_clients: any client that knows that public key would be served",
      std::string(argument) == "control" ? " and could command the rig" : "",
      ". List the clients' public keys (rigsense-runner keygen prints a pair for each), or give "
      "\"allow_any_client\": true to serve any client (warned of in an event)");
  if (options.curve.enabled()) {
    require(options.curve.server_public.size() == 40 && options.curve.server_secret.size() == 40, argument,
            "CURVE keys are 40 Z85 characters (rigsense-runner keygen prints a pair)");
    require(zmq_has("curve") != 0, argument, "this libzmq has no CURVE support");
  }
  const std::string& e = options.endpoint;
  if (e.rfind("tcp://", 0) == 0) {
    const std::size_t colon = e.rfind(':');
    const std::string port = colon == std::string::npos || colon < 6 ? "" : e.substr(colon + 1);
    const bool digits = !port.empty() && port.size() <= 5 &&
                        std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; });
    require(port == "*" || (digits && std::stoi(port) >= 1 && std::stoi(port) <= 65535), argument, "'", e,
            "': the port must be 1-65535 or * (any free one)");
  }
  if (e.rfind("ipc://", 0) == 0) {
    std::error_code error;
    const std::string path = e.substr(6);
    // The socket's folder is the runner's own: owned by this user and writable by it alone (a
    // runtime folder such as $XDG_RUNTIME_DIR, or one made with mode 0700). In a folder others can
    // write to (/tmp), another user could put a socket or a link there first, or replace ours.
    const std::filesystem::path folder = std::filesystem::absolute(path, error).parent_path();
    struct stat folder_status {};
    require(::stat(folder.c_str(), &folder_status) == 0 && S_ISDIR(folder_status.st_mode), argument, "'", e,
            "': the folder ", folder.string(), " does not exist");
    require(folder_status.st_uid == ::geteuid() && (folder_status.st_mode & (S_IWGRP | S_IWOTH)) == 0,
            argument, "'", e, "': the folder ", folder.string(),
            " must be this user's and writable by it alone (a runtime folder such as $XDG_RUNTIME_DIR, or "
            "one made with mode 0700); others can write to this one");
    // ZeroMQ unlinks whatever is at the path before it binds: a file there would be lost, and a
    // live socket's program would get "Connection refused" from then on.
    const auto status = std::filesystem::symlink_status(path, error);
    require(!std::filesystem::exists(status) || std::filesystem::is_socket(status), argument, "'", e,
            "': the path exists and is not a socket; binding would replace it");
    const std::string live = std::filesystem::exists(status) ? live_socket(path) : "";
    require(live.empty(), argument, "'", e, "': ", live,
            "; binding would replace it. Choose another path (a stale socket, one nobody listens on, is "
            "replaced)");
  }
}

std::pair<std::string, std::string> curve_keypair() {
  char public_key[41] = {0}, secret_key[41] = {0};
  require(zmq_curve_keypair(public_key, secret_key) == 0, "curve", "this libzmq has no CURVE support");
  return {public_key, secret_key};
}

}  // namespace rigsense::rig
