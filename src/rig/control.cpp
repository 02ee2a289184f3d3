#include "rigsense/rig/control.hpp"

#include <nlohmann/json.hpp>

#include "rigsense/core/errors.hpp"
#include "zmq_support.hpp"

namespace rigsense::rig {

struct ControlServer::Impl {
  zmq::socket_t socket{detail::zmq_context(), zmq::socket_type::rep};
};

ControlServer::ControlServer(EndpointOptions bind, std::function<std::string(const std::string&)> handle,
                             std::function<double()> clock)
    : impl_(std::make_unique<Impl>()), handle_(std::move(handle)), clock_(std::move(clock)) {
  check_bind(bind, "control");
  detail::configure_common(impl_->socket);
  detail::configure_curve_server(impl_->socket, bind.curve, "control");
  // Beyond this ZeroMQ drops the request and the peer before any byte is held (a 100 MB request
  // once stayed as 107 MB of RSS); between kMaxRequestBytes and this, the reply says it is too large.
  impl_->socket.set(zmq::sockopt::maxmsgsize, std::int64_t(16 * kMaxRequestBytes));
  try {
    endpoint_ = detail::bind(impl_->socket, bind.endpoint);
  } catch (const zmq::error_t& e) {
    throw InvalidArgument("control: cannot bind '" + bind.endpoint + "': " + e.what());
  }
  thread_ = std::thread([this] { run(); });
}

ControlServer::~ControlServer() { stop(); }

void ControlServer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

namespace {

/// A reply that is always valid JSON, whatever bytes the error text holds (a request's invalid
/// UTF-8 quoted in a parser's message once made the reply itself throw and killed the runner).
std::string error_reply(const std::string& error) {
  return nlohmann::json{{"ok", false}, {"error", error}}.dump(-1, ' ', false,
                                                              nlohmann::json::error_handler_t::replace);
}

}  // namespace

std::string ControlServer::reply_to(const std::string& text, double t_receive_s) {
  if (text.size() > kMaxRequestBytes) {
    return error_reply("request too large: " + std::to_string(text.size()) + " bytes (at most " +
                       std::to_string(kMaxRequestBytes) + ")");
  }
  try {
    const auto j = nlohmann::json::parse(text);
    if (j.is_object() && j.contains("cmd") && j["cmd"].is_string() && j["cmd"].get<std::string>() == "time") {
      // Answered here, not by the handler, so the probe's t1..t2 stays as short as possible.
      return nlohmann::json{{"ok", true}, {"t_receive_s", t_receive_s}, {"t_send_s", clock_()}}.dump();
    }
    if (j.is_string()) return handle_(text);  // the short form: "status"
    if (!j.is_object())
      return error_reply("bad request: must be a JSON object such as {\"cmd\": \"status\"}");
    if (!j.contains("cmd") || !j["cmd"].is_string())
      return error_reply("bad request: \"cmd\" must be a string");
    return handle_(text);
  } catch (const std::exception& e) {
    return error_reply(std::string("bad request: ") + e.what());
  } catch (...) {
    return error_reply("bad request");
  }
}

void ControlServer::run() {
  zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
  while (!stop_) {
    try {
      if (detail::poll(&item, 1, std::chrono::milliseconds(50)) == 0) continue;
      zmq::message_t request;
      if (!impl_->socket.recv(request, zmq::recv_flags::dontwait)) continue;
      const double t_receive = clock_();
      // A REP socket must take every part of a request before it may reply (a two-part request
      // from a plain REQ socket once made the send throw and killed the runner).
      std::size_t parts = 1;
      for (bool more = request.more(); more; ++parts) {
        zmq::message_t part;
        if (!impl_->socket.recv(part, zmq::recv_flags::none)) break;
        more = part.more();
      }
      const std::string reply =
          parts > 1
              ? error_reply("bad request: " + std::to_string(parts) + " parts; a request is one JSON message")
              : reply_to(request.to_string(), t_receive);
      impl_->socket.send(zmq::buffer(reply), zmq::send_flags::none);
    } catch (const zmq::error_t&) {
      // A peer that went away mid-request, or a socket in a state the request left it in: the
      // server goes on (REP recovers on the next request).
      continue;
    }
  }
  impl_->socket.close();
}

namespace {
bool round_trip(const std::string& endpoint, const std::string& request, double timeout_s,
                const CurveKeys& curve, std::string& reply) {
  zmq::socket_t socket(detail::zmq_context(), zmq::socket_type::req);
  detail::configure_common(socket);
  detail::configure_curve_client(socket, curve);
  socket.connect(endpoint);
  socket.send(zmq::buffer(request), zmq::send_flags::none);
  zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
  if (detail::poll(&item, 1, std::chrono::milliseconds(long(timeout_s * 1000))) == 0) return false;
  zmq::message_t message;
  if (!socket.recv(message, zmq::recv_flags::dontwait)) return false;
  reply = message.to_string();
  return true;
}
}  // namespace

std::string control_request(const std::string& endpoint, const std::string& request, double timeout_s,
                            const CurveKeys& curve) {
  std::string reply;
  return round_trip(endpoint, request, timeout_s, curve, reply) ? reply : std::string();
}

bool probe_clock(const std::string& endpoint, std::function<double()> local_clock, double timeout_s,
                 double& t0, double& t1, double& t2, double& t3, const CurveKeys& curve) {
  zmq::socket_t socket(detail::zmq_context(), zmq::socket_type::req);
  detail::configure_common(socket);
  detail::configure_curve_client(socket, curve);
  socket.connect(endpoint);
  const std::string request = R"({"cmd":"time"})";
  // Two round trips on one socket, the second measured: the first pays for the TCP (and CURVE)
  // handshake, which would otherwise inflate t1 - t0 alone and bias the offset by half of it.
  for (int round = 0; round < 2; ++round) {
    t0 = local_clock();
    socket.send(zmq::buffer(request), zmq::send_flags::none);
    zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
    if (detail::poll(&item, 1, std::chrono::milliseconds(long(timeout_s * 1000))) == 0) return false;
    zmq::message_t message;
    if (!socket.recv(message, zmq::recv_flags::dontwait)) return false;
    t3 = local_clock();
    try {
      const auto j = nlohmann::json::parse(message.to_string());
      t1 = j.at("t_receive_s").get<double>();
      t2 = j.at("t_send_s").get<double>();
    } catch (const std::exception&) {
      return false;
    }
  }
  return true;
}

}  // namespace rigsense::rig
