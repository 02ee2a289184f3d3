// The runner end to end, in process, on loopback: every primitive topic published and logged, the
// skeleton primitives against the synthetic person's closed form, a sensor that drops out turning
// its primitives' state to 0 while the rest go on, corrupt frames, session replay (with a corrupt
// image) losing no frame flat out, VideoCapture on a generated file, the control socket.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <set>
#include <thread>
#include <zmq.hpp>

#include "rigsense/body/features.hpp"
#include "rigsense/face/landmark_detector.hpp"
#include "rigsense/face/pupil_refiner.hpp"
#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/control.hpp"
#include "rigsense/rig/latency_histogram.hpp"
#include "rigsense/rig/module.hpp"
#include "rigsense/rig/primitive_topics.hpp"
#include "rigsense/rig/runner.hpp"
#include "rigsense/rig/skeleton_conversion.hpp"
#include "rigsense/rig/subscriber.hpp"
#include "rigsense/rig/synthetic_person.hpp"
#include "rigsense/world/primitives.hpp"
#include "rigsense/world/session_writer.hpp"
#include "scratch_dir.hpp"
#include "tree_paths.hpp"

using namespace rigsense::rig;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path fresh_dir(const std::string& name) {
  const auto dir = rigsense::testing::process_scratch_dir("rigsense_runner_test") / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

SourceConfig synthetic(const std::string& id, std::vector<std::string> streams) {
  SourceConfig s;
  s.id = id;
  s.kind = "synthetic";
  s.streams = std::move(streams);
  s.fps = 30;
  s.width = 160;
  s.height = 120;
  return s;
}

RunnerConfig base_config(const fs::path& output) {
  RunnerConfig c;
  c.publish.bind.endpoint = "tcp://127.0.0.1:*";
  c.control.endpoint = "tcp://127.0.0.1:*";
  c.output_dir = output.string();
  return c;
}

std::vector<json> read_jsonl(const fs::path& path) {
  std::vector<json> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) out.push_back(json::parse(line));
  return out;
}

/// A people vector of one person: [1, the person's values].
std::vector<double> concat_count(std::vector<double> person) {
  person.insert(person.begin(), 1.0);
  return person;
}

/// Two synthetic cameras and a synthetic Kinect (depth, skeleton) read flat out for `duration_s`,
/// nothing dropped (block), the matcher waiting for a stream that is still delivering.
RunnerConfig flat_out_two_cameras_and_a_kinect(const fs::path& out, double duration_s) {
  RunnerConfig c = base_config(out);
  for (auto id : {"camera0", "camera1"}) {
    auto s = synthetic(id, {"colour"});
    s.realtime = false, s.duration_s = duration_s, s.worker.drop_policy = DropPolicy::block;
    c.sources.push_back(s);
  }
  auto kinect = synthetic("kinect0", {"depth", "skeleton"});
  kinect.realtime = false, kinect.duration_s = duration_s, kinect.worker.drop_policy = DropPolicy::block;
  c.sources.push_back(kinect);
  c.matcher.max_wait_s = 2.0;
  return c;
}

RunnerSummary run_to_end(RunnerConfig config) {
  Runner runner(std::move(config));
  std::atomic<bool> stop{false};
  runner.run(stop);
  return runner.finish();
}

}  // namespace

TEST(Runner, FlatOutSyntheticRunPublishesEveryTopicAndTheSkeletonMatchesTheTruth) {
  const auto out = fresh_dir("flat");
  const RunnerConfig c = flat_out_two_cameras_and_a_kinect(out, 2.0);
  const RunnerSummary summary = run_to_end(c);
  EXPECT_EQ(summary.frame_sets, 60);  // 2 s at 30 fps, nothing lost
  EXPECT_EQ(summary.stream_frames.at("kinect0/skeleton"), 60);

  const auto log = read_jsonl(out / "primitives.jsonl");
  EXPECT_EQ(std::int64_t(log.size()), summary.messages);
  std::set<std::string> topics;
  double first_t = 1e300;
  for (const auto& m : log)
    topics.insert(m["topic"].get<std::string>()), first_t = std::min(first_t, m["timestamp_s"].get<double>());
  for (const auto& p : kPrimitiveTopics) EXPECT_TRUE(topics.count(std::string(p.topic))) << p.topic;

  // Oracle: the synthetic person at the stream time (5 mm joint noise), in closed form.
  int checked = 0;
  std::map<double, std::vector<double>> pose_at;
  for (const auto& m : log) {
    if (m["state"] != 1 || m["function"] != "getBodyPose") continue;
    const double t = m["timestamp_s"].get<double>() - first_t;
    const auto truth = synthetic_person_in_world(t);
    const auto v = m["vector"].get<std::vector<double>>();
    ASSERT_EQ(v.size(), 30u);
    for (int j = 0; j < 10; ++j) {
      EXPECT_NEAR((Eigen::Vector3d(v[3 * j], v[3 * j + 1], v[3 * j + 2]) - truth.joints[j]).norm(), 0, 0.03);
    }
    pose_at[m["timestamp_s"].get<double>()] = v;
    ++checked;
  }
  // getArmAngle is F2 of the world primitives (world::arm_angles) of the skeleton published beside it.
  int angles = 0;
  for (const auto& m : log) {
    if (m["state"] != 1 || m["function"] != "getArmAngle") continue;
    const auto& pose = pose_at.at(m["timestamp_s"].get<double>());
    rigsense::world::Skeleton s;
    s.tracked = true;
    for (int j = 0; j < 10; ++j) s.joints[j] = Eigen::Vector3d(pose[3 * j], pose[3 * j + 1], pose[3 * j + 2]);
    const auto expected = rigsense::world::arm_angles(s, Eigen::Vector3d::UnitY()).encode();
    ASSERT_EQ(expected.size(), 4u);
    const auto v = m["vector"].get<std::vector<double>>();
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(v[k], expected[k], 1e-6);
    ++angles;
  }
  EXPECT_EQ(angles, 60);
  EXPECT_EQ(checked, 60);
  // The trajectory CSV has the head at every frame (thesis §VI.B).
  std::ifstream trajectory(out / "trajectory.csv");
  int rows = -1;
  for (std::string line; std::getline(trajectory, line);) ++rows;
  EXPECT_EQ(rows, 60);
}

// parallel_modules: the face modules on a thread of their own (a second lane) publish, message by
// message, what the modules publish one after the other (the wall-clock fields aside).
TEST(Runner, ParallelModulesPublishWhatTheModulesPublishOneAfterTheOther) {
  std::vector<std::vector<json>> logs;
  for (const bool parallel : {false, true}) {
    const auto out = fresh_dir(parallel ? "lanes2" : "lanes1");
    RunnerConfig c = flat_out_two_cameras_and_a_kinect(out, 1.0);
    c.parallel_modules = parallel;
    const RunnerSummary summary = run_to_end(c);
    EXPECT_EQ(summary.frame_sets, 30);
    logs.push_back(read_jsonl(out / "primitives.jsonl"));
    // the synthetic sensors stamp their frames from the wall clock at start: times from the first
    const double t0 = logs.back().front()["timestamp_s"].get<double>();
    for (auto& m : logs.back()) {
      m.erase("latency_ms"), m.erase("published_s");
      m["timestamp_s"] = std::round((m["timestamp_s"].get<double>() - t0) * 1e6) / 1e6;
    }
  }
  ASSERT_EQ(logs[0].size(), logs[1].size());
  ASSERT_GT(logs[0].size(), 30u * 20u);
  for (std::size_t i = 0; i < logs[0].size(); ++i) ASSERT_EQ(logs[0][i], logs[1][i]) << "message " << i;
}

TEST(Runner, ASensorThatDropsOutIsReportedAndItsPrimitivesGoInvalidWhileTheRestGoOn) {
  const auto out = fresh_dir("dropout");
  RunnerConfig c = base_config(out);
  c.sources.push_back(synthetic("camera0", {"colour"}));
  auto kinect = synthetic("kinect0", {"skeleton"});
  kinect.fail_after_frames = 15;  // unplugged after 0.5 s, back after the backoff
  kinect.worker.reconnect_initial_s = 0.4;
  c.sources.push_back(kinect);
  c.duration_s = 2.0;
  c.stale_after_s = 0.2;
  const RunnerSummary summary = run_to_end(c);
  // Bounds from the run itself, not from a frame rate a loaded machine may not reach: the camera
  // went on through the Kinect's outage, so it delivered more frames than the Kinect did.
  EXPECT_GT(summary.stream_frames.at("camera0/colour"), summary.stream_frames.at("kinect0/skeleton"));
  bool reported = false;
  for (const auto& e : summary.events)
    reported |= e.find("kinect0") != std::string::npos && e.find("reconnecting") != std::string::npos;
  EXPECT_TRUE(reported);
  // getBodyPose in publishing order: valid while the Kinect ran, invalid naming it while it was
  // away (the camera's sets went on being published), and valid again once it was back.
  std::string states;  // one letter per change: v valid, i invalid naming kinect0
  for (const auto& m : read_jsonl(out / "primitives.jsonl")) {
    if (m["function"] != "getBodyPose") continue;
    const char now = m["state"] == 1                                            ? 'v'
                     : m.value("note", "").find("kinect0") != std::string::npos ? 'i'
                                                                                : 0;
    if (now && (states.empty() || states.back() != now)) states += now;
  }
  EXPECT_NE(states.find("viv"), std::string::npos) << states;
  const auto events = read_jsonl(out / "events.jsonl");
  EXPECT_GE(events.size(), 4u);
}

TEST(Runner, CorruptFramesAreCountedAndPublishingGoesOn) {
  const auto out = fresh_dir("corrupt");
  RunnerConfig c = base_config(out);
  auto camera = synthetic("camera0", {"colour"});
  camera.corrupt_every = 4, camera.realtime = false, camera.duration_s = 1.0;
  camera.worker.drop_policy = DropPolicy::block;
  c.sources.push_back(camera);
  Runner runner(c);
  std::atomic<bool> stop{false};
  runner.run(stop);
  const auto status = json::parse(runner.status_json());
  const RunnerSummary summary = runner.finish();
  EXPECT_EQ(summary.frame_sets, 30);
  EXPECT_EQ(status["streams"]["camera0/colour"]["corrupt"], 7);
}

TEST(Runner, ReplaysASessionFlatOutWithoutLosingAFrameAndSurvivesACorruptImage) {
  const auto session_dir = fresh_dir("session") / "s";
  rigsense::geometry::Rig rig;
  {
    rigsense::geometry::SensorCalibration camera;
    camera.id = "camera0";
    camera.kind = "camera";
    rigsense::geometry::Intrinsics<double> K;
    K.width = 160, K.height = 120, K.fx = K.fy = 150, K.cx = 80, K.cy = 60;
    camera.colour = rigsense::geometry::PinholeCamera<double>(K, {});
    rig.sensors.push_back(camera);
    auto kinect = camera;
    kinect.id = "kinect0";
    kinect.kind = "kinect_v1";
    rig.sensors.push_back(kinect);
  }
  {
    rigsense::world::SessionWriter writer(session_dir, rig);
    for (int i = 0; i < 45; ++i) {
      const double t = i / 30.0;
      cv::Mat image(120, 160, CV_8UC3, cv::Scalar(40, 80, 120));
      cv::circle(image, {20 + 2 * i, 60}, 10, cv::Scalar(0, 255, 255), cv::FILLED);
      writer.add_colour("camera0", t, image);
      writer.add_skeleton("kinect0", t, synthetic_person_in_world(t));
    }
  }
  // A frame corrupted on disk after recording: the replay counts it and goes on.
  for (const auto& entry : fs::recursive_directory_iterator(session_dir)) {
    if (entry.path().filename().string().find("000010") != std::string::npos) {
      std::ofstream(entry.path(), std::ios::trunc) << "not an image";
    }
  }
  const auto out = fresh_dir("replay");
  RunnerConfig c = base_config(out);
  SourceConfig replay;
  replay.id = "*";
  replay.kind = "replay";
  replay.uri = session_dir.string();
  replay.realtime = false;
  replay.worker.drop_policy = DropPolicy::block;
  c.sources.push_back(replay);
  const double start = monotonic_time_s();
  const RunnerSummary summary = run_to_end(c);
  EXPECT_LT(monotonic_time_s() - start, 10.0);
  EXPECT_EQ(summary.frame_sets, 45);
  EXPECT_EQ(summary.stream_frames.at("camera0/colour"), 45);
  EXPECT_EQ(summary.stream_frames.at("kinect0/skeleton"), 45);
  std::ifstream status_file(out / "status.json");
  const json status = json::parse(status_file);
  EXPECT_EQ(status["streams"]["camera0/colour"]["corrupt"], 1);
  EXPECT_EQ(summary.stream_corrupt.at("camera0/colour"), 1);
  EXPECT_TRUE(summary.session_issues.empty());

  // A recording cut off in its last skeleton line (a crash while writing): the replay goes on up
  // to the cut and says what it skipped, in the summary and in events.jsonl.
  const fs::path skeletons = session_dir / "kinect0" / "skeleton.csv";
  std::string text;
  {
    std::ifstream in(skeletons);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(text.size(), 40u);
  std::ofstream(skeletons, std::ios::trunc) << text.substr(0, text.size() - 20);
  const RunnerSummary cut = run_to_end(c);
  EXPECT_EQ(cut.stream_frames.at("kinect0/skeleton"), 44);
  ASSERT_EQ(cut.session_issues.size(), 1u);
  EXPECT_NE(cut.session_issues[0].find("skeleton.csv"), std::string::npos) << cut.session_issues[0];
  std::ifstream events(out / "events.jsonl");
  const std::string logged((std::istreambuf_iterator<char>(events)), {});
  EXPECT_NE(logged.find("replay session issue: " + cut.session_issues[0]), std::string::npos) << logged;
}

TEST(Runner, AReplayFolderThatIsMissingIsReportedAndTheOtherSourcesGoOn) {
  // The rig comes from the first replay's session; the second replay's folder is not there: that
  // source fails when it opens (reported), and the first plays on.
  const auto out = fresh_dir("missing_replay");
  RunnerConfig c = base_config(out);
  SourceConfig camera;
  camera.id = "camera0";
  camera.kind = "replay";
  camera.uri = (fs::path(rigsense::testing::source_dir()) / "examples/sessions/sim-2s-seed1").string();
  camera.realtime = false;
  camera.worker.drop_policy = DropPolicy::block;
  c.sources.push_back(camera);
  SourceConfig kinect = camera;
  kinect.id = "kinect0";
  kinect.uri = (out / "no_such_session").string();
  kinect.streams = {"skeleton"};
  kinect.worker.max_reconnects = 0;
  c.sources.push_back(kinect);
  c.duration_s = 5.0;
  const RunnerSummary summary = run_to_end(c);
  EXPECT_EQ(summary.stream_frames.at("camera0/colour"), 10);
  bool reported = false;
  for (const auto& e : summary.events)
    reported |= e.find("kinect0") != std::string::npos && e.find("no_such_session") != std::string::npos;
  EXPECT_TRUE(reported);
  EXPECT_TRUE(summary.session_issues.empty());
}

TEST(Runner, ReadsAVideoFileThroughVideoCapture) {
  const auto dir = fresh_dir("video");
  const auto file = (dir / "clip.avi").string();
  {
    cv::VideoWriter writer(file, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(160, 120));
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 30; ++i) writer.write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(i * 8, 100, 200)));
  }
  RunnerConfig c = base_config(dir / "out");
  SourceConfig video;
  video.id = "camera0";
  video.kind = "video";
  video.uri = file;
  video.realtime = false;
  video.worker.drop_policy = DropPolicy::block;
  c.sources.push_back(video);
  c.modules = {"camera_selection"};
  const RunnerSummary summary = run_to_end(c);
  EXPECT_EQ(summary.stream_frames.at("camera0/colour"), 30);
}

TEST(Runner, ControlSocketPausesResumesSetsThresholdsAndShutsDown) {
  const auto out = fresh_dir("control");
  RunnerConfig c = base_config(out);
  c.sources.push_back(synthetic("camera0", {"colour"}));
  c.duration_s = 10;  // the shutdown command must end it well before
  Runner runner(c);
  runner.start();
  std::atomic<bool> stop{false};
  std::thread thread([&] { runner.run(stop); });
  const std::string endpoint = runner.control_endpoint();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto ask = [&](const std::string& request) { return json::parse(control_request(endpoint, request, 2.0)); };
  const auto status = ask(R"({"cmd":"status"})");
  EXPECT_TRUE(status["ok"].get<bool>());
  EXPECT_EQ(status["sources"]["camera0"]["state"], "running");
  EXPECT_TRUE(ask(R"({"cmd":"stop"})")["paused"].get<bool>());
  // The frame set in flight when "stop" arrives may still publish the rest of its messages (its
  // modules can take a while on a sanitized build): count from after it.
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  const auto paused_at = ask(R"({"cmd":"status"})")["messages"].get<std::int64_t>();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(ask(R"({"cmd":"status"})")["messages"].get<std::int64_t>(), paused_at);
  EXPECT_FALSE(ask(R"({"cmd":"start"})")["paused"].get<bool>());
  EXPECT_DOUBLE_EQ(
      ask(R"({"cmd":"set_threshold","name":"sound_level","value":0.2})")["thresholds"]["sound_level"]
          .get<double>(),
      0.2);
  // status shows what the modules use now (the value set), not the config's
  EXPECT_DOUBLE_EQ(ask(R"({"cmd":"status"})")["thresholds"]["sound_level"].get<double>(), 0.2);
  // a name nobody reads, a level out of range, a value that is not a number: refused, saying why
  const auto typo = ask(R"({"cmd":"set_threshold","name":"sound_levle","value":0.2})");
  EXPECT_FALSE(typo["ok"].get<bool>());
  EXPECT_NE(
      typo["error"].get<std::string>().find("unknown threshold 'sound_levle' (sound_level, speech_level"),
      std::string::npos)
      << typo.dump();
  const auto negative = ask(R"({"cmd":"set_threshold","name":"sound_level","value":-1})");
  EXPECT_FALSE(negative["ok"].get<bool>());
  EXPECT_NE(negative["error"].get<std::string>().find("must be in [0, 1], got -1"), std::string::npos)
      << negative.dump();
  EXPECT_FALSE(ask(R"({"cmd":"set_threshold","name":"sound_level","value":"loud"})")["ok"].get<bool>());
  EXPECT_FALSE(ask(R"({"cmd":"set_threshold","name":7,"value":0.1})")["ok"].get<bool>());
  EXPECT_DOUBLE_EQ(ask(R"({"cmd":"status"})")["thresholds"]["sound_level"].get<double>(), 0.2);
  EXPECT_FALSE(ask(R"({"cmd":"frobnicate"})")["ok"].get<bool>());
  const double before = monotonic_time_s();
  EXPECT_TRUE(ask(R"({"cmd":"shutdown"})")["ok"].get<bool>());
  thread.join();
  EXPECT_LT(monotonic_time_s() - before, 2.0);
  runner.finish();
  EXPECT_TRUE(fs::exists(out / "status.json"));
}

TEST(RunnerConfig, RejectsUnknownFieldsAndModulesNamingThem) {
  try {
    parse_runner_config(R"({"mode": "run", "sources": [], "colour": 1})", "x.json", "/tmp");
    FAIL();
  } catch (const rigsense::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("colour"), std::string::npos);
  }
  try {
    parse_runner_config(R"({"sources": [{"id": "c", "kind": "synthetic"}], "modules": ["telepathy"]})",
                        "x.json", "/tmp");
    FAIL();
  } catch (const rigsense::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("telepathy"), std::string::npos);
  }
  try {
    parse_runner_config(R"({"sources": [], "period_s": 1e309})", "x.json", "/tmp");  // out_of_range
    FAIL();
  } catch (const rigsense::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("x.json: not valid JSON"), std::string::npos) << e.what();
  }
  const auto c = parse_runner_config(
      R"({"sources": [{"id": "s", "kind": "replay", "uri": "rel", "realtime": false}]})", "x.json", "/base");
  EXPECT_EQ(c.sources[0].uri, "/base/rel");
  EXPECT_EQ(c.sources[0].worker.drop_policy, DropPolicy::block);
}

// The config `text` (relative paths from /tmp) is rejected with a message that names `name`.
static void fails_naming(const std::string& text, const std::string& name) {
  try {
    parse_runner_config(text, "x.json", "/tmp");
    ADD_FAILURE() << "accepted " << text;
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}

TEST(RunnerConfig, ThresholdsAreKnownNamesWithNumbersInTheirRange) {
  const std::string source = R"("sources": [{"id": "c", "kind": "synthetic"}])";
  fails_naming("{" + source + R"(, "thresholds": {"sound_levle": 0.1}})", "unknown threshold 'sound_levle'");
  fails_naming("{" + source + R"(, "thresholds": {"sound_level": -0.5}})", "'sound_level' must be in [0, 1]");
  fails_naming("{" + source + R"(, "thresholds": {"sound_level": "loud"}})",
               "thresholds.sound_level: must be a number");
  fails_naming("{" + source + R"(, "thresholds": [0.1]})", "thresholds: must be an object");
  const auto c = parse_runner_config("{" + source + R"(, "thresholds": {"voice_min_probability": 0.6}})",
                                     "x.json", "/tmp");
  EXPECT_DOUBLE_EQ(c.thresholds.at("voice_min_probability"), 0.6);
}

TEST(RunnerConfig, EveryLevelRefusesUnknownKeysAndNamesTheKeyOfAWrongType) {
  const std::string ok_source = R"({"id": "c", "kind": "synthetic"})";
  // unknown keys (a typo) inside each nested object, once ignored without a word
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic", "fsp": 30}]})",
               "sources[0]: unknown field 'fsp'");
  fails_naming(R"({"mode": "node", "sources": [)" + ok_source + R"(], "node": {"id": "n", "name": "x"}})",
               "node: unknown field 'name'");
  fails_naming(
      R"({"mode": "fuse", "nodes": [{"id": "a", "publish": "tcp://127.0.0.1:1", "control": "tcp://127.0.0.1:2", "pub": 1}]})",
      "nodes[0]: unknown field 'pub'");
  fails_naming(
      R"({"mode": "fuse", "nodes": [{"id": "a", "publish": "tcp://127.0.0.1:1", "control": "tcp://127.0.0.1:2"}], "fuse": {"timeout_s": 1}})",
      "fuse: unknown field 'timeout_s'");
  fails_naming(R"({"sources": [)" + ok_source + R"(], "publish": {"bind": "tcp://127.0.0.1:5", "hwm": 5}})",
               "publish: unknown field 'hwm'");
  // keygen's old names in a curve object: refused (they were ignored, and the bind went out in plain text)
  fails_naming(R"({"sources": [)" + ok_source +
                   R"(], "publish": {"bind": "tcp://127.0.0.1:5", "curve": {"public": "x", "secret": "y"}}})",
               "publish.curve: unknown field 'public'");
  // a wrong type names the key and what it got
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic", "fps": "fast"}]})",
               "sources[0].fps: must be a number, got \"fast\"");
  fails_naming(R"({"sources": [)" + ok_source + R"(], "duration_s": "10"})", "duration_s: must be a number");
  fails_naming(R"({"sources": [)" + ok_source + R"(], "modules": "skeleton"})",
               "modules: must be a list of strings");
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic", "width": 320.5}]})",
               "sources[0].width: must be a whole number");
  // ... in the people, body_pose and gaze_calibration objects too (they once said only
  // "type must be number, but is string")
  fails_naming(R"({"sources": [)" + ok_source + R"(], "people": {"gate_m": "x"}})",
               "people.gate_m: must be a number, got \"x\"");
  fails_naming(
      R"({"sources": [)" + ok_source + R"(], "modules": ["body_pose"], "body_pose": {"every": 1.5}})",
      "body_pose.every: must be a whole number");
  fails_naming(
      R"({"sources": [)" + ok_source + R"(], "modules": ["gaze"], "gaze_calibration": {"gamma": "a"}})",
      "gaze_calibration.gamma: must be a number");
  // ranges: an unbounded queue, a source twice, a port that does not exist
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic", "queue": -1}]})",
               "sources[0].queue: must be at least 1");
  fails_naming(R"({"sources": [)" + ok_source + "," + ok_source + "]}",
               "sources[1].id: 'c' is already sources[0]");
  fails_naming(R"({"sources": [)" + ok_source + R"(], "publish": "tcp://127.0.0.1:99999"})",
               "the port must be 1-65535");
  // a Kinect and its body tracker share the sensor id on purpose (different kinds)
  EXPECT_NO_THROW(parse_runner_config(
      R"({"sources": [{"id": "k", "kind": "synthetic"}, {"id": "k", "kind": "tracker", "uri": "tcp://127.0.0.1:7"}]})",
      "x.json", "/tmp"));
}

TEST(RunnerConfig, ReadsTheRobotHeadAndPupilDistanceAndNeedsCameraSelectionBeforeGaze) {
  const auto c = parse_runner_config(
      R"({"sources": [{"id": "c", "kind": "synthetic"}], "robot_head": [0.0, 0.35, -0.25], "pupil_distance_m": 0.052})",
      "x.json", "/tmp");
  ASSERT_TRUE(c.robot_head_in_world.has_value());
  EXPECT_DOUBLE_EQ(c.robot_head_in_world->y(), 0.35);
  EXPECT_DOUBLE_EQ(c.options<CameraSelectionModuleOptions>().pupil_distance_m, 0.052);
  EXPECT_FALSE(parse_runner_config(R"({"sources": [{"id": "c", "kind": "synthetic"}]})", "x.json", "/tmp")
                   .robot_head_in_world.has_value());
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic"}], "robot_head": [0, 1]})", "robot_head");
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic"}], "pupil_distance_m": 0.5})",
               "pupil_distance_m");
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic"}], "modules": ["gaze", "camera_selection"]})",
               "camera_selection");
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic"}], "modules": ["gaze"]})", "camera_selection");
}

TEST(RunnerConfig, TheLandmarkModelIsACommittedOneOrAReadableFileForCameraSelection) {
  const std::string sources = R"("sources": [{"id": "c", "kind": "synthetic"}])";
  EXPECT_TRUE(parse_runner_config("{" + sources + "}", "x.json", "/tmp")
                  .options<CameraSelectionModuleOptions>()
                  .landmark_model.empty());
  EXPECT_EQ(parse_runner_config("{" + sources + R"(, "landmark_model": "turned"})", "x.json", "/tmp")
                .options<CameraSelectionModuleOptions>()
                .landmark_model,
            rigsense::face::turned_landmark_model_path());
  EXPECT_EQ(parse_runner_config("{" + sources + R"(, "landmark_model": "default"})", "x.json", "/tmp")
                .options<CameraSelectionModuleOptions>()
                .landmark_model,
            rigsense::face::default_landmark_model_path());
  fails_naming("{" + sources + R"(, "landmark_model": "absent.rsm"})", "landmark_model");
  fails_naming("{" + sources + R"(, "modules": ["skeleton"], "landmark_model": "turned"})",
               "camera_selection");
}

TEST(RunnerConfig, ThePupilRefinerIsTheCommittedModelOrAReadableFileForTheGazeModule) {
  const auto c = parse_runner_config(
      R"({"sources": [{"id": "c", "kind": "synthetic"}], "pupil_refiner_model": "default"})", "x.json",
      "/tmp");
  EXPECT_EQ(c.options<GazeModuleOptions>().pupil_refiner_model, rigsense::face::default_pupil_refiner_path());
  EXPECT_TRUE(parse_runner_config(R"({"sources": [{"id": "c", "kind": "synthetic"}]})", "x.json", "/tmp")
                  .options<GazeModuleOptions>()
                  .pupil_refiner_model.empty());
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic"}], "pupil_refiner_model": "absent.rsm"})",
               "pupil_refiner_model");
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic"}], "modules": ["skeleton"],
                   "pupil_refiner_model": "default"})",
               "gaze");
}

TEST(RunnerConfig, GazeCalibrationTakesWhatCalibrateGazeReturnsForTheGazeModule) {
  const auto c = parse_runner_config(
      R"({"sources": [{"id": "c", "kind": "synthetic"}], "gaze_calibration": {"success": true, "message": "",
          "gamma": 2.5, "epsilon": 1.5, "theta_bias": -0.05, "phi_bias": 0.18, "rms_theta_rad": 0.01,
          "rms_phi_rad": 0.02}})",
      "x.json", "/tmp");
  ASSERT_TRUE(c.options<GazeModuleOptions>().gaze_calibration.has_value());
  EXPECT_DOUBLE_EQ(c.options<GazeModuleOptions>().gaze_calibration->gamma, 2.5);
  EXPECT_DOUBLE_EQ(c.options<GazeModuleOptions>().gaze_calibration->epsilon, 1.5);
  EXPECT_DOUBLE_EQ(c.options<GazeModuleOptions>().gaze_calibration->theta_bias, -0.05);
  EXPECT_DOUBLE_EQ(c.options<GazeModuleOptions>().gaze_calibration->phi_bias, 0.18);
  // Unset fields keep the uncalibrated defaults; no object, no calibration.
  const auto biases_only = parse_runner_config(
      R"({"sources": [{"id": "c", "kind": "synthetic"}], "gaze_calibration": {"phi_bias": 0.1}})", "x.json",
      "/tmp");
  EXPECT_DOUBLE_EQ(biases_only.options<GazeModuleOptions>().gaze_calibration->gamma, 2.0);
  EXPECT_DOUBLE_EQ(biases_only.options<GazeModuleOptions>().gaze_calibration->phi_bias, 0.1);
  EXPECT_FALSE(parse_runner_config(R"({"sources": [{"id": "c", "kind": "synthetic"}]})", "x.json", "/tmp")
                   .options<GazeModuleOptions>()
                   .gaze_calibration.has_value());
  const std::string sources = R"("sources": [{"id": "c", "kind": "synthetic"}], )";
  fails_naming("{" + sources + R"("gaze_calibration": {"gamma": -1}})", "gamma");
  fails_naming("{" + sources + R"("gaze_calibration": {"gama": 2}})", "gama");
  fails_naming("{" + sources + R"("gaze_calibration": [2, 2]})", "gaze_calibration");
  fails_naming("{" + sources + R"("gaze_calibration": {"success": false, "message": "gamma: <= 0"}})",
               "gamma: <= 0");
  fails_naming("{" + sources + R"("modules": ["skeleton"], "gaze_calibration": {"phi_bias": 0.1}})", "gaze");
}

TEST(RunnerConfig, EachModuleOwnsItsKeysAndEachConfigItsModulesOptions) {
  const std::string sources = R"("sources": [{"id": "c", "kind": "synthetic"}])";
  // --help prints each module's keys under its name, with the option struct's defaults.
  const std::string help = runner_config_help();
  EXPECT_NE(
      help.find("camera_selection:\n  pupil_distance_m the watched person's interpupillary distance (default "
                "0.063"),
      std::string::npos)
      << help;
  EXPECT_NE(help.find("skeleton:\n  people"), std::string::npos) << help;
  EXPECT_NE(help.find("gate_m (0.5)"), std::string::npos) << help;
  // A module's nested object refuses an unknown key with its path; a key no table lists is refused.
  fails_naming("{" + sources + R"(, "people": {"gate": 0.5}})", "people: unknown field 'gate'");
  fails_naming("{" + sources + R"(, "speech_dictonary": "d.txt"})", "unknown field 'speech_dictonary'");
  // Every module's options are there, listed or not; a copy of the config owns its own.
  const RunnerConfig c = parse_runner_config(
      "{" + sources + R"(, "modules": ["skeleton"], "people": {"child_switch_after_s": 2}})", "x.json",
      "/tmp");
  EXPECT_DOUBLE_EQ(c.options<SkeletonModuleOptions>().people.child_switch_after_s, 2.0);
  EXPECT_DOUBLE_EQ(c.options<CameraSelectionModuleOptions>().pupil_distance_m, 0.063);
  RunnerConfig copy = c;
  copy.options<SkeletonModuleOptions>().people.child_switch_after_s = 3;
  EXPECT_DOUBLE_EQ(c.options<SkeletonModuleOptions>().people.child_switch_after_s, 2.0);
  // A module is made with its options; an unknown one names the known ones.
  EXPECT_EQ(make_module("skeleton", c.module_options)->name(), "skeleton");
  EXPECT_EQ(make_module("sound", c.module_options)->name(), "sound");
  try {
    make_module("skeletons");
    ADD_FAILURE() << "made an unknown module";
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown module 'skeletons' (known: camera_selection, gaze"),
              std::string::npos)
        << e.what();
  }
}

TEST(RunnerConfig, MultiViewHeadPoseIsAFlagOfTheCameraSelectionModule) {
  const std::string sources = R"("sources": [{"id": "c", "kind": "synthetic"}])";
  EXPECT_FALSE(parse_runner_config("{" + sources + "}", "x.json", "/tmp")
                   .options<CameraSelectionModuleOptions>()
                   .multi_view_head_pose);
  EXPECT_TRUE(parse_runner_config("{" + sources + R"(, "multi_view_head_pose": true})", "x.json", "/tmp")
                  .options<CameraSelectionModuleOptions>()
                  .multi_view_head_pose);
  fails_naming("{" + sources + R"(, "multi_view_head_pose": "yes"})", "multi_view_head_pose");
  EXPECT_TRUE(parse_runner_config("{" + sources + R"(, "parallel_modules": true})", "x.json", "/tmp")
                  .parallel_modules);
  fails_naming("{" + sources + R"(, "parallel_modules": 1})", "parallel_modules");
  fails_naming("{" + sources + R"(, "modules": ["skeleton"], "multi_view_head_pose": true})",
               "camera_selection");
}

TEST(RunnerConfig, TheSpeechModuleNeedsAReadableDictionaryResolvedFromTheConfigFolder) {
  fails_naming(R"({"sources": [{"id": "c", "kind": "synthetic"}], "modules": ["speech"]})",
               "speech_dictionary");
  fails_naming(
      R"({"sources": [{"id": "c", "kind": "synthetic"}], "modules": ["speech"], "speech_dictionary": "absent.txt"})",
      "/tmp/absent.txt");
  const std::string folder = ::testing::TempDir();
  std::ofstream(folder + "/commands.txt") << "greet: hello robot\n";
  const auto c = parse_runner_config(
      R"({"sources": [{"id": "c", "kind": "synthetic"}], "modules": ["speech"], "speech_dictionary": "commands.txt"})",
      "x.json", folder);
  EXPECT_EQ(std::filesystem::path(c.options<SpeechModuleOptions>().speech_dictionary).lexically_normal(),
            (std::filesystem::path(folder) / "commands.txt").lexically_normal());
  EXPECT_DOUBLE_EQ(c.thresholds.at("speech_level"), 0.01);
}

TEST(RunnerConfig, FaceRecognitionNeedsAReadableModelAndCameraSelectionBeforeIt) {
  const std::string base = R"({"sources": [{"id": "c", "kind": "synthetic"}], )";
  fails_naming(base + R"("modules": ["camera_selection", "face_recognition"]})", "identity_model");
  fails_naming(
      base + R"("modules": ["camera_selection", "face_recognition"], "identity_model": "absent.yml"})",
      "/tmp/absent.yml");
  fails_naming(
      base + R"("modules": ["camera_selection", "face_recognition"], "expression_model": "absent.yml"})",
      "expression_model");
  const std::string folder = ::testing::TempDir();
  std::ofstream(folder + "/faces.yml") << "%YAML:1.0\n";
  fails_naming(base + R"("modules": ["face_recognition", "camera_selection"], "identity_model": ")" + folder +
                   R"(/faces.yml"})",
               "camera_selection");
  const auto c = parse_runner_config(
      base + R"("modules": ["camera_selection", "face_recognition"], "expression_model": "faces.yml"})",
      "x.json", folder);
  EXPECT_EQ(
      std::filesystem::path(c.options<FaceRecognitionModuleOptions>().expression_model).lexically_normal(),
      (std::filesystem::path(folder) / "faces.yml").lexically_normal());
  EXPECT_TRUE(c.options<FaceRecognitionModuleOptions>().identity_model.empty());
  EXPECT_DOUBLE_EQ(c.thresholds.at("face_id_min_probability"), 0.0);
}

TEST(RunnerConfig, TheVoiceModuleNeedsAReadableSpeakerModel) {
  const std::string base = R"({"sources": [{"id": "c", "kind": "synthetic"}], "modules": ["voice"])";
  fails_naming(base + "}", "voice_model");
  fails_naming(base + R"(, "voice_model": "absent.yml"})", "/tmp/absent.yml");
  const std::string folder = ::testing::TempDir();
  std::ofstream(folder + "/voices.yml") << "%YAML:1.0\n";
  const auto c = parse_runner_config(base + R"(, "voice_model": "voices.yml"})", "x.json", folder);
  EXPECT_EQ(std::filesystem::path(c.options<VoiceModuleOptions>().voice_model).lexically_normal(),
            (std::filesystem::path(folder) / "voices.yml").lexically_normal());
  EXPECT_DOUBLE_EQ(c.thresholds.at("voice_min_probability"), 0.0);
}

TEST(LatencyHistogram, QuantilesWithinOnePercentInConstantMemory) {
  LatencyHistogram h;
  EXPECT_TRUE(std::isnan(h.quantile(0.5)));
  std::vector<double> values;
  for (int i = 1; i <= 10000; ++i) values.push_back(0.1 * i);  // 0.1 .. 1000 ms
  for (double v : values) h.add(v);
  h.add(std::nan(""));  // not counted
  EXPECT_EQ(h.count(), 10000);
  for (const double q : {0.05, 0.5, 0.95, 0.99}) {
    const double exact = values[std::size_t(q * (values.size() - 1))];
    EXPECT_NEAR(h.quantile(q), exact, 0.01 * exact) << q;
  }
  static_assert(sizeof(LatencyHistogram) < 20000, "the histogram's size does not grow with the run");
}

TEST(Fuser, NoNodeInputStopsItBadOnesAreCountedAndTheGoodOnesAreFused) {
  // A node that sends, for two seconds, everything a broken or hostile peer could: one-part and
  // many-part messages of random bytes, payloads that are not JSON or not a message, messages of
  // the node with the wrong types, people vectors of every wrong length, count and value (NaN,
  // infinities, 1e300), stamps an hour ahead and an hour back, an oversized message; then good
  // people messages. The fuser must live, count each kind (per node where the node is known), and
  // fuse the good person afterwards.
  zmq::context_t context;
  zmq::socket_t pub(context, zmq::socket_type::pub);
  pub.set(zmq::sockopt::linger, 0);
  pub.bind("tcp://127.0.0.1:*");
  const std::string node_publish = pub.get(zmq::sockopt::last_endpoint);
  ControlServer node_clock(
      EndpointOptions("tcp://127.0.0.1:*"), [](const std::string&) { return "{}"; },
      [] { return wall_time_s(); });
  const auto out = fresh_dir("fuser_fuzz");
  RunnerConfig c = base_config(out);
  c.mode = "fuse";
  c.nodes = {{"n1", node_publish, node_clock.endpoint()}};
  c.clock_probe_every_s = 0.1;
  c.node_timeout_s = 1.0;
  c.duration_s = 30;  // ended by the test
  Runner runner(c);
  runner.start();
  std::atomic<bool> stop{false};
  std::thread thread([&] { runner.run(stop); });
  const auto status = [&] {
    return json::parse(control_request(runner.control_endpoint(), R"({"cmd":"status"})", 2.0));
  };
  // Wait for the first clock probe, so stamps are judged.
  for (int i = 0; i < 100 && status()["nodes"]["n1"]["clock_offset_s"].is_null(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_FALSE(status()["nodes"]["n1"]["clock_offset_s"].is_null()) << status().dump();

  const std::string topic = "/rigsense/node/n1/people";
  const auto person = [](double x) {
    std::vector<double> v = {7, 0};
    for (int j = 0; j < rigsense::world::kJointCount; ++j) {
      for (const double c : {x, 0.1 * j, 2.0}) v.push_back(c);
    }
    return v;
  };
  const auto people_message = [&](std::vector<double> vector, double stamp_s) {
    json values = json::array();
    for (const double v : vector) values.push_back(std::isfinite(v) ? json(v) : json(nullptr));
    return json{{"topic", topic},
                {"function", "people"},
                {"timestamp_s", stamp_s},
                {"vector", values},
                {"state", 1},
                {"source", "n1"},
                {"seq", 1},
                {"published_s", wall_time_s()}}
        .dump();
  };
  const auto send = [&](const std::vector<std::string>& parts) {
    for (std::size_t i = 0; i < parts.size(); ++i)
      pub.send(zmq::buffer(parts[i]),
               i + 1 < parts.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  };
  std::mt19937 rng(5);
  const auto random_bytes = [&](std::size_t n) {
    std::string s(n, '\0');
    for (auto& ch : s) ch = char(rng() & 0xff);
    return s;
  };
  const double weird[] = {std::nan(""),
                          std::numeric_limits<double>::infinity(),
                          -std::numeric_limits<double>::infinity(),
                          1e300,
                          -1e300,
                          0.0};
  int sent = 0;
  const double fuzz_until = monotonic_time_s() + 2.0;
  while (monotonic_time_s() < fuzz_until) {
    const double now = wall_time_s();
    switch (sent % 9) {
      case 0:
        send({random_bytes(rng() % 64)});
        break;  // one part
      case 1:
        send({topic, random_bytes(rng() % 512)});
        break;
      case 2:
        send({topic, random_bytes(16), random_bytes(16), random_bytes(16)});
        break;
      case 3:
        send({topic, R"({"topic": 1, "vector": "x"})"});
        break;   // a message of wrong types
      case 4: {  // a vector of the wrong length or count
        std::vector<double> v = person(0.3);
        v.resize(rng() % v.size());
        if (!v.empty()) v[0] = double(int(rng() % 5) - 1);
        send({topic, people_message(v, now)});
        break;
      }
      case 5: {  // values no body has
        std::vector<double> v = {1};
        for (const double x : person(0.0)) v.push_back(rng() % 3 ? weird[rng() % 6] : x);
        send({topic, people_message(v, now)});
        break;
      }
      case 6:
        send({topic, people_message(concat_count(person(0.3)), now + 3600)});
        break;
      case 7:
        send({topic, people_message(concat_count(person(0.3)), now - 3600)});
        break;
      default:
        send({topic, people_message(concat_count(person(0.3)), std::nan(""))});
        break;
    }
    ++sent;
    if (sent % 20 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  send({topic, std::string(Subscriber::kMaxMessageBytes + 10, 'x')});  // over the limit: not parsed
  // Then a good node: its person is fused and published.
  bool fused = false;
  const double good_until = monotonic_time_s() + 15.0;  // a sanitized build drains the backlog slowly
  while (!fused && monotonic_time_s() < good_until) {
    send({topic, people_message(concat_count(person(0.3)), wall_time_s())});
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    const auto s = status();
    fused = !s["last_fused_nodes"].empty() && s["people"]["people"] == "1";
  }
  const auto s = status();
  stop = true;
  thread.join();
  runner.finish();
  EXPECT_TRUE(fused) << s.dump();
  EXPECT_GT(sent, 500);
  EXPECT_GT(s["malformed_node_messages"].get<int>(), 0) << s.dump();
  EXPECT_GT(s["nodes"]["n1"]["bad_messages"].get<int>(), 0) << s.dump();
  EXPECT_GT(s["nodes"]["n1"]["future_messages"].get<int>(), 0) << s.dump();
  EXPECT_GT(s["nodes"]["n1"]["past_messages"].get<int>(), 0) << s.dump();
  EXPECT_LT(s["nodes"]["n1"]["last_message_age_s"].get<double>(), 1.0) << s.dump();
}
