// The external-tracker source over real ZeroMQ sockets on loopback: a PUB in the test plays the
// tracker. The joint mapping is checked against the SDKs' own names, written out here (not taken
// from joint_sets.hpp), so a wrong row in the library's tables fails.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <zmq.hpp>

#include "rigsense/rig/body_message.hpp"
#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/runner.hpp"
#include "rigsense/rig/source_worker.hpp"
#include "rigsense/rig/sources.hpp"
#include "scratch_dir.hpp"

using namespace rigsense;
using namespace rigsense::rig;
using nlohmann::json;

namespace {

/// The upper-body joint (report 001 order) each SDK joint name stands for; the rest are not upper body.
const std::vector<std::pair<std::string, int>>& upper_joints_by_sdk_name(const std::string& set) {
  static const std::vector<std::pair<std::string, int>> v1 = {
      {"ShoulderCenter", 0}, {"Head", 1},          {"ShoulderLeft", 2}, {"ElbowLeft", 3},  {"WristLeft", 4},
      {"HandLeft", 5},       {"ShoulderRight", 6}, {"ElbowRight", 7},   {"WristRight", 8}, {"HandRight", 9}};
  static const std::vector<std::pair<std::string, int>> v2 = {
      {"SpineShoulder", 0}, {"Head", 1},          {"ShoulderLeft", 2}, {"ElbowLeft", 3},  {"WristLeft", 4},
      {"HandLeft", 5},      {"ShoulderRight", 6}, {"ElbowRight", 7},   {"WristRight", 8}, {"HandRight", 9}};
  // Azure Kinect Body Tracking has no shoulder-centre joint: NECK stands in for it.
  static const std::vector<std::pair<std::string, int>> azure = {
      {"NECK", 0},      {"HEAD", 1},           {"SHOULDER_LEFT", 2}, {"ELBOW_LEFT", 3},  {"WRIST_LEFT", 4},
      {"HAND_LEFT", 5}, {"SHOULDER_RIGHT", 6}, {"ELBOW_RIGHT", 7},   {"WRIST_RIGHT", 8}, {"HAND_RIGHT", 9}};
  static const std::vector<std::pair<std::string, int>> upper = {
      {"ShoulderCenter", 0}, {"Head", 1},          {"ShoulderLeft", 2}, {"ElbowLeft", 3},  {"WristLeft", 4},
      {"HandLeft", 5},       {"ShoulderRight", 6}, {"ElbowRight", 7},   {"WristRight", 8}, {"HandRight", 9}};
  if (set == "kinect_v1") return v1;
  if (set == "kinect_v2") return v2;
  if (set == "azure_kinect") return azure;
  return upper;
}

/// Every joint name of a set, as the SDKs spell them (the other joints the sender also sends).
std::vector<std::string> other_joints(const std::string& set) {
  if (set == "kinect_v1")
    return {"HipCenter", "Spine",    "HipLeft",   "KneeLeft",   "AnkleLeft",
            "FootLeft",  "HipRight", "KneeRight", "AnkleRight", "FootRight"};
  if (set == "kinect_v2")
    return {"SpineBase", "SpineMid",    "Neck",      "HipLeft",      "KneeLeft",
            "AnkleLeft", "FootLeft",    "HipRight",  "KneeRight",    "AnkleRight",
            "FootRight", "HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight"};
  if (set == "azure_kinect")
    return {"PELVIS",         "SPINE_NAVEL",   "SPINE_CHEST", "CLAVICLE_LEFT", "HANDTIP_LEFT", "THUMB_LEFT",
            "CLAVICLE_RIGHT", "HANDTIP_RIGHT", "THUMB_RIGHT", "HIP_LEFT",      "KNEE_LEFT",    "ANKLE_LEFT",
            "FOOT_LEFT",      "HIP_RIGHT",     "KNEE_RIGHT",  "ANKLE_RIGHT",   "FOOT_RIGHT",   "NOSE",
            "EYE_LEFT",       "EAR_LEFT",      "EYE_RIGHT",   "EAR_RIGHT"};
  return {};
}

Eigen::Vector3d position_of(int upper_joint, double t) {
  return {0.1 * upper_joint - 0.4, 0.05 * upper_joint + 0.2 * std::sin(t), 2.0 + 0.01 * upper_joint};
}

/// A whole body of `set` at time t: upper-body joints where position_of says, the rest at (9, 9, 9).
json body_json(const std::string& set, double t, int id = 7) {
  json joints = json::object();
  for (const auto& [name, j] : upper_joints_by_sdk_name(set)) {
    const auto p = position_of(j, t);
    joints[name] = {p.x(), p.y(), p.z(), 1.0};
  }
  for (const auto& name : other_joints(set)) joints[name] = {9.0, 9.0, 9.0};
  return {{"id", id}, {"tracking", "tracked"}, {"joints", joints}};
}

struct Tracker {
  zmq::context_t context{1};
  zmq::socket_t pub{context, zmq::socket_type::pub};
  std::string endpoint;
  Tracker() {
    pub.set(zmq::sockopt::linger, 0);
    pub.bind("tcp://127.0.0.1:*");
    endpoint = pub.get(zmq::sockopt::last_endpoint);
  }
  void send(const std::string& payload, const std::string& topic = body_topic("kinect0")) {
    pub.send(zmq::buffer(topic), zmq::send_flags::sndmore);
    pub.send(zmq::buffer(payload), zmq::send_flags::none);
  }
  void send(const json& payload) { send(payload.dump()); }
};

json message(const std::string& set, double time_s, std::int64_t sequence, json bodies) {
  return {{"sensor", "kinect0"},
          {"time_s", time_s},
          {"sequence", sequence},
          {"joint_set", set},
          {"bodies", bodies}};
}

SourceConfig tracker_config(const std::string& endpoint) {
  SourceConfig c;
  c.id = "kinect0";
  c.kind = "tracker";
  c.uri = endpoint;
  c.lost_after_s = 2.0;
  return c;
}

/// Opens the source while the tracker sends a message every 20 ms (the slow-joiner: a SUB only
/// hears what is sent after it has connected), and returns the frames read until `until` is true.
std::vector<Frame> read_until(Source& source, const std::function<bool(const std::vector<Frame>&)>& until,
                              double timeout_s = 5) {
  std::vector<Frame> frames;
  const double deadline = monotonic_time_s() + timeout_s;
  while (!until(frames) && monotonic_time_s() < deadline) {
    ReadResult r = source.read();
    for (auto& f : r.frames) frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace

TEST(TrackerSource, EveryJointSetMapsOntoTheUpperBodyInTheSensorFrame) {
  for (const std::string set : {"kinect_v1", "kinect_v2", "azure_kinect", "upper_body"}) {
    SCOPED_TRACE(set);
    Tracker tracker;
    auto source = make_source(tracker_config(tracker.endpoint));
    std::atomic<bool> done{false};
    std::thread sender([&] {
      for (int k = 0; !done && k < 400; ++k) {
        tracker.send(message(set, wall_time_s(), k, json::array({body_json(set, 0.1 * k)})));
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
    source->open();
    const auto frames = read_until(*source, [](const auto& f) { return f.size() >= 3; });
    done = true;
    sender.join();
    ASSERT_GE(frames.size(), 3u);
    const Frame& f = frames.back();
    EXPECT_EQ(f.sensor_id, "kinect0");
    EXPECT_EQ(f.stream, world::StreamKind::skeleton);
    ASSERT_TRUE(f.skeleton_in_sensor.tracked);
    // device_time_s carries the sender's stamp when no device time is given; t = 0.1 k
    for (int j = 0; j < world::kJointCount; ++j) {
      SCOPED_TRACE(j);
      const Eigen::Vector3d got = f.skeleton_in_sensor.joints[std::size_t(j)];
      // the frame's body is one of the sent ones: find k from the head's y
      bool matched = false;
      for (int k = 0; k < 400 && !matched; ++k) matched = (got - position_of(j, 0.1 * k)).norm() < 1e-9;
      EXPECT_TRUE(matched) << got.transpose();
    }
    source->close();
  }
}

TEST(TrackerSource, ClockIsMovedOntoTheRunnersByProbesAndFromTheMessagesAlone) {
  // The tracker's clock runs 100 s ahead. With a clock endpoint (a REP answering {"cmd": "time"})
  // the offset comes from round trips; without one from the messages' stamps. Either way the
  // frames' capture times are on this host's clock, within a few ms on loopback.
  const double ahead_s = 100;
  for (const bool with_probes : {true, false}) {
    SCOPED_TRACE(with_probes ? "clock endpoint" : "one-way");
    Tracker tracker;
    zmq::socket_t rep(tracker.context, zmq::socket_type::rep);
    rep.set(zmq::sockopt::linger, 0);
    rep.bind("tcp://127.0.0.1:*");
    SourceConfig config = tracker_config(tracker.endpoint);
    if (with_probes) config.clock_endpoint = rep.get(zmq::sockopt::last_endpoint);
    config.clock_probe_every_s = 0.05;
    auto source = make_source(config);
    std::atomic<bool> done{false};
    int probes = 0;
    std::thread sender([&] {
      zmq::pollitem_t item{rep.handle(), 0, ZMQ_POLLIN, 0};
      for (int k = 0; !done && k < 1000; ++k) {
        tracker.send(
            message("upper_body", wall_time_s() + ahead_s, k, json::array({body_json("upper_body", 0)})));
        if (zmq::poll(&item, 1, std::chrono::milliseconds(5)) > 0) {
          zmq::message_t request;
          (void)rep.recv(request);
          const double t1 = wall_time_s() + ahead_s;
          const json reply{{"ok", true}, {"t_receive_s", t1}, {"t_send_s", wall_time_s() + ahead_s}};
          rep.send(zmq::buffer(reply.dump()), zmq::send_flags::none);
          ++probes;
        }
      }
    });
    source->open();
    const auto frames = read_until(*source, [](const auto& f) { return f.size() >= 30; });
    done = true;
    sender.join();
    ASSERT_GE(frames.size(), 30u);
    if (with_probes) {
      EXPECT_GT(probes, 0);
    }
    const Frame& f = frames.back();
    // capture time on our clock: at most the delivery latency before the frame reached the source
    EXPECT_LT(std::abs(f.capture_time_s - f.host_time_s), 0.02) << f.capture_time_s - f.host_time_s;
    EXPECT_NEAR(f.device_time_s, f.host_time_s + ahead_s, 0.05);  // the sender's own stamp, passed through
    source->close();
  }
}

TEST(TrackerSource, BadInputIsCountedAndReportedNeverACrash) {
  Tracker tracker;
  auto source = make_source(tracker_config(tracker.endpoint));
  std::atomic<bool> done{false};
  std::atomic<bool> warm{false};
  std::thread sender([&] {
    // until the source has connected (its first frame), valid messages only
    std::int64_t k = 0;
    while (!warm && k < 500) {
      tracker.send(message("kinect_v1", wall_time_s(), k++, json::array({body_json("kinect_v1", 0)})));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const double t = wall_time_s();
    tracker.send(std::string("{not json"));    // malformed: not JSON
    tracker.send(std::string("\xa8\xff", 2));  // malformed: bytes
    tracker.send(json::array({1, 2}));         // malformed: not an object
    tracker.send(
        json{{"sensor", "kinect0"}, {"joint_set", "kinect_v1"}, {"bodies", json::array()}});  // no time
    // malformed messages take no sequence number: only the gap below counts as lost
    tracker.send(message("kinect_v9", t, k, json::array()));  // malformed: joint set
    tracker.send(json{{"sensor", "kinect0"}, {"time_s", "soon"}, {"joint_set", "kinect_v1"}, {"bodies", 1}});
    json other = message("kinect_v1", t, k, json::array());
    other["sensor"] = "kinect1";
    tracker.send(other);  // malformed: other sensor
    tracker.pub.send(zmq::buffer(body_topic("kinect0")), zmq::send_flags::sndmore);
    tracker.pub.send(zmq::buffer(std::string("{}")), zmq::send_flags::sndmore);
    tracker.pub.send(zmq::buffer(std::string("{}")), zmq::send_flags::none);  // malformed: three parts
    // partial: one unknown joint, one NaN-free but short joint, one confidence out of range
    json partial = message("kinect_v1", t + 0.001, k++, json::array({body_json("kinect_v1", 0)}));
    partial["bodies"][0]["joints"]["Tail"] = {0, 0, 0};
    partial["bodies"][0]["joints"]["HandLeft"] = {0.1, 0.2};
    partial["bodies"][0]["joints"]["HandRight"] = {0.1, 0.2, 0.3, 2.0};
    partial["bodies"].push_back("not a body");
    tracker.send(partial);
    tracker.send(message("kinect_v1", t - 5, k, json::array({body_json("kinect_v1", 0)})));  // out of order
    k += 3;  // three messages lost on the way
    tracker.send(message("kinect_v1", t + 0.002, k++, json::array({body_json("kinect_v1", 0)})));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the next stamps are later than t + 0.002
    while (!done) {
      tracker.send(message("kinect_v1", wall_time_s(), k++, json::array({body_json("kinect_v1", 0)})));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  source->open();
  warm = true;
  std::map<std::string, std::int64_t> faults;
  std::vector<Frame> frames;
  std::string last_note;
  const double deadline = monotonic_time_s() + 5;
  while (monotonic_time_s() < deadline && (faults["malformed"] < 8 || faults["partial"] < 1 ||
                                           faults["out_of_order"] < 1 || frames.size() < 20)) {
    ReadResult r = source->read();
    ASSERT_NE(r.status, ReadStatus::failed) << r.message;
    for (const auto& [kind, n] : r.faults) faults[kind] += n;
    if (!r.fault_note.empty()) last_note = r.fault_note;
    for (auto& f : r.frames) frames.push_back(std::move(f));
  }
  done = true;
  sender.join();
  EXPECT_EQ(faults["malformed"], 8);
  EXPECT_EQ(faults["partial"], 1);
  EXPECT_EQ(faults["out_of_order"], 1);
  EXPECT_EQ(faults["lost_messages"], 3);
  EXPECT_GE(frames.size(), 20u);
  // the partial message's body still arrived, without the two hands it could not read
  bool partial_seen = false;
  for (const auto& f : frames) {
    const auto& hand_left = f.skeleton_in_sensor.joints[std::size_t(world::Joint::left_hand)];
    const auto& head = f.skeleton_in_sensor.joints[std::size_t(world::Joint::head)];
    if (f.skeleton_in_sensor.tracked && !hand_left.allFinite() && head.allFinite()) partial_seen = true;
  }
  EXPECT_TRUE(partial_seen);
  source->close();
}

TEST(TrackerSource, AHugeMessageIsCutOffAndTheBodiesGoOn) {
  Tracker tracker;
  auto source = make_source(tracker_config(tracker.endpoint));
  std::atomic<bool> done{false};
  std::atomic<bool> sent_huge{false};
  std::thread sender([&] {
    for (std::int64_t k = 0; !done && k < 2000; ++k) {
      if (k == 30) {
        tracker.send(std::string(8 << 20, 'x'));  // 8 MB: over the source's 1 MB limit
        sent_huge = true;
      }
      tracker.send(message("upper_body", wall_time_s(), k, json::array({body_json("upper_body", 0)})));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  source->open();
  (void)read_until(*source, [&](const auto&) { return sent_huge.load(); });
  // ZeroMQ drops the connection at the limit without holding the bytes: the source hears nothing
  // more on it, says so as a lost tracker, and the worker's reopen (done here by hand) goes on.
  std::size_t frames = 0;
  const double deadline = monotonic_time_s() + 10;
  while (frames < 20 && monotonic_time_s() < deadline) {
    const ReadResult r = source->read();
    frames += r.frames.size();
    if (r.status == ReadStatus::failed) {
      EXPECT_NE(r.message.find("lost"), std::string::npos) << r.message;
      source->close();
      source->open();
    }
  }
  done = true;
  sender.join();
  EXPECT_GE(frames, 20u);
  source->close();
}

TEST(TrackerSource, ParseErrorsNameTheField) {
  const auto error_of = [](const std::string& payload) {
    try {
      parse_body_message(payload);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of(R"({"time_s": 1, "joint_set": "kinect_v1", "bodies": []})").find("sensor"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"sensor": "k", "joint_set": "kinect_v1", "bodies": []})").find("time_s: missing"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"sensor": "k", "time_s": 1, "joint_set": "x", "bodies": []})").find("joint_set"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"sensor": "k", "time_s": 1, "joint_set": "kinect_v1"})").find("bodies"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"sensor": "k", "time_s": 1e999, "joint_set": "kinect_v1", "bodies": []})").find("payload"),
      std::string::npos);
  // a round trip through the writer keeps every usable joint
  BodyMessage m;
  m.sensor = "kinect0";
  m.time_s = 12.5;
  m.sequence = 3;
  m.joint_set = body::JointSet::kinect_v2;
  TrackedBody b;
  b.id = 4;
  b.skeleton_in_sensor = body::Skeleton(body::JointSet::kinect_v2, 12.5, 4);
  b.skeleton_in_sensor.set(3, {0.1, 0.2, 1.5}, body::TrackingState::tracked, 0.9);
  b.skeleton_in_sensor.set(5, {0.3, 0.1, 1.4}, body::TrackingState::inferred, 0.3);
  m.bodies.push_back(b);
  const BodyMessage back = parse_body_message(body_message_json(m));
  ASSERT_EQ(back.bodies.size(), 1u);
  EXPECT_EQ(back.bodies[0].id, 4);
  EXPECT_EQ(back.sequence, 3);
  EXPECT_EQ(back.bodies[0].skeleton_in_sensor.usable_count(), 2);
  EXPECT_EQ(back.bodies[0].skeleton_in_sensor.states[5], body::TrackingState::inferred);
  EXPECT_NEAR(back.bodies[0].skeleton_in_sensor.position(3).z(), 1.5, 1e-12);
}

TEST(TrackerSource, TheBodyTrackedBeforeStaysTheOneDelivered) {
  Tracker tracker;
  auto source = make_source(tracker_config(tracker.endpoint));
  std::atomic<bool> done{false};
  std::atomic<int> phase{0};
  std::thread sender([&] {
    for (std::int64_t k = 0; !done && k < 2000; ++k) {
      json a = body_json("upper_body", 0, 1), b = body_json("upper_body", 1.0, 2);
      if (phase == 0) a["joints"].erase("HandLeft");  // body 2 has more joints: it is chosen first
      json bodies = phase == 0 ? json::array({a, b}) : json::array({body_json("upper_body", 0, 1), b});
      tracker.send(message("upper_body", wall_time_s(), k, bodies));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  source->open();
  auto frames = read_until(*source, [](const auto& f) { return f.size() >= 5; });
  ASSERT_GE(frames.size(), 5u);
  const Eigen::Vector3d body2_head = position_of(1, 1.0);
  EXPECT_LT((frames.back().skeleton_in_sensor.joints[1] - body2_head).norm(), 1e-9);
  phase = 1;  // now both bodies are whole: the one tracked before (2) stays
  frames = read_until(*source, [](const auto& f) { return f.size() >= 10; });
  done = true;
  sender.join();
  ASSERT_GE(frames.size(), 10u);
  EXPECT_LT((frames.back().skeleton_in_sensor.joints[1] - body2_head).norm(), 1e-9);
  source->close();
}

TEST(TrackerSource, ASenderThatStopsIsReportedLostAndTakenBackWhenItResumes) {
  Tracker tracker;
  SourceConfig config = tracker_config(tracker.endpoint);
  config.lost_after_s = 0.3;
  config.worker.reconnect_initial_s = 0.05;
  config.worker.reconnect_max_s = 0.2;
  SourceWorker worker(make_source(config), config.worker);
  std::atomic<int> phase{0};  // 0 sending, 1 silent, 2 sending again
  std::atomic<bool> done{false};
  std::thread sender([&] {
    for (std::int64_t k = 0; !done; ++k) {
      if (phase != 1)
        tracker.send(message("upper_body", wall_time_s(), k, json::array({body_json("upper_body", 0)})));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  worker.start();
  const auto wait_for = [&](const std::function<bool(const SourceStats&)>& condition) {
    const double deadline = monotonic_time_s() + 10;
    while (monotonic_time_s() < deadline) {
      if (condition(worker.stats())) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  const auto frames = [](const SourceStats& s) {
    const auto it = s.streams.find("kinect0/skeleton");
    return it == s.streams.end() ? std::int64_t(0) : it->second.frames;
  };
  EXPECT_TRUE(
      wait_for([&](const SourceStats& s) { return s.state == SourceState::running && frames(s) > 5; }));
  phase = 1;
  EXPECT_TRUE(wait_for([](const SourceStats& s) {
    return s.state != SourceState::running && s.last_error.find("no body message") != std::string::npos;
  })) << worker.stats().last_error;
  const std::int64_t before = frames(worker.stats());
  phase = 2;
  EXPECT_TRUE(wait_for([&](const SourceStats& s) {
    return s.state == SourceState::running && frames(s) > before + 5;
  })) << source_state_name(worker.stats().state)
      << ": " << worker.stats().last_error;
  EXPECT_GE(worker.stats().reconnects, 1);
  done = true;
  sender.join();
  worker.stop();
}

namespace {
std::vector<json> read_jsonl(const std::string& path) {
  std::vector<json> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) out.push_back(json::parse(line));
  return out;
}

/// An upper body (the 10-joint set) at (x, z), with tracker body id `id`.
json upper_body_at(double x, double z, int id) {
  json joints = json::object();
  for (const auto& [name, j] : upper_joints_by_sdk_name("upper_body")) {
    const Eigen::Vector3d p(x + 0.05 * (j % 3), 0.1 * j - 0.3, z);
    joints[name] = {p.x(), p.y(), p.z()};
  }
  return json{{"id", id}, {"joints", joints}};
}

/// The skeleton module for 2.5 s on a tracker sending `bodies_at(k)` every 20 ms, the child's seat
/// around x = 0, z = 2: primitives.jsonl's messages (and the output folder in `out`).
std::vector<json> run_people(const std::string& name, const std::function<json(std::int64_t)>& bodies_at,
                             std::filesystem::path& out) {
  Tracker tracker;
  out = rigsense::testing::process_scratch_dir("rigsense_tracker_test") / name;
  std::filesystem::remove_all(out);
  RunnerConfig c;
  c.publish.bind.endpoint = "tcp://127.0.0.1:*";
  c.control.endpoint = "tcp://127.0.0.1:*";
  c.output_dir = out.string();
  c.modules = {"skeleton"};
  c.duration_s = 2.5;
  c.sources.push_back(tracker_config(tracker.endpoint));
  c.options<SkeletonModuleOptions>().people.child_seat_in_world =
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.4, -1, 1.5), Eigen::Vector3d(0.4, 1, 2.5));
  std::atomic<bool> done{false};
  std::thread sender([&] {
    for (std::int64_t k = 0; !done; ++k) {
      tracker.send(message("upper_body", wall_time_s(), k, bodies_at(k)));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  Runner runner(c);
  std::atomic<bool> stop{false};
  runner.run(stop);
  const RunnerSummary summary = runner.finish();
  done = true;
  sender.join();
  EXPECT_GT(summary.frame_sets, 40);
  return read_jsonl((out / "primitives.jsonl").string());
}
}  // namespace

TEST(TrackerSource, TwoPeopleInTheRunnerTheChildInItsSeatIsF4AndF7ListsBoth) {
  // A therapist beside the child (report 000): the tracker sends both bodies, in an order and with
  // ids that change halfway (the tracker lost and re-found them). F4 must stay the child's
  // (the person in the seat region), F7 must list two people with the child's head first.
  std::filesystem::path out;
  const auto messages = run_people(
      "two_people",
      [](std::int64_t k) {
        const bool second_half = k >= 60;
        json child = upper_body_at(0.0, 2.0, second_half ? 11 : 1),
             therapist = upper_body_at(0.8, 2.2, second_half ? 10 : 2);
        return second_half ? json::array({therapist, child}) : json::array({child, therapist});
      },
      out);
  int poses = 0, faces = 0, people = 0;
  for (const auto& m : messages) {
    if (m["state"] != 1) continue;
    const auto v = m["vector"].get<std::vector<double>>();
    if (m["function"] == "getBodyPose") {
      ++poses;
      EXPECT_NEAR(v[3 * 1 + 0], 0.05, 1e-9);  // the child's head: x = 0 + 0.05 (joint 1)
      EXPECT_NEAR(v[3 * 1 + 2], 2.0, 1e-9);
    }
    if (m["topic"] == "/rigsense/people:o") {
      ++people;
      ASSERT_EQ(v.size(), 1u + 2 * 9);  // per person: id, is_child, head, shoulder centre, unseen_s
      EXPECT_EQ(v[0], 2);
      EXPECT_EQ(v[2] + v[11], 1);  // one child
      EXPECT_EQ(v[9] + v[18], 0);  // both seen
      const double child_head_x = v[2] == 1 ? v[3] : v[12];
      EXPECT_NEAR(child_head_x, 0.05, 1e-9);
    }
    if (m["function"] == "getFaces") {
      ++faces;
      ASSERT_EQ(v.size(), 7u);
      EXPECT_EQ(v[0], 2);
      EXPECT_NEAR(v[1], 0.05, 1e-9);  // the child's head first
      EXPECT_NEAR(v[4], 0.85, 1e-9);
    }
  }
  EXPECT_GT(poses, 40);
  EXPECT_EQ(faces, poses);
  EXPECT_EQ(people, poses);
}

TEST(TrackerSource, AHiddenChildStaysInThePeopleListWhereLastSeenAndComesBackUnderItsId) {
  // The therapist leans across in front of the Kinect: for 0.5 s (sets 40-64) the tracker sees
  // only her. The child stays in /rigsense/people:o, marked the child, at its last place, with
  // unseen_s growing; its skeleton primitives are invalid meanwhile; people.csv has no row for it
  // then; it comes back under the same id.
  const auto hidden = [](std::int64_t k) { return k >= 40 && k < 65; };
  std::filesystem::path out;
  const auto messages = run_people(
      "hidden_child",
      [&](std::int64_t k) {
        json therapist = upper_body_at(0.8, 2.2, 2);
        return hidden(k) ? json::array({therapist}) : json::array({upper_body_at(0.0, 2.0, 1), therapist});
      },
      out);
  int hidden_sets = 0, invalid_poses = 0;
  double longest_unseen_s = 0;
  std::set<int> child_ids;
  for (const auto& m : messages) {
    if (m["function"] == "getBodyPose" && m["state"] == 0) ++invalid_poses;
    if (m["topic"] != "/rigsense/people:o" || m["state"] != 1) continue;
    const auto v = m["vector"].get<std::vector<double>>();
    ASSERT_EQ(v.size(), 1 + 9 * std::size_t(v[0]));
    int children = 0;
    for (std::size_t k = 0; k < std::size_t(v[0]); ++k) {
      const double* p = v.data() + 1 + 9 * k;
      if (p[1] != 1) continue;
      ++children;
      child_ids.insert(int(p[0]));
      EXPECT_NEAR(p[2], 0.05, 1e-9);  // the head where it was last seen
      if (p[8] > 0) ++hidden_sets;
      longest_unseen_s = std::max(longest_unseen_s, p[8]);
    }
    EXPECT_EQ(children, 1) << m.dump();
  }
  EXPECT_EQ(child_ids.size(), 1u);  // the same id before, while hidden and after
  EXPECT_GT(hidden_sets, 15);
  EXPECT_GT(invalid_poses, 15);
  EXPECT_GT(longest_unseen_s, 0.3);
  EXPECT_LT(longest_unseen_s, 0.7);
  // people.csv: the child's rows stop while it is hidden (no stale joints logged as samples).
  std::ifstream csv(out / "people.csv");
  std::string line;
  std::getline(csv, line);  // header: timestamp_s,body_id,...
  std::map<int, int> rows_by_id;
  for (; std::getline(csv, line);) ++rows_by_id[std::stoi(line.substr(line.find(',') + 1))];
  ASSERT_EQ(rows_by_id.size(), 2u);
  const int child_id = *child_ids.begin(), therapist_id = rows_by_id.begin()->first == child_id
                                                              ? rows_by_id.rbegin()->first
                                                              : rows_by_id.begin()->first;
  EXPECT_GE(rows_by_id[therapist_id] - rows_by_id[child_id], 15);
}
