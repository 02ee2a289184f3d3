#include "rigsense/rig/runner.hpp"

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/recorder.hpp"
#include "rigsense/world/session.hpp"
#include "runner_impl.hpp"

namespace rigsense::rig {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// A rig for sources the rig file does not describe (synthetic tests): identity pose, a nominal camera.
geometry::SensorCalibration nominal_sensor(const SourceConfig& s) {
  geometry::SensorCalibration c;
  c.id = s.id;
  c.kind = (has_stream(s, "skeleton") || has_stream(s, "depth")) && s.source_kind() != SourceKind::video
               ? "kinect_v1"
               : "camera";
  geometry::Intrinsics<double> K;
  K.width = s.width, K.height = s.height, K.fx = K.fy = s.width, K.cx = s.width / 2.0, K.cy = s.height / 2.0;
  c.colour = geometry::PinholeCamera<double>(K, {});
  return c;
}

}  // namespace

void Runner::Impl::event(const std::string& text) {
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
std::string Runner::Impl::keep_a_previous_run() const {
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
std::vector<std::string> Runner::Impl::recorded_streams(const world::Session& session,
                                                        const std::string& sensor_id) {
  std::vector<std::string> out;
  for (const auto& stream : session.streams) {
    if (stream.sensor == sensor_id && stream.kind != world::StreamKind::log)
      out.push_back(world::to_string(stream.kind));
  }
  return out;
}

void Runner::Impl::prepare_sources() {
  // Each replay folder is read once here, as ReplaySource reads it (the default options), for
  // the rig, the "*" expansion and the recorded streams. What its reader skipped (a cut-off last
  // line, a missing frame file) is said then, once per folder, in the events and the summary:
  // the replay itself goes on up to the cut.
  std::map<std::string, world::Session> sessions;
  const auto session_at = [&](const std::string& uri) -> const world::Session& {
    auto it = sessions.find(uri);
    if (it == sessions.end()) {
      it = sessions.emplace(uri, world::open_session(uri)).first;
      for (const world::SessionIssue& issue : it->second.issues) {
        session_issues.push_back(issue.to_string());
        event("replay session issue: " + issue.to_string());
      }
    }
    return it->second;
  };
  for (const SourceConfig& s : config.sources) {
    if (s.source_kind() != SourceKind::replay) continue;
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
    if (s.source_kind() == SourceKind::replay && s.id == "*") {
      const world::Session& session = session_at(s.uri);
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
    } else if (s.source_kind() == SourceKind::replay && s.streams.empty()) {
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
    if (s.source_kind() == SourceKind::synthetic) {
      s.world_from_sensor = rig.sensor(s.id).world_from_sensor;
      if (mode == RunnerMode::node && s.clock_offset_s == 0)
        s.clock_offset_s = config.simulated_clock_offset_s;
    }
    s.check();
  }
}

void Runner::Impl::start() {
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
    if (config.primitive_layout == "dream" && mode != RunnerMode::node)
      dream_log.open(fs::path(config.output_dir) / "dream_log.csv", std::ios::trunc);
    if (mode != RunnerMode::node) {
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
  if (mode == RunnerMode::fuse) start_fuser();
  control = std::make_unique<ControlServer>(
      config.control, [this](const std::string& request) { return handle(request); },
      [this] { return node_clock(); });
  control_endpoint = control->endpoint();
  if (mode != RunnerMode::fuse) {
    prepare_sources();
    // A source read flat out (realtime false: replay, synthetic, files) is paced by the CPU, not a
    // clock: the run is offline processing, where the pose network runs in the set (the same
    // bodies on every run); at sensor speed it runs beside the sets (module_body_pose.cpp).
    const bool flat_out =
        std::any_of(sources.begin(), sources.end(), [](const SourceConfig& s) { return !s.realtime; });
    sources_flat_out = flat_out;
    for (const auto& name : config.modules) modules.push_back(make_module(name, config.module_options));
    // The models load now, before the sensors start: a live sensor's frames would be dropped
    // while the first set waited for them (DREAM scale: the first 0.24 s of sets).
    std::map<std::string, double> thresholds_at_start;
    {
      std::lock_guard<std::mutex> lock(thresholds_mutex);  // the control server is up already
      thresholds_at_start = thresholds;
    }
    ModuleContext context = module_context(thresholds_at_start);
    for (auto& m : modules) m->prepare(context);
    // Every replay and synthetic thread plays stream time 0 at one moment, set once the models
    // are loaded (set before, the first 0.3 s of a DREAM-scale session came at once and was
    // dropped) and with room for the threads to open: a replay its session (0.07-0.13 s for 10 s
    // at DREAM scale), a synthetic source at once. Synthetic sources started on their own once
    // stamped their flat-out frames from thread start-up, so a loaded run matched other frames.
    const bool any_replay = std::any_of(sources.begin(), sources.end(), [](const SourceConfig& s) {
      return s.source_kind() == SourceKind::replay;
    });
    const double shared_start_s = monotonic_time_s() + (any_replay ? 0.3 : 0.05);
    for (SourceConfig& s : sources) {
      const SourceKind kind = s.source_kind();
      if ((kind == SourceKind::replay || kind == SourceKind::synthetic) && s.start_monotonic_s == 0)
        s.start_monotonic_s = shared_start_s;
    }
    MatcherOptions matcher_options = config.matcher;
    // A flat-out source's frames can trail the lead by seconds on a loaded or sanitized build: the
    // matcher waits for such a stream as long as it keeps delivering (wait_while_streaming).
    if (flat_out) {
      matcher_options.max_wait_s = std::max(matcher_options.max_wait_s, 2.0);
      matcher_options.wait_while_streaming = true;
    }
    matcher = std::make_unique<StreamMatcher>(matcher_options);
    // Replays are not recorded again (their session is on disk): with nothing else, no recorder,
    // so the record folder is left as it was (it once got an empty session that refused the next
    // recording into it). The event below says so.
    const bool anything_to_record = std::any_of(sources.begin(), sources.end(), [](const SourceConfig& s) {
      return s.source_kind() != SourceKind::replay;
    });
    if (!config.record_dir.empty() && anything_to_record)
      recorder = std::make_unique<Recorder>(config.record_dir, rig);
    for (const auto& s : sources) {
      workers.push_back(std::make_unique<SourceWorker>(make_source(s), s.worker, [this] {
        wake_count.fetch_add(1);
        wake.notify_one();
      }));
      last_states.push_back(SourceState::idle);
      faults_said.push_back(0);
      faults_said_at_s.push_back(-1e300);
      for (const char* stream : {"colour", "depth", "audio", "skeleton"}) {
        if (has_stream(s, stream) && s.source_kind() != SourceKind::video)
          matcher->add_stream(s.id + "/" + stream, std::string(stream) == "colour");
      }
      if (s.source_kind() == SourceKind::video) matcher->add_stream(s.id + "/colour", true);
    }
    for (auto& w : workers) w->start();
  }
  for (const auto& [what, bind] :
       {std::pair<const char*, const EndpointOptions*>{"publish", &config.publish.bind},
        {"control", &config.control}}) {
    if (bind->curve.enabled() && bind->curve.allowed_clients.empty())  // allow_any_client (check_bind)
      event(std::string("WARNING: ") + what +
            " uses CURVE without curve.allowed_clients (allow_any_client): " +
            "any client that knows the server's public key (" + bind->curve.server_public + ") is served" +
            (std::string(what) == "control" ? " and can command the rig" : ""));
    if (bind->remote_plaintext())
      event(std::string("WARNING: ") + what + " binds " + bind->endpoint +
            " in plain text (allow_plaintext): anyone on that network can read" +
            (std::string(what) == "control" ? " and command the rig" : " every message"));
  }
  if (!kept_previous_run.empty())
    event("the previous run's outputs in this folder moved to " + kept_previous_run);
  if (!config.record_dir.empty()) {
    // replays are not recorded again (their session is on disk): say so
    std::string replayed;
    for (const auto& s : sources)
      if (s.source_kind() == SourceKind::replay) replayed += (replayed.empty() ? "" : ", ") + s.id;
    if (!replayed.empty())  // no recorder: every source is a replay (above)
      event("record: " + replayed + " not recorded (a replay's session is on disk already)" +
            (recorder ? "" : "; nothing to record"));
  }
  event("started in " + config.mode + " mode; publishing on " + publish_endpoint + ", control on " +
        control_endpoint);
  started = true;
}

bool Runner::Impl::duration_reached() {
  if (config.duration_s <= 0 || wall_time_s() - start_wall_s < config.duration_s) return false;
  event("duration reached");
  return true;
}

void Runner::Impl::report_status_every_second(const std::function<void(const std::string&)>& on_status,
                                              double& next_status) {
  if (publisher) publisher->flush_if_due();  // every turn of either loop: the logs are never > 1 s behind
  flush_logs_if_due();
  if (!on_status || monotonic_time_s() < next_status) return;
  on_status(status_line());
  next_status += 1.0;
}

void Runner::Impl::note_why_stopped(const std::atomic<bool>& stop) {
  if (stop) event("stop requested (signal)");
  if (shutdown_requested) event("shutdown requested (control)");
}

Runner::Runner(RunnerConfig config) : impl_(std::make_unique<Impl>()) {
  config.check();
  impl_->mode = config.run_mode();
  impl_->config = std::move(config);
}

Runner::~Runner() { finish(); }

void Runner::start() {
  if (!impl_->started) impl_->start();
}

void Runner::run(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& on_status) {
  start();
  if (impl_->mode == RunnerMode::fuse) {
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
    d.recorder->close();  // does not throw: a manifest the disk refuses is in close_error()
    d.watch_recorder(true);
    summary.recording_problem = d.recording_problem();
    if (!summary.recording_problem.empty())
      d.event("record: the recording is incomplete: " + summary.recording_problem);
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
