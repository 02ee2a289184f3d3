#include "rigsense/rig/publisher.hpp"

#include <fstream>

#include "rigsense/core/errors.hpp"
#include "rigsense/rig/clock.hpp"
#include "zmq_support.hpp"

namespace rigsense::rig {

void PublisherOptions::check() const {
  check_bind(bind, "publish");
  require(send_high_water_mark > 0, "send_high_water_mark", "must be positive, got ", send_high_water_mark);
  require(flush_every > 0, "flush_every", "must be positive, got ", flush_every);
  require(flush_every_s > 0, "flush_every_s", "must be positive, got ", flush_every_s);
}

struct Publisher::Impl {
  zmq::socket_t socket{detail::zmq_context(), zmq::socket_type::pub};
  std::ofstream log;
  int unflushed = 0;
  double first_unflushed_s = 0;  ///< monotonic time of the oldest unflushed line
  bool closed = false;
};

Publisher::Publisher(PublisherOptions options)
    : impl_(std::make_unique<Impl>()), options_(std::move(options)) {
  options_.check();
  detail::configure_common(impl_->socket);
  impl_->socket.set(zmq::sockopt::sndhwm, options_.send_high_water_mark);
  detail::configure_curve_server(impl_->socket, options_.bind.curve, "publish");
  try {
    endpoint_ = detail::bind(impl_->socket, options_.bind.endpoint);
  } catch (const zmq::error_t& e) {
    throw InvalidArgument("publish: cannot bind '" + options_.bind.endpoint + "': " + e.what());
  }
  if (!options_.jsonl_log.empty()) {
    impl_->log.open(options_.jsonl_log, std::ios::out | std::ios::app);
    if (!impl_->log) throw FileError(options_.jsonl_log + ": cannot write the JSONL log");
  }
}

Publisher::~Publisher() { close(); }

void Publisher::publish(Message message) {
  if (impl_->closed) return;
  message.sequence = per_topic_[message.topic]++;
  message.published_s = wall_time_s();
  const std::string payload = to_json(message);
  if (impl_->log.is_open()) {
    impl_->log << payload << '\n';
    if (impl_->unflushed++ == 0) impl_->first_unflushed_s = monotonic_time_s();
    if (impl_->unflushed >= options_.flush_every) flush();
    flush_if_due();
  }
  // dontwait: a PUB socket drops rather than blocks at the high-water mark; EAGAIN is not an error.
  impl_->socket.send(zmq::buffer(message.topic), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  impl_->socket.send(zmq::buffer(payload), zmq::send_flags::dontwait);
  ++published_;
}

void Publisher::publish_preview(const std::string& topic, const std::string& header,
                                const std::vector<unsigned char>* image) {
  if (impl_->closed) return;
  const auto more = image ? zmq::send_flags::sndmore : zmq::send_flags::none;
  impl_->socket.send(zmq::buffer(topic), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  impl_->socket.send(zmq::buffer(header), more | zmq::send_flags::dontwait);
  if (image) impl_->socket.send(zmq::buffer(*image), zmq::send_flags::dontwait);
}

void Publisher::flush() {
  if (impl_->log.is_open()) impl_->log.flush();
  impl_->unflushed = 0;
}

void Publisher::flush_if_due() {
  if (impl_->unflushed > 0 && monotonic_time_s() - impl_->first_unflushed_s >= options_.flush_every_s)
    flush();
}

void Publisher::close() {
  if (!impl_ || impl_->closed) return;
  flush();
  if (impl_->log.is_open()) impl_->log.close();
  impl_->socket.close();
  impl_->closed = true;
}

}  // namespace rigsense::rig
