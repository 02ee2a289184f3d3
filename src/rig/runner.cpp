#include "rigsense/rig/runner.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "people_stage.hpp"
#include "rigsense/body/fusion.hpp"
#include "rigsense/body/skeleton_io.hpp"
#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/clock_offset.hpp"
#include "rigsense/rig/dream_layout.hpp"
#include "rigsense/rig/latency_histogram.hpp"
#include "rigsense/rig/module.hpp"
#include "rigsense/rig/node_people.hpp"
#include "rigsense/rig/preview.hpp"
#include "rigsense/rig/primitive_topics.hpp"
#include "rigsense/rig/recorder.hpp"
#include "rigsense/rig/session.hpp"
#include "rigsense/rig/skeleton_conversion.hpp"
#include "rigsense/rig/subscriber.hpp"
#include "rigsense/rig/thresholds.hpp"

namespace rigsense::rig {
namespace {
/// The modules of the face lane (parallel_modules): they read and write the face entries only, and
/// read the other lane's (the people) from ModuleContext::before_set.
bool is_face_module(const std::string& name) {
  return name == "camera_selection" || name == "gaze" || name == "face_recognition";
}
}  // namespace
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return std::nan("");
  const auto k = std::size_t(std::clamp(q, 0.0, 1.0) * double(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
  return values[k];
}

/// A rig for sources the rig file does not describe (synthetic tests): identity pose, a nominal camera.
geometry::SensorCalibration nominal_sensor(const SourceConfig& s) {
  geometry::SensorCalibration c;
  c.id = s.id;
  c.kind =
      (has_stream(s, "skeleton") || has_stream(s, "depth")) && s.kind != "video" ? "kinect_v1" : "camera";
  geometry::Intrinsics<double> K;
  K.width = s.width, K.height = s.height, K.fx = K.fy = s.width, K.cx = s.width / 2.0, K.cy = s.height / 2.0;
  c.colour = geometry::PinholeCamera<double>(K, {});
  return c;
}

struct NodeState {
  NodeEndpoints endpoints;
  ClockOffsetEstimator clock;
  int failed_probes = 0;
  std::optional<Message> skeleton, faces, people;
  std::int64_t bad_messages = 0;     ///< results the fuser could not read (reported in status)
  std::int64_t future_messages = 0;  ///< results stamped too far ahead, refused (status)
  std::int64_t past_messages = 0;    ///< results stamped too far back, refused (status)
  double refused_said_at_s = -1e300;
  std::string last_bad_message;
  double last_arrival_wall_s = 0;
  std::int64_t messages = 0;
  bool live = false;
};

}  // namespace

struct Runner::Impl {
  RunnerConfig config;
  geometry::Rig rig;
  std::vector<SourceConfig> sources;
  std::vector<std::unique_ptr<SourceWorker>> workers;
  std::vector<SourceState> last_states;
  /// Faults each source has reported so far, and when they were last said (at most once a second
  /// per source, so a sender spraying garbage does not flood the event log).
  std::vector<std::int64_t> faults_said;
  std::vector<double> faults_said_at_s;
  std::mutex wake_mutex;
  std::condition_variable wake;
  std::atomic<std::uint64_t> wake_count{0};
  std::unique_ptr<StreamMatcher> matcher;
  std::vector<std::unique_ptr<Module>> modules;
  world::WorldState world;     ///< report 001 §2's V1-V29: the modules write it, the primitives read it
  EntrySources entry_sources;  ///< per world entry: its sensors and why it is invalid
  std::map<std::string, double> thresholds;
  mutable std::mutex thresholds_mutex;
  std::unique_ptr<Publisher> publisher;
  std::unique_ptr<ControlServer> control;
  std::unique_ptr<Recorder> recorder;
  std::int64_t recording_lost_said = 0;  ///< frames failed + dropped already said in an event
  double recording_said_at_s = -1e300;
  std::ofstream trajectory, events_log;
  std::ofstream dream_log;    ///< "primitive_layout": "dream": DREAM's sensoryInterpretationLogger lines
  double logs_flushed_s = 0;  ///< monotonic; a SIGKILL loses at most a second of the CSV logs
  /// people.csv: every tracked person's joints per frame set (body::TrajectoryLogWriter, upper body,
  /// body_id = the person's id), for per-person posture, zones and time (rigsense.rig.write_report).
  std::unique_ptr<body::TrajectoryLogWriter> people_log;
  double people_logged_at_s = -1e300;
  std::atomic<bool> paused{false}, shutdown_requested{false}, started{false}, finished{false};
  double start_wall_s = 0, start_monotonic_s = 0;
  std::int64_t sets_since_detection = 1 << 30;

  // Shared with the control thread (status) under status_mutex.
  mutable std::mutex status_mutex;
  std::int64_t frame_sets = 0, detection_sets = 0;
  LatencyHistogram latencies_ms;  ///< the whole run's, in constant memory
  std::vector<double> recent_latencies_ms;
  /// Per module: its time per frame set (what bounds the rig; status.json "module_ms").
  struct ModuleCost {
    std::int64_t calls = 0;
    double total_ms = 0;
    std::vector<double> recent_ms;  ///< the last 1000, for the median and p95
    void add(double ms) {
      ++calls;
      total_ms += ms;
      if (recent_ms.size() == 1000) recent_ms.erase(recent_ms.begin());
      recent_ms.push_back(ms);
    }
  };
  std::map<std::string, ModuleCost> module_costs;
  std::map<std::string, std::int64_t> processed;  ///< frames per stream that reached a published set
  std::map<std::string, std::pair<double, double>> processed_span;  ///< first/last publish wall time
  std::vector<std::string> events;
  std::map<std::string, std::string> module_status;
  std::vector<NodeState> nodes;  ///< fuse mode
  std::vector<std::string> last_fused_nodes;
  std::thread probe_thread;
  std::atomic<bool> stop_probes{false};
  std::unique_ptr<Subscriber> node_subscriber;
  double last_fused_time_s = -1e300;
  std::optional<PeopleStage> people_stage;                 ///< fuse mode: people across the nodes
  std::map<std::string, std::string> fused_people_status;  ///< its status, under status_mutex
  std::vector<std::string> pending_events;  ///< said under status_mutex, logged after it is released
  std::string publish_endpoint, control_endpoint;
  std::vector<std::string> session_issues;  ///< what the replayed folders' readers skipped
  /// The preview stream (preview.hpp): when it is next due (monotonic) and what it has cost the
  /// pipeline thread (status.json "preview"; its fields under status_mutex).
  std::map<std::string, double> preview_due_s;  ///< by sensor id, and the scene's topic
  struct PreviewCost {
    std::int64_t scenes = 0, images = 0, bytes = 0;
    double encode_ms = 0, scene_ms = 0;
  } preview_cost;

  double node_clock() const { return wall_time_s() + config.simulated_clock_offset_s; }

  void event(const std::string& text) {
    const double t = wall_time_s() - start_wall_s;
    {
      std::lock_guard<std::mutex> lock(status_mutex);
      events.push_back(text);
    }
    if (events_log.is_open()) {
      events_log << json{{"t_s", t}, {"wall_s", wall_time_s()}, {"event", text}}.dump(
                        -1, ' ', false, json::error_handler_t::replace)
                 << '\n';
      events_log.flush();
    }
  }

  /// A previous run's outputs are not replaced (a second run into one folder once deleted the
  /// first's primitives.jsonl): they move to output/previous/<UTC time>/, and the move is said in
  /// an event; overwrite_output replaces them instead. A restarted node keeps working as before.
  /// Returns where they went ("" when there was nothing to keep).
  std::string keep_a_previous_run() const {
    static const char* const kOutputs[] = {"primitives.jsonl", "events.jsonl", "status.json",
                                           "trajectory.csv",   "people.csv",   "dream_log.csv"};
    const fs::path out(config.output_dir);
    std::vector<fs::path> previous;
    for (const char* name : kOutputs) {
      if (fs::exists(out / name)) previous.push_back(out / name);
    }
    if (previous.empty() || config.overwrite_output) return "";
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &utc);
    fs::path kept = out / "previous" / stamp;
    for (int n = 2; fs::exists(kept); ++n)
      kept = out / "previous" / (std::string(stamp) + "-" + std::to_string(n));
    fs::create_directories(kept);
    for (const auto& file : previous) fs::rename(file, kept / file.filename());
    return kept.string();
  }

  /// The streams a session holds for one sensor. A replay source declares exactly these to the
  /// matcher: a declared stream that never delivers would hold every frame set for max_wait_s
  /// (it did: 100 ms of latency per set at recorded speed, 2 s flat out).
  static std::vector<std::string> recorded_streams(const Session& session, const std::string& sensor_id) {
    std::vector<std::string> out;
    for (const auto& stream : session.streams) {
      if (stream.sensor == sensor_id && stream.kind != StreamKind::log) out.push_back(to_string(stream.kind));
    }
    return out;
  }

  void prepare_sources() {
    // Each replay folder is read once here, as ReplaySource reads it (the default options), for
    // the rig, the "*" expansion and the recorded streams. What its reader skipped (a cut-off last
    // line, a missing frame file) is said then, once per folder, in the events and the summary:
    // the replay itself goes on up to the cut.
    std::map<std::string, Session> sessions;
    const auto session_at = [&](const std::string& uri) -> const Session& {
      auto it = sessions.find(uri);
      if (it == sessions.end()) {
        it = sessions.emplace(uri, open_session(uri)).first;
        for (const SessionIssue& issue : it->second.issues) {
          session_issues.push_back(issue.to_string());
          event("replay session issue: " + issue.to_string());
        }
      }
      return it->second;
    };
    for (const SourceConfig& s : config.sources) {
      if (s.kind != "replay") continue;
      if (rig.sensors.empty()) {
        rig = session_at(s.uri).rig;
        continue;
      }
      try {
        session_at(s.uri);
      } catch (const std::exception&) {
        // a folder that does not open is the replay source's failure, reported when it opens
      }
    }
    if (!config.rig_file.empty()) rig = geometry::load_rig(config.rig_file);
    for (const SourceConfig& s : config.sources) {
      if (s.kind == "replay" && s.id == "*") {
        const Session& session = session_at(s.uri);
        double origin = std::numeric_limits<double>::infinity();
        for (const auto& stream : session.streams) {
          if (!stream.frames.empty()) origin = std::min(origin, stream.frames.front().timestamp_s);
          if (!stream.skeletons.empty()) origin = std::min(origin, stream.skeletons.front().timestamp_s);
          if (stream.audio) origin = std::min(origin, stream.audio->start_timestamp_s);
        }
        for (const auto& sensor : session.rig.sensors) {
          SourceConfig one = s;
          one.id = sensor.id;
          one.replay_origin_s = origin;
          one.streams = recorded_streams(session, sensor.id);
          if (!one.streams.empty()) sources.push_back(one);
        }
      } else if (s.kind == "replay" && s.streams.empty()) {
        SourceConfig one = s;
        one.streams = recorded_streams(session_at(s.uri), s.id);
        sources.push_back(one);
      } else {
        sources.push_back(s);
      }
    }
    for (SourceConfig& s : sources) {
      bool known = false;
      for (const auto& sensor : rig.sensors) known |= sensor.id == s.id;
      if (!known) rig.sensors.push_back(nominal_sensor(s));
      if (s.kind == "synthetic") {
        s.world_from_sensor = rig.sensor(s.id).world_from_sensor;
        if (config.mode == "node" && s.clock_offset_s == 0)
          s.clock_offset_s = config.simulated_clock_offset_s;
      }
      s.check();
    }
  }

  void start() {
    start_wall_s = wall_time_s();
    start_monotonic_s = monotonic_time_s();
    thresholds = config.thresholds;
    std::string kept_previous_run;
    if (!config.output_dir.empty()) {
      fs::create_directories(config.output_dir);
      kept_previous_run = keep_a_previous_run();
      config.publish.jsonl_log = (fs::path(config.output_dir) / "primitives.jsonl").string();
      fs::remove(config.publish.jsonl_log);
      events_log.open(fs::path(config.output_dir) / "events.jsonl", std::ios::trunc);
      if (config.primitive_layout == "dream" && config.mode != "node")
        dream_log.open(fs::path(config.output_dir) / "dream_log.csv", std::ios::trunc);
      if (config.mode != "node") {
        trajectory.open(fs::path(config.output_dir) / "trajectory.csv", std::ios::trunc);
        // Thesis §VI.B: timestamp and the world position of the tracked joints, here the head and the
        // shoulder centre (the thesis logs 21 joints of a Kinect v2; the seed's upper body has 10).
        trajectory << "timestamp_s,head_x_m,head_y_m,head_z_m,shoulder_centre_x_m,shoulder_centre_y_m,"
                      "shoulder_centre_z_m"
                   << std::endl;  // the header on disk at once, the rows at least once a second
        people_log = std::make_unique<body::TrajectoryLogWriter>(
            (fs::path(config.output_dir) / "people.csv").string(), body::JointSet::upper_body);
      }
    }
    publisher = std::make_unique<Publisher>(config.publish);
    publish_endpoint = publisher->endpoint();
    // The fuser's nodes and subscriber exist before the control server can ask for status.
    if (config.mode == "fuse") start_fuser();
    control = std::make_unique<ControlServer>(
        config.control, [this](const std::string& request) { return handle(request); },
        [this] { return node_clock(); });
    control_endpoint = control->endpoint();
    if (config.mode != "fuse") {
      prepare_sources();
      for (const auto& name : config.modules) modules.push_back(make_module(name));
      // The models load now, before the sensors start: a live sensor's frames would be dropped
      // while the first set waited for them (DREAM scale: the first 0.24 s of sets).
      std::map<std::string, double> thresholds_at_start;
      {
        std::lock_guard<std::mutex> lock(thresholds_mutex);  // the control server is up already
        thresholds_at_start = thresholds;
      }
      ModuleContext context = module_context(thresholds_at_start);
      for (auto& m : modules) m->prepare(context);
      // Every replay thread plays the session's origin at one moment, set once the models are
      // loaded (set before, the first 0.3 s of a DREAM-scale session came at once and was dropped)
      // and with room for the threads to open their sessions (0.07-0.13 s for 10 s at DREAM scale).
      const double replay_start = monotonic_time_s() + 0.3;
      for (SourceConfig& s : sources)
        if (s.kind == "replay" && s.replay_start_monotonic_s == 0) s.replay_start_monotonic_s = replay_start;
      MatcherOptions matcher_options = config.matcher;
      // A source read flat out (realtime false: replay, synthetic, files) is paced by the CPU, not a
      // clock, so its frames can trail the lead by seconds on a loaded or sanitized build: the
      // matcher waits for such a stream as long as it keeps delivering (wait_while_streaming).
      bool flat_out = false;
      for (const auto& s : sources) flat_out |= !s.realtime;
      if (flat_out) {
        matcher_options.max_wait_s = std::max(matcher_options.max_wait_s, 2.0);
        matcher_options.wait_while_streaming = true;
      }
      matcher = std::make_unique<StreamMatcher>(matcher_options);
      if (!config.record_dir.empty()) recorder = std::make_unique<Recorder>(config.record_dir, rig);
      for (const auto& s : sources) {
        workers.push_back(std::make_unique<SourceWorker>(make_source(s), s.worker, [this] {
          wake_count.fetch_add(1);
          wake.notify_one();
        }));
        last_states.push_back(SourceState::idle);
        faults_said.push_back(0);
        faults_said_at_s.push_back(-1e300);
        for (const char* stream : {"colour", "depth", "audio", "skeleton"}) {
          if (has_stream(s, stream) && s.kind != "video")
            matcher->add_stream(s.id + "/" + stream, std::string(stream) == "colour");
        }
        if (s.kind == "video") matcher->add_stream(s.id + "/colour", true);
      }
      for (auto& w : workers) w->start();
    }
    for (const auto& [what, bind] :
         {std::pair<const char*, const EndpointOptions*>{"publish", &config.publish.bind},
          {"control", &config.control}}) {
      if (bind->curve.enabled() && bind->curve.allowed_clients.empty() &&
          !is_loopback_endpoint(bind->endpoint))
        event(std::string("WARNING: ") + what +
              " uses CURVE without curve.allowed_clients: any client that " +
              "knows the server's public key is served");
      if (bind->remote_plaintext())
        event(std::string("WARNING: ") + what + " binds " + bind->endpoint +
              " in plain text (allow_plaintext): anyone on that network can read" +
              (std::string(what) == "control" ? " and command the rig" : " every message"));
    }
    if (!kept_previous_run.empty())
      event("the previous run's outputs in this folder moved to " + kept_previous_run);
    if (recorder) {
      // replays are not recorded again (their session is on disk): say so rather than leave a
      // session folder with a manifest and nothing in it
      std::string replayed;
      for (const auto& s : sources)
        if (s.kind == "replay") replayed += (replayed.empty() ? "" : ", ") + s.id;
      const bool only_replays = std::all_of(sources.begin(), sources.end(),
                                            [](const SourceConfig& s) { return s.kind == "replay"; });
      if (!replayed.empty())
        event("record: " + replayed + " not recorded (a replay's session is on disk already)" +
              (only_replays ? "; nothing to record" : ""));
    }
    event("started in " + config.mode + " mode; publishing on " + publish_endpoint + ", control on " +
          control_endpoint);
    started = true;
  }

  std::string handle(const std::string& request) {
    const json j = json::parse(request);
    const std::string cmd = j.is_object() ? j.value("cmd", "") : (j.is_string() ? j.get<std::string>() : "");
    if (cmd == "status") return status_json();
    if (cmd == "start") {
      paused = false;
      event("publishing resumed (control)");
      return json{{"ok", true}, {"paused", false}}.dump();
    }
    if (cmd == "stop") {
      paused = true;
      event("publishing paused (control)");
      return json{{"ok", true}, {"paused", true}}.dump();
    }
    if (cmd == "set_threshold") {
      if (!j.is_object() || !j.contains("name") || !j["name"].is_string() || !j.contains("value") ||
          !j["value"].is_number()) {
        return json{{"ok", false}, {"error", "set_threshold needs a string name and a numeric value"}}.dump();
      }
      const std::string name = j["name"].get<std::string>();
      const double value = j["value"].get<double>();
      try {
        check_threshold(name, value, "set_threshold");
      } catch (const InvalidArgument& e) {
        return json{{"ok", false}, {"error", e.what()}}.dump();
      }
      std::lock_guard<std::mutex> lock(thresholds_mutex);
      thresholds[name] = value;
      event("threshold " + name + " set to " + std::to_string(value) + " (control)");
      return json{{"ok", true}, {"thresholds", thresholds}}.dump();
    }
    if (cmd == "shutdown") {
      shutdown_requested = true;
      wake.notify_one();
      return json{{"ok", true}}.dump();
    }
    return json{{"ok", false},
                {"error", "unknown cmd '" + cmd + "' (status, start, stop, set_threshold, time, shutdown)"}}
        .dump();
  }

  // --- run and node modes -------------------------------------------------------------------
  /// A recording that loses frames says so at once (at most once a second), not at exit.
  void watch_recorder(bool at_exit = false) {
    if (!recorder) return;
    const std::int64_t lost = recorder->failed() + std::int64_t(recorder->dropped());
    if (lost <= recording_lost_said || (!at_exit && monotonic_time_s() - recording_said_at_s < 1.0)) return;
    recording_lost_said = lost;
    recording_said_at_s = monotonic_time_s();
    event(
        "record: " + std::to_string(recorder->failed()) + " frames not written (" + recorder->last_error() +
        "), " + std::to_string(recorder->dropped()) +
        " dropped (the disk slower than the sensors); recording goes on with the next frame the disk takes");
  }

  void watch_sources() {
    watch_recorder();
    for (std::size_t i = 0; i < workers.size(); ++i) {
      const SourceStats stats = workers[i]->stats();
      if (stats.state != last_states[i]) {
        std::string text = stats.id + " (" + stats.kind + "): " + source_state_name(last_states[i]) + " -> " +
                           source_state_name(stats.state);
        if (!stats.last_error.empty()) text += ": " + stats.last_error;
        event(text);
        last_states[i] = stats.state;
      }
      std::int64_t faults = 0;
      for (const auto& [kind, n] : stats.faults) faults += n;
      if (faults > faults_said[i] && monotonic_time_s() - faults_said_at_s[i] >= 1.0) {
        std::string text = stats.id + " (" + stats.kind + "): input it could not use:";
        for (const auto& [kind, n] : stats.faults) text += " " + std::to_string(n) + " " + kind;
        event(text + "; latest: " + stats.last_fault);
        faults_said[i] = faults;
        faults_said_at_s[i] = monotonic_time_s();
      }
      // A source that has stopped producing may still have frames in its queue (backpressure
      // holds them there, or they came after this turn's drain): its streams are waited for until
      // the queue is empty. The state is read first: a source queues its last frame before it
      // says it has ended, so an empty queue after "ended" means every frame reached the matcher.
      // idle: started but its thread has not opened the device yet; it will produce (at start-up
      // a fast camera must not outrun a slower sensor that has not said "connecting" yet).
      const bool producing = stats.state == SourceState::idle || stats.state == SourceState::running ||
                             stats.state == SourceState::connecting;
      const bool alive = producing || workers[i]->queue().size() > 0;
      for (const char* stream : {"colour", "depth", "audio", "skeleton"}) {
        matcher->set_alive(stats.id + "/" + stream, alive);
      }
    }
  }

  bool sensor_healthy(const std::string& id, std::string& why) const {
    for (const auto& w : workers) {
      if (w->id() != id) continue;
      const auto stats = w->stats();
      if (stats.state == SourceState::running || stats.state == SourceState::ended) return true;
      why = id + " " + source_state_name(stats.state) +
            (stats.last_error.empty() ? "" : ": " + stats.last_error);
      return false;
    }
    return true;  // not one of ours (fuser: nodes report their own)
  }

  /// What the modules see of the config and the world, with `thresholds` as they are now.
  ModuleContext module_context(std::map<std::string, double>& thresholds_now) {
    return ModuleContext{rig,
                         world,
                         entry_sources,
                         thresholds_now,
                         config.world_up,
                         config.pupil_distance_m,
                         config.speech_dictionary,
                         config.identity_model,
                         config.expression_model,
                         config.voice_model,
                         config.pupil_refiner_model,
                         config.landmark_model,
                         config.gaze_calibration.value_or(face::GazeAngleParameters{}),
                         config.multi_view_head_pose,
                         config.people,
                         config.body_pose};
  }

  void process(const FrameSet& set) {
    const bool detection = sets_since_detection >= config.detection_every ||
                           std::any_of(modules.begin(), modules.end(), [&](const auto& m) {
                             return m->tracking_confidence() < config.tracking_confidence_min;
                           });
    sets_since_detection = detection ? 1 : sets_since_detection + 1;
    std::map<std::string, double> thresholds_now;
    {
      std::lock_guard<std::mutex> lock(thresholds_mutex);
      thresholds_now = thresholds;
    }
    ModuleContext context = module_context(thresholds_now);
    context.before_set = world.snapshot();
    std::map<std::string, std::string> statuses;
    std::vector<std::pair<std::string, double>> module_times_ms;
    // One lane: every module in the config's order. Two (parallel_modules): the face modules on a
    // thread of their own, the rest here, each in the config's order.
    auto run_lane = [&](std::optional<bool> face_lane, std::vector<std::pair<std::string, double>>& times,
                        std::map<std::string, std::string>& lane_statuses) {
      for (auto& m : modules) {
        if (face_lane && is_face_module(m->name()) != *face_lane) continue;
        const double started_s = monotonic_time_s();
        m->process(set, detection, context);
        times.emplace_back(m->name(), (monotonic_time_s() - started_s) * 1e3);
        for (auto& [k, v] : m->status()) lane_statuses[k] = v;
      }
    };
    if (config.parallel_modules) {
      std::vector<std::pair<std::string, double>> face_times;
      std::map<std::string, std::string> face_statuses;
      auto faces = std::async(std::launch::async, [&] { run_lane(true, face_times, face_statuses); });
      std::exception_ptr failed;
      try {
        run_lane(false, module_times_ms, statuses);
      } catch (...) {
        failed = std::current_exception();
      }
      faces.get();  // waits; rethrows the face lane's failure
      if (failed) std::rethrow_exception(failed);
      module_times_ms.insert(module_times_ms.begin(), face_times.begin(), face_times.end());
      for (auto& [k, v] : statuses) face_statuses[k] = v;
      statuses = std::move(face_statuses);
    } else {
      run_lane(std::nullopt, module_times_ms, statuses);
    }
    if (config.mode == "node") {
      publish_node_results(set);
    } else {
      publish_primitives(set.timestamp_s, set.frame_in_host_s, "runner");
    }
    publish_preview_if_due(set);
    std::lock_guard<std::mutex> lock(status_mutex);
    for (const auto& [name, ms] : module_times_ms) module_costs[name].add(ms);
    ++frame_sets;
    detection_sets += detection ? 1 : 0;
    module_status = statuses;
    const double now = wall_time_s();
    for (const auto& [key, frame] : set.frames) {
      ++processed[key];
      auto& span = processed_span[key];
      if (span.first == 0) span.first = now;
      span.second = now;
    }
  }

  void record_latency(double latency_ms) {
    std::lock_guard<std::mutex> lock(status_mutex);
    latencies_ms.add(latency_ms);
    recent_latencies_ms.push_back(latency_ms);
    if (recent_latencies_ms.size() > 300) recent_latencies_ms.erase(recent_latencies_ms.begin());
  }

  PublishedPrimitiveArguments primitive_arguments() {
    PublishedPrimitiveArguments arguments;
    arguments.options.up_in_world = config.world_up;
    if (config.dream.gaze_radius_m) arguments.options.mutual_gaze_radius_m = *config.dream.gaze_radius_m;
    std::lock_guard<std::mutex> lock(thresholds_mutex);
    // sound_level: linear RMS re full scale (the seed's /threshold:i), 0.01 unless set.
    arguments.sound_threshold_db =
        20 * std::log10(std::max(threshold_or(thresholds, "sound_level", 0.01), 1e-12));
    return arguments;
  }

  /// One message per primitive from one world snapshot: the result's vector, state 1 only when it
  /// succeeded, is fresh, and every sensor behind its inputs is healthy.
  Message message_for(const EvaluatedPrimitive& p, double timestamp_s, const std::string& topic,
                      const std::string& source) {
    Message m;
    m.topic = topic;
    m.function = p.function;
    m.timestamp_s = timestamp_s;
    m.source = source;
    m.vector = p.vector;
    m.text = p.text;
    m.state = p.success ? 1 : 0;
    m.note = p.note;
    bool written = false;
    for (const auto& input : p.inputs) {
      const auto origin = entry_sources.get(input);
      if (!origin) continue;
      written = true;
      if (m.note.empty()) m.note = origin->note;  // why it failed, or what a module adds (a probability)
      for (const auto& sensor : origin->sensors) {
        std::string why;
        if (!sensor.empty() && !sensor_healthy(sensor, why)) m.state = 0, m.note = why;
      }
    }
    if (!written) {
      std::string inputs;
      for (const auto& input : p.inputs) inputs += (inputs.empty() ? "" : ", ") + input;
      m.note = "no module writes " + inputs + " (kernel not wired)";
    }
    if (m.state && timestamp_s - p.timestamp_s > config.stale_after_s) {
      m.state = 0;
      m.note = "stale: last result " + std::to_string(timestamp_s - p.timestamp_s) + " s old";
    }
    return m;
  }

  /// /rigsense/people:o (beyond the 25 primitives): everyone tracked (V30), [N, then per person
  /// id, is_child (0/1), head x, y, z, shoulder centre x, y, z, unseen_s], metres, world frame;
  /// unseen_s is 0 for a person seen now, else how long ago a sensor last saw it (a hidden child,
  /// kept where it was last seen).
  Message people_message(const world::WorldSnapshot& snapshot, double timestamp_s,
                         const std::string& source) {
    Message m;
    m.topic = "/rigsense/people:o";
    m.function = "people";
    m.timestamp_s = timestamp_s;
    m.source = source;
    const auto& people = snapshot.people;
    const bool fresh = people.valid && std::abs(people.timestamp_s - timestamp_s) <= config.stale_after_s;
    m.state = fresh ? 1 : 0;
    if (!fresh) {
      const auto origin = entry_sources.get("people");
      m.note = origin && !origin->note.empty() ? origin->note : "no person tracked";
      m.vector = {0};
      return m;
    }
    m.vector = {double(people.value.size())};
    for (const auto& p : people.value) {
      // one value at a time: insert of a braced list draws GCC 12's false -Wstringop-overflow
      m.vector.push_back(double(p.id));
      m.vector.push_back(p.is_child ? 1.0 : 0.0);
      for (const world::Joint j : {world::Joint::head, world::Joint::shoulder_centre}) {
        for (int c = 0; c < 3; ++c) m.vector.push_back(p.skeleton_in_world[j](c));
      }
      m.vector.push_back(p.unseen_s);
    }
    return m;
  }

  void publish_primitives(double timestamp_s, double frame_in_wall_s, const std::string& source) {
    if (paused) return;
    // V16 is where the config places the robot: a fixed point, refreshed so it never goes stale.
    if (config.robot_head_in_world) {
      world.set_robot_head(timestamp_s, *config.robot_head_in_world);
      entry_sources.set("robot_head", {});
    } else if (!entry_sources.get("robot_head")) {
      entry_sources.set("robot_head", {}, "no robot_head in the config");
    }
    const auto snapshot = world.snapshot();
    const auto evaluated = evaluate_primitives(*snapshot, primitive_arguments());
    std::vector<Message> messages;
    std::size_t k = 0;
    for (const auto& p : kPrimitiveTopics)
      messages.push_back(message_for(evaluated[k++], timestamp_s, std::string(p.topic), source));
    messages.push_back(message_for(evaluated.back(), timestamp_s, "/cameraSelection/camID:o", source));
    if (config.primitive_layout == "dream")
      messages = dream_messages(evaluated, messages, *snapshot, config.dream_layout);
    for (Message& m : messages) {
      m.latency_s = wall_time_s() - frame_in_wall_s;
      if (dream_log.is_open()) dream_log << dream_log_line(m, wall_time_s()) << '\n';
      publisher->publish(std::move(m));
    }
    Message people = people_message(*snapshot, timestamp_s, source);
    people.latency_s = wall_time_s() - frame_in_wall_s;
    publisher->publish(std::move(people));
    record_latency((wall_time_s() - frame_in_wall_s) * 1e3);
    write_trajectory(*snapshot, timestamp_s);
  }

  /// The live view's thumbnails and scene, each sensor's and the scene's at most preview.fps times
  /// a second of wall time (a flat-out replay does not encode more), on this thread: the frames
  /// are the set's own, and the cost shows in status.json beside the modules'. Each has its own
  /// due time because a set need not hold every sensor (an audio-led set holds no image).
  void publish_preview_if_due(const FrameSet& set) {
    if (!config.preview.enabled || paused) return;
    const double period_s = 1.0 / config.preview.fps;
    // Due again one period after now, not after the previous due time: a pipeline that stalled
    // does not catch up with a burst of encodes.
    const auto due = [&](double& due_s) {
      const double now_s = monotonic_time_s();
      if (now_s < due_s) return false;
      due_s = now_s + period_s;
      return true;
    };
    std::int64_t images = 0, bytes = 0;
    double encode_ms = 0;
    for (const auto& [key, frame] : set.frames) {
      if (frame.stream != StreamKind::colour || frame.image.empty()) continue;
      if (!due(preview_due_s[frame.sensor_id])) continue;
      const double started_s = monotonic_time_s();
      PreviewImage image;
      try {
        image = preview_image(frame.image, config.preview.max_width, config.preview.jpeg_quality);
      } catch (const InvalidArgument&) {
        continue;  // an image of another type (a corrupt frame's placeholder): no thumbnail this time
      }
      const double ms = (monotonic_time_s() - started_s) * 1e3;
      const std::string header = preview_header_json(frame.sensor_id, frame.capture_time_s,
                                                     frame.image.size(), image, ms, frame.corrupt);
      publisher->publish_preview(kPreviewTopicPrefix + frame.sensor_id, header, &image.jpeg);
      bytes += std::int64_t(header.size() + image.jpeg.size());
      encode_ms += ms;
      ++images;
    }
    double scene_ms = 0;
    const bool scene_due = due(preview_due_s[kPreviewSceneTopic]);
    if (scene_due) {
      const double started_s = monotonic_time_s();
      const std::string scene = scene_json(*world.snapshot(), rig, set.timestamp_s, config.stale_after_s);
      publisher->publish_preview(kPreviewSceneTopic, scene);
      scene_ms = (monotonic_time_s() - started_s) * 1e3;
      bytes += std::int64_t(scene.size());
    }
    std::lock_guard<std::mutex> lock(status_mutex);
    preview_cost.scenes += scene_due ? 1 : 0;
    preview_cost.images += images;
    preview_cost.bytes += bytes;
    preview_cost.encode_ms += encode_ms;
    preview_cost.scene_ms += scene_ms;
  }

  void write_trajectory(const world::WorldSnapshot& snapshot, double timestamp_s) {
    if (people_log && snapshot.people.valid && snapshot.people.timestamp_s == timestamp_s &&
        timestamp_s > people_logged_at_s) {
      people_logged_at_s = timestamp_s;
      for (const auto& person : snapshot.people.value) {
        if (person.unseen_s > 0) continue;  // hidden now: its last joints are no new sample
        body::Skeleton s = to_body_skeleton(person.skeleton_in_world, timestamp_s);
        s.body_id = person.id;
        people_log->write(s);
      }
    }
    if (!trajectory.is_open()) return;
    const auto& skeleton = snapshot.skeleton;
    if (!skeleton.valid || !skeleton.value.tracked || skeleton.timestamp_s != timestamp_s) return;
    const Eigen::Vector3d head = skeleton.value[world::Joint::head];
    const Eigen::Vector3d shoulders = skeleton.value[world::Joint::shoulder_centre];
    trajectory << std::setprecision(12) << timestamp_s << ',' << std::setprecision(6) << head.x() << ','
               << head.y() << ',' << head.z() << ',' << shoulders.x() << ',' << shoulders.y() << ','
               << shoulders.z() << '\n';
  }

  /// trajectory.csv and dream_log.csv at least once a second: a SIGKILL loses at most that.
  void flush_logs_if_due() {
    if (monotonic_time_s() - logs_flushed_s < 1.0) return;
    if (trajectory.is_open()) trajectory.flush();
    if (dream_log.is_open()) dream_log.flush();
    logs_flushed_s = monotonic_time_s();
  }

  void publish_node_results(const FrameSet& set) {
    if (paused) return;
    const auto snapshot = world.snapshot();
    const auto evaluated = evaluate_primitives(*snapshot, primitive_arguments());
    for (const char* what : {"skeleton", "faces"}) {
      const std::string function = std::string(what) == "skeleton" ? "getBodyPose" : "getFaces";
      const auto p = std::find_if(evaluated.begin(), evaluated.end(),
                                  [&](const EvaluatedPrimitive& e) { return e.function == function; });
      const auto& entry = std::string(what) == "skeleton" ? snapshot->skeleton.timestamp_s
                                                          : snapshot->faces_in_world.timestamp_s;
      if (p == evaluated.end() || entry != set.timestamp_s) continue;  // nothing new in this set
      // The node's clock (live capture time): the fuser moves it onto its own.
      Message m = message_for(*p, entry, node_topic(config.node_id, what), config.node_id);
      m.function = what;
      m.latency_s = wall_time_s() - set.frame_in_host_s;
      publisher->publish(std::move(m));
    }
    // Everyone this node tracks, so the fuser can track people across nodes (node_people.hpp);
    // an instant when nobody is seen goes out too (state 0), so a person who left is not kept.
    if (snapshot->people.timestamp_s == set.timestamp_s) {
      Message m;
      m.topic = node_topic(config.node_id, "people");
      m.function = "people";
      m.timestamp_s = set.timestamp_s;
      m.source = config.node_id;
      m.state = snapshot->people.valid ? 1 : 0;
      m.vector =
          encode_node_people(snapshot->people.valid ? snapshot->people.value : std::vector<world::Person>{});
      m.latency_s = wall_time_s() - set.frame_in_host_s;
      publisher->publish(std::move(m));
    }
    record_latency((wall_time_s() - set.frame_in_host_s) * 1e3);
  }

  bool all_sources_done() const {
    return std::all_of(workers.begin(), workers.end(), [](const auto& w) { return w->finished(); });
  }

  void run_sources(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& on_status) {
    double next_status = monotonic_time_s() + 1.0;
    std::uint64_t seen = 0;
    while (!stop && !shutdown_requested) {
      {
        std::unique_lock<std::mutex> lock(wake_mutex);
        wake.wait_for(lock, std::chrono::milliseconds(20),
                      [&] { return wake_count.load() != seen || shutdown_requested; });
      }
      seen = wake_count.load();
      const double now = monotonic_time_s();
      for (auto& w : workers) {
        // Backpressure: a sensor far ahead of the lead waits in its own queue (under `block`,
        // its thread waits too) instead of overflowing the matcher.
        while (matcher->buffered(w->id()) + 4 < matcher->max_buffered()) {
          auto frame = w->queue().pop();
          if (!frame) break;
          if (recorder && !frame->corrupt) {
            for (const auto& s : sources) {
              if (s.id == frame->sensor_id && s.kind != "replay") recorder->add(*frame);
            }
          }
          matcher->push(std::move(*frame), now);
        }
      }
      watch_sources();
      for (const FrameSet& set : matcher->pop_ready(monotonic_time_s())) process(set);
      if (all_sources_done()) {
        for (auto& w : workers) {
          while (auto frame = w->queue().pop()) matcher->push(std::move(*frame), now);
        }
        for (const FrameSet& set : matcher->flush()) process(set);
        event("every source has ended");
        break;
      }
      if (duration_reached()) break;
      report_status_every_second(on_status, next_status);
    }
    note_why_stopped(stop);
  }

  // --- what both loops (run/node and fuse) do at the end of each turn ------------------------
  bool duration_reached() {
    if (config.duration_s <= 0 || wall_time_s() - start_wall_s < config.duration_s) return false;
    event("duration reached");
    return true;
  }
  void report_status_every_second(const std::function<void(const std::string&)>& on_status,
                                  double& next_status) {
    if (publisher) publisher->flush_if_due();  // every turn of either loop: the logs are never > 1 s behind
    flush_logs_if_due();
    if (!on_status || monotonic_time_s() < next_status) return;
    on_status(status_line());
    next_status += 1.0;
  }
  void note_why_stopped(const std::atomic<bool>& stop) {
    if (stop) event("stop requested (signal)");
    if (shutdown_requested) event("shutdown requested (control)");
  }

  // --- fuse mode ----------------------------------------------------------------------------
  void start_fuser() {
    std::vector<std::string> endpoints;
    for (const auto& n : config.nodes) {
      NodeState state;
      state.endpoints = n;
      nodes.push_back(state);
      endpoints.push_back(n.publish);
    }
    // A node sends about 100 messages a second; 3000 queued is seconds of backlog at most.
    node_subscriber = std::make_unique<Subscriber>(endpoints, std::vector<std::string>{"/rigsense/node/"},
                                                   config.node_curve, 3000);
    probe_thread = std::thread([this] {
      while (!stop_probes) {
        for (std::size_t i = 0; i < nodes.size() && !stop_probes; ++i) {
          double t0, t1, t2, t3;
          const bool ok =
              probe_clock(config.nodes[i].control, wall_time_s, 0.3, t0, t1, t2, t3, config.node_curve);
          std::lock_guard<std::mutex> lock(status_mutex);
          if (ok) {
            nodes[i].clock.add(t0, t1, t2, t3);
          } else {
            ++nodes[i].failed_probes;
          }
        }
        const double until = monotonic_time_s() + config.clock_probe_every_s;
        while (!stop_probes && monotonic_time_s() < until)
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }

  void run_fuser(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& on_status) {
    const double period = 1.0 / config.fuse_rate_hz;
    double next_tick = monotonic_time_s() + period, next_status = monotonic_time_s() + 1.0;
    while (!stop && !shutdown_requested) {
      const double wait = std::max(0.0, next_tick - monotonic_time_s());
      if (auto m = node_subscriber->receive(wait)) {
        std::vector<std::string> said;
        std::unique_lock<std::mutex> lock(status_mutex);
        for (auto& n : nodes) {
          if (n.endpoints.id != m->source) continue;
          n.last_arrival_wall_s = wall_time_s();
          ++n.messages;
          if (stamp_refused(n, *m)) continue;
          if (m->function == "skeleton") n.skeleton = *m;
          if (m->function == "faces") n.faces = *m;
          if (m->function == "people") n.people = *m;
        }
        said.swap(pending_events);
        lock.unlock();
        for (const auto& text : said) event(text);
      }
      // A tick when one is due, whatever arrives: a steady stream of messages must not starve the
      // fusion, and a receive that returns early (a flood of bad messages) must not bring ticks
      // forward, nor push the next ones away (each early return once moved it a period later: a
      // flood then stopped the fusion for a minute). Due ticks are not made up after a stall.
      if (monotonic_time_s() < next_tick) continue;
      next_tick = std::max(next_tick + period, monotonic_time_s());
      fuse_tick();
      if (duration_reached()) break;
      report_status_every_second(on_status, next_status);
    }
    note_why_stopped(stop);
  }

  /// A node's newest result on people: its people message (this version's nodes), else its
  /// skeleton message (one person, an older node).
  static const Message* node_result(const NodeState& n) {
    if (n.people) return &*n.people;
    return n.skeleton ? &*n.skeleton : nullptr;
  }

  /// The bodies a node's result holds, as views of sensor `sensor` in the world frame.
  void add_node_views(NodeState& n, const Message& result, double local_s, int sensor,
                      std::vector<body::BodyView>& views) {
    if (result.state != 1) return;
    if (result.function != "people") {
      if (result.vector.size() != 3 * world::kJointCount) return;
      world::Skeleton skeleton;
      skeleton.tracked = true;
      for (int j = 0; j < world::kJointCount; ++j)
        skeleton.joints[std::size_t(j)] =
            Eigen::Vector3d(result.vector[std::size_t(3 * j)], result.vector[std::size_t(3 * j + 1)],
                            result.vector[std::size_t(3 * j + 2)]);
      views.push_back({sensor, to_body_skeleton(skeleton, local_s)});
      return;
    }
    try {
      for (const auto& p : decode_node_people(result.vector))
        views.push_back({sensor, to_body_skeleton(p.skeleton_in_world, local_s)});
    } catch (const InvalidArgument& e) {
      ++n.bad_messages;
      n.last_bad_message = e.what();
    }
  }

  /// Merges a node's faces into `faces_vector` ([N, x, y, z, ...]): one face per person, so a face
  /// within 0.25 m of one already listed is the same face.
  static void merge_node_faces(const NodeState& n, std::vector<double>& faces_vector) {
    if (!n.faces || n.faces->state != 1 || n.faces->vector.empty()) return;
    const auto& f = n.faces->vector;
    for (std::size_t k = 1; k + 2 < f.size(); k += 3) {
      bool duplicate = false;
      for (std::size_t q = 1; q + 2 < faces_vector.size(); q += 3) {
        duplicate |= std::hypot(f[k] - faces_vector[q], f[k + 1] - faces_vector[q + 1],
                                f[k + 2] - faces_vector[q + 2]) < 0.25;
      }
      if (duplicate) continue;
      for (std::size_t c = 0; c < 3; ++c) faces_vector.push_back(f[k + c]);
      faces_vector[0] += 1;
    }
  }

  /// A node result stamped more than kMaxFutureS ahead of the fuser's clock (a node clock that
  /// jumped, a forged message) is refused and counted: kept, it would be "the newest" for an hour
  /// and hold back every other node's results (fuse_tolerance_s from the newest). One stamped
  /// further back than the node timeout (or kMinPastS) is refused too: it would replace the node's
  /// current result with one the fuser leaves out as stale, so a node whose clock stepped back
  /// would look live and never be fused. A stamp that is not finite is refused as either. Called
  /// under status_mutex; said in an event at most once a second per node.
  static constexpr double kMaxFutureS = 2.0;
  static constexpr double kMinPastS = 2.0;
  bool stamp_refused(NodeState& n, const Message& m) {
    if (!n.clock.valid()) return false;  // not judged before the first clock probe
    const double ahead_s = n.clock.to_local(m.timestamp_s) - wall_time_s();
    const double max_past_s = std::max(kMinPastS, config.node_timeout_s);
    const bool future = !std::isfinite(ahead_s) || ahead_s > kMaxFutureS;
    if (!future && ahead_s >= -max_past_s) return false;
    std::int64_t& count = future ? n.future_messages : n.past_messages;
    ++count;
    if (wall_time_s() - n.refused_said_at_s >= 1.0) {
      n.refused_said_at_s = wall_time_s();
      pending_events.push_back("node " + n.endpoints.id + ": " + m.function + " stamped " +
                               std::to_string(std::abs(ahead_s)) + " s " + (future ? "ahead of" : "behind") +
                               " this clock, refused (" + std::to_string(count) + " so far)");
    }
    return true;
  }

  void fuse_tick() {
    std::vector<body::BodyView> views;
    std::vector<std::string> used;
    std::vector<double> faces_vector{0.0};
    double newest_local_s = -1e300, frame_in_local_s = 0;
    std::vector<std::string> transitions;
    {
      std::lock_guard<std::mutex> lock(status_mutex);
      const double now = wall_time_s();
      for (auto& n : nodes) {
        const bool live = n.messages > 0 && now - n.last_arrival_wall_s < config.node_timeout_s;
        if (live != n.live) {
          transitions.push_back(
              "node " + n.endpoints.id +
              (live ? " live" : " lost (silent for " + std::to_string(config.node_timeout_s) + " s)"));
          n.live = live;
        }
        const Message* result = node_result(n);
        if (!live || !n.clock.valid() || !result) continue;
        const double local = n.clock.to_local(result->timestamp_s);
        if (local - now <= kMaxFutureS) newest_local_s = std::max(newest_local_s, local);
      }
      for (auto& n : nodes) {
        const Message* result = node_result(n);
        if (!n.live || !n.clock.valid() || !result) continue;
        const double local = n.clock.to_local(result->timestamp_s);
        // within the tolerance of the newest, and not ahead of it (one kept from before a clock
        // estimate moved it into the future)
        if (newest_local_s - local > config.fuse_tolerance_s || local > newest_local_s) continue;
        // An older node's invalid skeleton says nothing; a people message with nobody says the
        // node looked and saw nobody.
        if (result->function != "people" && result->state != 1) continue;
        add_node_views(n, *result, local, int(used.size()), views);
        used.push_back(n.endpoints.id);
        // Latency across machines: the node's frame-in to its publish, plus its publish to ours
        // (its published_s moved onto our clock).
        const double node_part = std::isfinite(result->latency_s) ? result->latency_s : 0.0;
        frame_in_local_s = std::max(frame_in_local_s, n.clock.to_local(result->published_s) - node_part);
        merge_node_faces(n, faces_vector);
      }
    }
    for (const auto& t : transitions) event(t);
    if (used.empty()) {
      if (!transitions.empty()) {
        world.invalidate("skeleton", wall_time_s());
        world.invalidate("people", wall_time_s());
        entry_sources.set("skeleton", {}, "no live node with a skeleton");
        entry_sources.set("people", {}, "no live node with a skeleton");
        publish_primitives(wall_time_s(), wall_time_s(), "fuser");
      }
      return;
    }
    if (newest_local_s <= last_fused_time_s) return;  // nothing new since the last tick
    last_fused_time_s = newest_local_s;
    // Across nodes as across the Kinects of one machine: grouped, fused, tracked, the child told
    // apart (by the fuser's own "people" config: the nodes' person ids and children are theirs).
    if (!people_stage) people_stage.emplace(config.people, config.world_up);
    people_stage->update(newest_local_s, views, used, config.people.table_centre_in_world, {}, world,
                         entry_sources);
    std::vector<Eigen::Vector3d> faces;
    for (std::size_t q = 1; q + 2 < faces_vector.size(); q += 3)
      faces.emplace_back(faces_vector[q], faces_vector[q + 1], faces_vector[q + 2]);
    if (faces.empty()) {
      world.invalidate("faces", newest_local_s);
      entry_sources.set("faces", used, "no node sees a face");
    } else {
      world.set_faces(newest_local_s, faces);
      entry_sources.set("faces", used);
    }
    publish_primitives(newest_local_s, frame_in_local_s > 0 ? frame_in_local_s : wall_time_s(), "fuser");
    std::lock_guard<std::mutex> lock(status_mutex);
    ++frame_sets;
    last_fused_nodes = used;
    fused_people_status = people_stage->status();
  }

  // --- status -------------------------------------------------------------------------------
  std::string status_json() const {
    json j;
    j["ok"] = true;
    j["mode"] = config.mode;
    j["uptime_s"] = wall_time_s() - start_wall_s;
    j["paused"] = paused.load();
    j["publish"] = publish_endpoint;
    json sources_json = json::object(), streams_json = json::object();
    for (const auto& w : workers) {
      const auto stats = w->stats();
      // a sensor may have two sources (a Kinect's colour and depth, and its tracker's bodies)
      const std::string key = sources_json.contains(stats.id) ? stats.id + " (" + stats.kind + ")" : stats.id;
      sources_json[key] = {{"kind", stats.kind},
                           {"state", source_state_name(stats.state)},
                           {"reconnects", stats.reconnects},
                           {"last_error", stats.last_error},
                           {"faults", stats.faults},
                           {"last_fault", stats.last_fault}};
      for (const auto& [key, s] : stats.streams) {
        streams_json[key] = {
            {"fps", s.fps}, {"frames", s.frames}, {"dropped", s.dropped}, {"corrupt", s.corrupt}};
      }
    }
    j["sources"] = sources_json;
    std::lock_guard<std::mutex> lock(status_mutex);
    for (const auto& [key, count] : processed) {
      if (!streams_json.contains(key)) streams_json[key] = json::object();
      const auto& span = processed_span.at(key);
      streams_json[key]["processed"] = count;
      streams_json[key]["processed_fps"] =
          span.second > span.first ? double(count - 1) / (span.second - span.first) : 0.0;
    }
    j["streams"] = streams_json;
    j["frame_sets"] = frame_sets;
    j["detection_sets"] = detection_sets;
    j["messages"] = publisher ? publisher->published() : 0;
    j["latency_ms"] = {{"median", percentile(recent_latencies_ms, 0.5)},
                       {"p95", percentile(recent_latencies_ms, 0.95)},
                       {"median_all", latencies_ms.quantile(0.5)},
                       {"p95_all", latencies_ms.quantile(0.95)}};
    json module_ms = json::object();
    for (const auto& [name, cost] : module_costs) {
      module_ms[name] = {{"calls", cost.calls},
                         {"mean", cost.total_ms / double(std::max<std::int64_t>(1, cost.calls))},
                         {"median", percentile(cost.recent_ms, 0.5)},
                         {"p95", percentile(cost.recent_ms, 0.95)}};
    }
    j["module_ms"] = module_ms;
    if (config.preview.enabled) {
      const auto& c = preview_cost;
      const double up_s = std::max(1e-9, wall_time_s() - start_wall_s);
      j["preview"] = {{"fps", config.preview.fps},
                      {"max_width", config.preview.max_width},
                      {"scenes", c.scenes},
                      {"images", c.images},
                      {"bytes", c.bytes},  // counted here: the publisher's counters are the pipeline thread's
                      {"encode_ms_per_image", c.images ? c.encode_ms / double(c.images) : 0.0},
                      {"scene_ms_per_scene", c.scenes ? c.scene_ms / double(c.scenes) : 0.0},
                      // the share of one core the preview took from the pipeline thread
                      {"pipeline_ms_per_s", (c.encode_ms + c.scene_ms) / up_s}};
    }
    j["curve_clients_refused"] = curve_clients_refused();
    j["modules"] = module_status;
    {
      std::lock_guard<std::mutex> lock(thresholds_mutex);  // what the modules use now, set or configured
      j["thresholds"] = thresholds;
    }
    json nodes_json = json::object();
    for (const auto& n : nodes) {
      nodes_json[n.endpoints.id] = {
          {"live", n.live},
          {"messages", n.messages},
          {"last_message_age_s",
           n.messages > 0 ? json(wall_time_s() - n.last_arrival_wall_s) : json(nullptr)},
          {"clock_offset_s", n.clock.valid() ? json(n.clock.offset_s()) : json(nullptr)},
          {"clock_uncertainty_s", n.clock.valid() ? json(n.clock.uncertainty_s()) : json(nullptr)},
          {"failed_probes", n.failed_probes},
          {"bad_messages", n.bad_messages},
          {"future_messages", n.future_messages},
          {"past_messages", n.past_messages}};
      if (!n.last_bad_message.empty()) nodes_json[n.endpoints.id]["last_bad_message"] = n.last_bad_message;
    }
    if (!nodes.empty()) {
      j["nodes"] = nodes_json;
      // Node messages that did not parse (no node to blame: the source is inside the payload).
      j["malformed_node_messages"] = node_subscriber ? node_subscriber->malformed() : 0;
      j["last_fused_nodes"] = last_fused_nodes;
      j["people"] = fused_people_status;
    }
    j["events"] = events.size() > 20 ? std::vector<std::string>(events.end() - 20, events.end()) : events;
    if (matcher) j["unmatched_frames"] = matcher->unmatched();
    if (recorder) {
      j["recording"] = {{"folder", config.record_dir},
                        {"written", recorder->written()},
                        {"failed", recorder->failed()},
                        {"dropped", recorder->dropped()},
                        {"last_error", recorder->last_error()}};
    }
    return j.dump(-1, ' ', false, json::error_handler_t::replace);  // an event may quote odd bytes
  }

  std::string status_line() const {
    std::ostringstream out;
    out << std::fixed << std::setprecision(1) << "t " << (wall_time_s() - start_wall_s) << "s";
    for (const auto& w : workers) {
      const auto stats = w->stats();
      for (const auto& [key, s] : stats.streams) {
        out << " | " << key << " " << s.fps << "fps";
        if (s.dropped) out << " drop " << s.dropped;
      }
      if (stats.state != SourceState::running && stats.state != SourceState::ended) {
        out << " | " << stats.id << " " << source_state_name(stats.state);
      }
    }
    std::lock_guard<std::mutex> lock(status_mutex);
    for (const auto& n : nodes) {
      out << " | " << n.endpoints.id << (n.live ? " live" : " lost");
      if (n.clock.valid())
        out << " offset " << std::setprecision(4) << n.clock.offset_s() << "s" << std::setprecision(1);
    }
    out << " | sets " << frame_sets << " | latency " << std::setprecision(2)
        << percentile(recent_latencies_ms, 0.5) << "ms";
    const auto it = module_status.find("selected_camera");
    if (it != module_status.end()) out << " | camera " << it->second;
    out << " | msgs " << (publisher ? publisher->published() : 0);
    if (paused) out << " | PAUSED";
    return out.str();
  }
};

Runner::Runner(RunnerConfig config) : impl_(std::make_unique<Impl>()) {
  config.check();
  impl_->config = std::move(config);
}

Runner::~Runner() { finish(); }

void Runner::start() {
  if (!impl_->started) impl_->start();
}

void Runner::run(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& on_status) {
  start();
  if (impl_->config.mode == "fuse") {
    impl_->run_fuser(stop, on_status);
  } else {
    impl_->run_sources(stop, on_status);
  }
}

RunnerSummary Runner::finish() {
  RunnerSummary summary;
  Impl& d = *impl_;
  if (!d.started || d.finished.exchange(true)) return summary;
  for (auto& w : d.workers) w->stop();
  d.stop_probes = true;
  if (d.probe_thread.joinable()) d.probe_thread.join();
  if (d.recorder) {
    d.recorder->close();
    d.watch_recorder(true);
  }
  const std::string status = d.status_json();
  if (d.control) d.control->stop();
  d.event("finished");
  if (d.publisher) d.publisher->close();
  if (d.trajectory.is_open()) d.trajectory.close();
  if (d.dream_log.is_open()) d.dream_log.close();
  if (!d.config.output_dir.empty()) {
    std::ofstream(fs::path(d.config.output_dir) / "status.json") << json::parse(status).dump(2) << '\n';
  }
  summary.wall_s = wall_time_s() - d.start_wall_s;
  std::lock_guard<std::mutex> lock(d.status_mutex);
  summary.frame_sets = d.frame_sets;
  summary.messages = d.publisher ? d.publisher->published() : 0;
  summary.latency_median_ms = d.latencies_ms.quantile(0.5);
  summary.latency_p95_ms = d.latencies_ms.quantile(0.95);
  for (const auto& [key, count] : d.processed) {
    const auto& span = d.processed_span.at(key);
    summary.stream_frames[key] = count;
    summary.stream_fps[key] = span.second > span.first ? double(count - 1) / (span.second - span.first) : 0.0;
  }
  for (const auto& w : d.workers) {
    const SourceStats stats = w->stats();
    for (const auto& [key, s] : stats.streams) {
      summary.stream_dropped[key] = s.dropped;
      summary.stream_corrupt[key] = s.corrupt;
    }
    if (!stats.faults.empty()) summary.source_faults[stats.id] = stats.faults;
  }
  summary.session_issues = d.session_issues;
  summary.events = d.events;
  return summary;
}

std::string Runner::status_json() const { return impl_->status_json(); }
std::string Runner::status_line() const { return impl_->status_line(); }
const std::string& Runner::publish_endpoint() const { return impl_->publish_endpoint; }
const std::string& Runner::control_endpoint() const { return impl_->control_endpoint; }

}  // namespace rigsense::rig
