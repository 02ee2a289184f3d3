#include "rigsense/rig/subscriber.hpp"

#include "rigsense/core/errors.hpp"
#include "zmq_support.hpp"

namespace rigsense::rig {

struct Subscriber::Impl {
  zmq::socket_t socket{detail::zmq_context(), zmq::socket_type::sub};
};

Subscriber::Subscriber(const std::vector<std::string>& endpoints, const std::vector<std::string>& topics,
                       const CurveKeys& curve)
    : impl_(std::make_unique<Impl>()) {
  require(!endpoints.empty(), "endpoints", "needs at least one endpoint");
  detail::configure_common(impl_->socket);
  impl_->socket.set(zmq::sockopt::rcvhwm, 100000);
  detail::configure_curve_client(impl_->socket, curve);
  if (topics.empty()) impl_->socket.set(zmq::sockopt::subscribe, "");
  for (const auto& topic : topics) impl_->socket.set(zmq::sockopt::subscribe, topic);
  for (const auto& endpoint : endpoints) {
    try {
      impl_->socket.connect(endpoint);
    } catch (const zmq::error_t& e) {
      throw InvalidArgument("endpoints: cannot connect to '" + endpoint + "': " + e.what());
    }
  }
}

Subscriber::~Subscriber() = default;

std::optional<Message> Subscriber::receive(double timeout_s) {
  zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
  while (true) {
    if (detail::poll(&item, 1, std::chrono::milliseconds(long(timeout_s * 1000))) == 0) return std::nullopt;
    zmq::message_t topic, payload;
    if (!impl_->socket.recv(topic, zmq::recv_flags::dontwait)) return std::nullopt;
    if (!topic.more()) {
      ++malformed_;
      continue;
    }
    if (!impl_->socket.recv(payload, zmq::recv_flags::dontwait)) return std::nullopt;
    while (payload.more()) {  // tolerate extra parts from a newer publisher
      zmq::message_t extra;
      if (!impl_->socket.recv(extra, zmq::recv_flags::dontwait)) break;
      payload.swap(extra);
    }
    try {
      return message_from_json(payload.to_string());
    } catch (const InvalidArgument&) {
      ++malformed_;
    }
    timeout_s = 0;  // a malformed message is skipped; look only at what is already queued
  }
}

}  // namespace rigsense::rig
