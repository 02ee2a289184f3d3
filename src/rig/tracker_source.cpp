// Bodies from an external tracker (a Kinect SDK, OpenNI/NiTE, Azure Kinect Body Tracking, or
// rigsense.rig.BodySender) over ZeroMQ: the thesis's architecture of one tracking PC per Kinect.
// The source SUBscribes to the sender's PUB endpoint on topic /rigsense/bodies/<id>, parses each
// message (body_message.hpp), moves the sender's clock onto this host's wall clock, and delivers
// one skeleton frame per message.
//
// Clock: with a clock endpoint (the sender's REP answering {"cmd": "time"}, as a node's control
// socket does) the offset is measured by round trips (ClockOffsetEstimator, NTP's rule); without
// one, or before the first probe answers, from the messages' own stamps (OneWayClockOffset).
//
// The frame carries every tracked body (bodies_in_sensor: upper body, the tracker's ids) and a
// primary one (skeleton_in_sensor, what a recording keeps): the body delivered before while the
// tracker still has it, else the one with the most usable joints.
#include <algorithm>
#include <zmq.hpp>

#include "rigsense/rig/body_message.hpp"
#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/clock_offset.hpp"
#include "rigsense/rig/control.hpp"
#include "rigsense/rig/skeleton_conversion.hpp"
#include "rigsense/rig/sources.hpp"
#include "zmq_support.hpp"

namespace rigsense::rig {
namespace {

class TrackerSource final : public Source {
 public:
  explicit TrackerSource(SourceConfig config) : config_(std::move(config)) {}
  const std::string& id() const override { return config_.id; }
  std::string kind() const override { return "tracker"; }

  void open() override {
    close();
    socket_ = std::make_unique<zmq::socket_t>(detail::zmq_context(), zmq::socket_type::sub);
    detail::configure_common(*socket_);
    try {
      // A body message is a few kB; a peer that sends more than 1 MB is cut off by ZeroMQ (and
      // reconnected) before the bytes are ever held, so a stray or hostile sender cannot fill memory.
      socket_->set(zmq::sockopt::maxmsgsize, std::int64_t(1) << 20);
      socket_->set(zmq::sockopt::subscribe, body_topic(config_.id));
      socket_->connect(config_.uri);
    } catch (const zmq::error_t& e) {
      socket_.reset();
      throw SourceError(config_.id + ": cannot connect to the tracker at '" + config_.uri + "': " + e.what());
    }
    last_valid_s_ = monotonic_time_s();
    next_probe_s_ = 0;
    // Open means "the tracker is there": wait for its first message, so an absent sender shows as
    // a device not found (the worker retries with backoff), not as a running source with no data.
    while (pending_.frames.empty()) {
      ReadResult got = receive(0.1);
      for (auto& [kind, n] : got.faults) pending_.faults[kind] += n;
      if (!got.fault_note.empty()) pending_.fault_note = got.fault_note;
      for (auto& frame : got.frames) pending_.frames.push_back(std::move(frame));
      if (pending_.frames.empty() && monotonic_time_s() - last_valid_s_ > config_.lost_after_s) {
        close();
        throw SourceError(config_.id + ": no body message from the tracker at " + config_.uri + " for " +
                          seconds(config_.lost_after_s));
      }
    }
  }

  ReadResult read() override {
    if (!socket_) return ReadResult::failure(config_.id + ": not open");
    ReadResult out = std::move(pending_);
    pending_ = {};
    if (!out.frames.empty()) {
      out.status = ReadStatus::frames;
      return out;
    }
    out = receive(0.1);
    if (!out.frames.empty()) {
      out.status = ReadStatus::frames;
    } else if (monotonic_time_s() - last_valid_s_ > config_.lost_after_s) {
      out.status = ReadStatus::failed;
      out.message = "lost: no body message from the tracker for " + seconds(config_.lost_after_s);
    }
    return out;
  }

  void close() override {
    if (socket_) socket_->close();
    socket_.reset();
  }

 private:
  static std::string seconds(double s) {
    std::string text = std::to_string(s);
    text.erase(text.find_last_not_of('0') + 1);
    if (!text.empty() && text.back() == '.') text.pop_back();
    return text + " s";
  }

  /// Takes every message that arrives within `wait_s` (at least one poll).
  ReadResult receive(double wait_s) {
    ReadResult out;
    probe_clock_if_due();
    zmq::pollitem_t item{socket_->handle(), 0, ZMQ_POLLIN, 0};
    if (detail::poll(&item, 1, std::chrono::milliseconds(long(wait_s * 1000))) == 0) return out;
    for (int taken = 0; taken < 256; ++taken) {
      std::vector<zmq::message_t> parts;
      zmq::message_t part;
      if (!socket_->recv(part, zmq::recv_flags::dontwait)) break;
      const double received_s = wall_time_s();
      parts.push_back(std::move(part));
      while (parts.back().more()) {
        zmq::message_t next;
        if (!socket_->recv(next, zmq::recv_flags::dontwait)) break;
        parts.push_back(std::move(next));
      }
      take(parts, received_s, out);
    }
    return out;
  }

  void fault(ReadResult& out, const char* kind, const std::string& note) {
    ++out.faults[kind];
    out.fault_note = config_.id + ": " + note;
  }

  void take(const std::vector<zmq::message_t>& parts, double received_s, ReadResult& out) {
    if (parts.size() != 2) {
      fault(out, "malformed",
            "a message of " + std::to_string(parts.size()) + " parts (want [topic, payload])");
      return;
    }
    BodyMessage message;
    try {
      message = parse_body_message(parts[1].to_string_view());
    } catch (const InvalidArgument& e) {
      fault(out, "malformed", e.what());
      return;
    }
    if (message.sensor != config_.id) {
      fault(out, "malformed", "a message for sensor '" + message.sensor + "' on this source's topic");
      return;
    }
    if (message.time_s <= last_time_s_) {
      fault(out, "out_of_order",
            "a message stamped " + std::to_string(message.time_s) + " after one stamped " +
                std::to_string(last_time_s_) + " (dropped)");
      return;
    }
    if (message.sequence >= 0 && last_sequence_ >= 0 && message.sequence > last_sequence_ + 1) {
      out.faults["lost_messages"] += message.sequence - last_sequence_ - 1;
      out.fault_note = config_.id + ": sequence " + std::to_string(last_sequence_) + " -> " +
                       std::to_string(message.sequence) + " (messages lost on the way)";
    }
    // A sequence that restarts while time goes on is a restarted sender, not a fault.
    last_sequence_ = message.sequence;
    last_time_s_ = message.time_s;
    if (message.dropped > 0) {
      out.faults["partial"] += 1;
      out.fault_note = config_.id + ": " + std::to_string(message.dropped) +
                       " joint(s) or bodies left out, first " + message.note;
    }
    one_way_.add(message.time_s, received_s);
    last_valid_s_ = monotonic_time_s();

    Frame frame;
    frame.sensor_id = config_.id;
    frame.stream = world::StreamKind::skeleton;
    frame.sequence = sequence_++;
    // On our clock; never before the previous frame's, though the offset estimate moves (the first
    // probe replaces the one-way estimate, a lower-latency message refines it).
    const double local_s =
        probes_.valid() ? probes_.to_local(message.time_s) : one_way_.to_local(message.time_s);
    frame.capture_time_s = std::max(local_s, last_capture_s_ + 1e-6);
    last_capture_s_ = frame.capture_time_s;
    frame.device_time_s = std::isfinite(message.device_time_s) ? message.device_time_s : message.time_s;
    frame.host_time_s = received_s;
    for (const TrackedBody& b : message.bodies) {
      if (b.tracking == body::TrackingState::not_tracked) continue;
      world::Skeleton upper =
          to_world_skeleton(body::convert(b.skeleton_in_sensor, body::JointSet::upper_body));
      upper.id = b.id;
      if (upper.tracked) frame.bodies_in_sensor.push_back(upper);
    }
    frame.skeleton_in_sensor = primary_body(frame.bodies_in_sensor);
    out.frames.push_back(std::move(frame));
  }

  /// The body tracked before while the tracker still has it, else the one with the most joints.
  world::Skeleton primary_body(const std::vector<world::Skeleton>& bodies) {
    if (bodies.empty()) return {};  // nobody tracked: an untracked skeleton
    const auto same =
        std::find_if(bodies.begin(), bodies.end(), [&](const auto& b) { return b.id == primary_id_; });
    const auto joints = [](const world::Skeleton& s) {
      return std::count_if(s.joints.begin(), s.joints.end(), [](const auto& p) { return p.allFinite(); });
    };
    const auto chosen =
        same != bodies.end()
            ? same
            : std::max_element(bodies.begin(), bodies.end(),
                               [&](const auto& a, const auto& b) { return joints(a) < joints(b); });
    primary_id_ = chosen->id;
    return *chosen;
  }

  void probe_clock_if_due() {
    if (config_.clock_endpoint.empty()) return;
    const double now = monotonic_time_s();
    if (now < next_probe_s_) return;
    next_probe_s_ = now + config_.clock_probe_every_s;
    double t0 = 0, t1 = 0, t2 = 0, t3 = 0;
    if (probe_clock(config_.clock_endpoint, wall_time_s, 0.1, t0, t1, t2, t3)) probes_.add(t0, t1, t2, t3);
  }

  SourceConfig config_;
  std::unique_ptr<zmq::socket_t> socket_;
  ReadResult pending_;
  double last_valid_s_ = 0, next_probe_s_ = 0;
  double last_time_s_ = -std::numeric_limits<double>::infinity();
  double last_capture_s_ = -std::numeric_limits<double>::infinity();
  std::int64_t last_sequence_ = -1, sequence_ = 0;
  int primary_id_ = -1;
  ClockOffsetEstimator probes_;
  OneWayClockOffset one_way_;
};

}  // namespace

std::unique_ptr<Source> make_tracker_source(const SourceConfig& config) {
  return std::make_unique<TrackerSource>(config);
}

}  // namespace rigsense::rig
