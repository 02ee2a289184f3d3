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
  detail::configure_curve_server(impl_->socket, bind.curve);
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

void ControlServer::run() {
  zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
  while (!stop_) {
    if (detail::poll(&item, 1, std::chrono::milliseconds(50)) == 0) continue;
    zmq::message_t request;
    if (!impl_->socket.recv(request, zmq::recv_flags::dontwait)) continue;
    const double t_receive = clock_();
    std::string reply;
    const std::string text = request.to_string();
    try {
      const auto j = nlohmann::json::parse(text);
      if (j.is_object() && j.value("cmd", std::string()) == "time") {
        // Answered here, not by the handler, so the probe's t1..t2 stays as short as possible.
        reply = nlohmann::json{{"ok", true}, {"t_receive_s", t_receive}, {"t_send_s", clock_()}}.dump();
      } else {
        reply = handle_(text);
      }
    } catch (const std::exception& e) {
      reply = nlohmann::json{{"ok", false}, {"error", std::string("bad request: ") + e.what()}}.dump();
    }
    impl_->socket.send(zmq::buffer(reply), zmq::send_flags::none);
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
