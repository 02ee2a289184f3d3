// The runner's per-frame-set cost, against floors in the same binary:
//  - publishing the 26 messages of one set (25 primitives + camID: JSON encode + PUB send) vs the
//    ZeroMQ floor (26 pre-encoded two-part sends on the same kind of socket);
//  - one whole set through the stream matcher, the skeleton module (body kernels) and the
//    publisher vs publishing alone (so the module and matching overhead shows as a ratio).
// Run: build-rig/bench/bench_rig_pipeline --benchmark_min_time=0.05 --benchmark_repetitions=5
#include <zmq.hpp>

#include "ratios.hpp"
#include "rigsense/rig/module.hpp"
#include "rigsense/rig/primitive_topics.hpp"
#include "rigsense/rig/publisher.hpp"
#include "rigsense/rig/stream_matcher.hpp"
#include "rigsense/rig/synthetic_person.hpp"

using namespace rigsense::rig;

namespace {

Message primitive(int number) {
  Message m;
  m.topic = primitive_topic(number);
  m.function = std::string(kPrimitiveTopics[std::size_t(number - 1)].function);
  m.timestamp_s = 1.0;
  m.vector.assign(number == 4 ? 30 : 4, 0.5);
  m.state = 1;
  m.source = "runner";
  return m;
}

PublisherOptions loopback() {
  PublisherOptions o;
  o.bind.endpoint = "tcp://127.0.0.1:*";
  return o;
}

void BM_PublishSet_ours(benchmark::State& state) {
  Publisher publisher(loopback());
  for (auto _ : state) {
    for (int f = 1; f <= 25; ++f) publisher.publish(primitive(f));
    publisher.publish(primitive(1));
  }
}
BENCHMARK(BM_PublishSet_ours);

void BM_PublishSet_zmq_floor(benchmark::State& state) {
  zmq::context_t context(1);
  zmq::socket_t socket(context, zmq::socket_type::pub);
  socket.set(zmq::sockopt::linger, 0);
  socket.bind("tcp://127.0.0.1:*");
  std::vector<std::pair<std::string, std::string>> encoded;
  for (int f = 1; f <= 25; ++f) encoded.emplace_back(primitive_topic(f), to_json(primitive(f)));
  encoded.push_back(encoded.front());
  for (auto _ : state) {
    for (const auto& [topic, payload] : encoded) {
      socket.send(zmq::buffer(topic), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
      socket.send(zmq::buffer(payload), zmq::send_flags::dontwait);
    }
  }
}
BENCHMARK(BM_PublishSet_zmq_floor);

void BM_FrameSet_ours(benchmark::State& state) {
  rigsense::geometry::Rig rig;
  for (const char* id : {"kinect0", "kinect1"}) {
    rigsense::geometry::SensorCalibration s;
    s.id = id;
    s.kind = "kinect_v1";
    rig.sensors.push_back(s);
  }
  rigsense::world::WorldState world;
  EntrySources sources;
  std::map<std::string, double> thresholds;
  ModuleContext context{rig, world, sources, thresholds, Eigen::Vector3d::UnitY()};
  const PublishedPrimitiveArguments arguments;
  auto skeleton = make_module("skeleton");
  Publisher publisher(loopback());
  StreamMatcher matcher;
  matcher.add_stream("kinect0/skeleton", true);
  matcher.add_stream("kinect1/skeleton", false);
  double t = 0;
  for (auto _ : state) {
    for (const char* id : {"kinect0", "kinect1"}) {
      Frame f;
      f.sensor_id = id;
      f.stream = rigsense::world::StreamKind::skeleton;
      f.capture_time_s = t;
      f.skeleton_in_sensor = synthetic_person_in_world(t);
      matcher.push(std::move(f), 0);
    }
    for (const FrameSet& set : matcher.pop_ready(0)) {
      skeleton->process(set, false, context);
      const auto evaluated = evaluate_primitives(*world.snapshot(), arguments);
      std::size_t k = 0;
      for (const auto& p : kPrimitiveTopics) {
        Message m;
        m.topic = std::string(p.topic);
        m.function = std::string(p.function);
        m.timestamp_s = set.timestamp_s;
        m.vector = evaluated[k].vector, m.state = evaluated[k].success;
        ++k;
        publisher.publish(std::move(m));
      }
      publisher.publish(primitive(1));
    }
    t += 1.0 / 30;
  }
}
BENCHMARK(BM_FrameSet_ours);

}  // namespace

int main(int argc, char** argv) {
  return rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_PublishSet_ours", "BM_PublishSet_zmq_floor", 0,
        "JSON encoding over raw sends (info: 26 messages cost ~70 us CPU, 0.2 % of a 33 ms frame)"},
       {"BM_FrameSet_ours", "BM_PublishSet_ours", 2.0,
        "matching + two-Kinect skeleton fusion + primitives over publishing"}});
}
