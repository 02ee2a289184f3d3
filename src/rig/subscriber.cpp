#include "rigsense/rig/subscriber.hpp"

#include "rigsense/core/errors.hpp"
#include "zmq_support.hpp"

namespace rigsense::rig {

struct Subscriber::Impl {
  zmq::socket_t socket{detail::zmq_context(), zmq::socket_type::sub};
};

Subscriber::Subscriber(const std::vector<std::string>& endpoints, const std::vector<std::string>& topics,
                       const CurveKeys& curve, int queue_messages)
    : impl_(std::make_unique<Impl>()) {
  require(!endpoints.empty(), "endpoints", "needs at least one endpoint");
  detail::configure_common(impl_->socket);
  require(queue_messages > 0, "queue_messages", "must be positive, got ", queue_messages);
  impl_->socket.set(zmq::sockopt::rcvhwm, queue_messages);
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
  // A flood of bad messages must not keep the caller (the fuser's loop, which also fuses on a
  // clock) in here: after kMaxSkipped of them the call returns empty-handed.
  constexpr int kMaxSkipped = 1000;
  for (int skipped = 0; skipped < kMaxSkipped; ++skipped) {
    if (detail::poll(&item, 1, std::chrono::milliseconds(long(timeout_s * 1000))) == 0) return std::nullopt;
    timeout_s = 0;  // after a skipped message, look only at what is already queued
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
    if (payload.size() > kMaxMessageBytes) {  // no node message is this large: not parsed
      ++malformed_;
      continue;
    }
    try {
      return message_from_json(payload.to_string());
    } catch (const InvalidArgument&) {
      ++malformed_;
    }
  }
  return std::nullopt;
}

}  // namespace rigsense::rig
