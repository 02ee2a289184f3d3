#include "rigsense/rig/runner_config.hpp"

#include "rigsense/rig/thresholds.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "config_object.hpp"
#include "rigsense/face/landmark_detector.hpp"
#include "rigsense/face/pupil_refiner.hpp"
#include "rigsense/rig/module.hpp"

namespace rigsense::rig {

namespace {

std::string number_text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}
std::string vector_text(const Eigen::Vector3d& v) {
  return "[" + number_text(v.x()) + ", " + number_text(v.y()) + ", " + number_text(v.z()) + "]";
}

/// The config's top-level keys, each with its help, in one place: load_runner_config refuses any
/// other key (and "comment" is free), runner_config_help prints these, and
/// python/tests/test_runner_config_keys.py checks that docs/runner.md names each. "{default}" in a
/// help is the default RunnerConfig's value, so the help cannot drift from the code.
struct TopLevelKey {
  const char* name;
  const char* help;
  std::string (*default_text)(const RunnerConfig&);
};

const std::vector<TopLevelKey>& top_level_keys() {
  static const std::vector<TopLevelKey> keys = {
      {"mode",
       "\"run\" (sensors -> modules -> primitives), \"node\" (publish this machine's sensor\n"
       "results for a fuser), \"fuse\" (subscribe to nodes, align clocks, fuse, publish)",
       nullptr},
      {"rig",
       "rig file (sensors, intrinsics, world_from_sensor); with a replay source the\n"
       "session's own rig is used when this is absent",
       nullptr},
      {"sources",
       "[{id, kind, ...}] one thread each; kind:\n"
       "  video     {device: 0} or {uri: \"file.avi\" | \"rtsp://...\"}\n"
       "  freenect  Kinect v1 {device: 0, streams: [\"colour\",\"depth\",\"audio\"]}\n"
       "  openni2   {uri: \"\"} first device, or {uri: \"rec.oni\"}\n"
       "  replay    {id: \"*\" (every sensor) or a sensor id, uri: \"session/\", realtime: true|false, "
       "speed,\n"
       "            loop: true (from the start again at the end, time going on; until duration_s or a "
       "stop)}\n"
       "  synthetic {fps, width, height, seed, streams, duration_s, fail_after_frames, corrupt_every, "
       "people}\n"
       "  tracker   bodies from an external tracker (docs/runner.md, \"External body trackers\"):\n"
       "            {uri: \"tcp://host:5570\" (its PUB), clock_endpoint: \"tcp://host:5571\" (its\n"
       "            REP for clock probes; absent: clock from the messages), lost_after_s: 1}\n"
       "common: queue (capacity, default 4), drop_policy (drop_oldest | drop_newest | block;\n"
       "default drop_oldest, block for replay), reconnect_initial_s,\n"
       "reconnect_max_s, max_reconnects (-1 = forever)",
       nullptr},
      {"modules", "{default} (the default; see MODULES)",
       [](const RunnerConfig& c) { return nlohmann::json(c.modules).dump(); }},
      {"detection_every",
       "detection stage every N frame sets (default {default}), and sooner when a module's\n"
       "tracking confidence drops below tracking_confidence_min",
       [](const RunnerConfig& c) { return std::to_string(c.detection_every); }},
      {"tracking_confidence_min",
       "see detection_every (default {default}); the tracking stage runs in between",
       [](const RunnerConfig& c) { return number_text(c.tracking_confidence_min); }},
      {"match_tolerance_s", "streams matched by capture time within this (default {default})",
       [](const RunnerConfig& c) { return number_text(c.matcher.tolerance_s); }},
      {"match_max_wait_s", "how long a lead frame waits for the other streams (default {default})",
       [](const RunnerConfig& c) { return number_text(c.matcher.max_wait_s); }},
      {"publish",
       "\"tcp://127.0.0.1:5560\" or {bind, allow_remote, allow_plaintext, high_water_mark,\n"
       "curve: {server_public, server_secret, allowed_clients: [client public keys] (required with keys,\n"
       "  unless allow_any_client: true)}}",
       nullptr},
      {"control",
       "\"tcp://127.0.0.1:5561\" or {bind, allow_remote, allow_plaintext, curve}: REP socket, JSON requests\n"
       "{\"cmd\": \"status\" | \"start\" | \"stop\" | \"set_threshold\" (name, value) | \"time\" | "
       "\"shutdown\"}",
       nullptr},
      {"output",
       "folder for primitives.jsonl (every message published), trajectory.csv, events.jsonl,\n"
       "status.json",
       nullptr},
      {"overwrite_output",
       "true: replace a previous run's outputs in the output folder (default: they move\n"
       "to OUTPUT/previous/<UTC time>/)",
       nullptr},
      {"record",
       "record the live sources to this session folder (docs/session-format.md); a new\n"
       "or empty folder",
       nullptr},
      {"thresholds",
       "{\"sound_level\": 0.01, ...} settable over the control socket: sound_level, speech_level,\n"
       "face_id_min_probability, voice_min_probability, each in [0, 1]",
       nullptr},
      {"duration_s", "stop after this many seconds (0: when the sources end, or on SIGINT/SIGTERM)", nullptr},
      {"stale_after_s", "results older than this are published with state 0 (default {default})",
       [](const RunnerConfig& c) { return number_text(c.stale_after_s); }},
      {"world_up", "the world's up axis for arm angles and waving (default {default})",
       [](const RunnerConfig& c) { return vector_text(c.world_up); }},
      {"people",
       "the skeleton module's people (docs/runner.md, \"Several people\"): {seat: {min: [x,y,z],\n"
       "max: [x,y,z]} the child's seat, world frame; table_centre: [x,y,z]; child_switch_after_s\n"
       "(1); child_face_id (the child's label in identity_model); gate_m (0.5), max_gate_m (1.2), "
       "max_speed_m_s (1.5), confirm_hits (1), forget_after_s (2)}",
       nullptr},
      {"body_pose",
       "the body_pose module's pose network (docs/runner.md, \"Skeletons from colour + depth\"):\n"
       "{variant: \"full\" | \"lite\" | \"heavy\", every: 1, background: true | false (unset: true\n"
       "when every source runs at sensor speed), redetect_interval: 15,\n"
       "empty_redetect_interval: 5, max_people: 3, model_dir: \"\" (scripts/fetch-pose-model's)}",
       nullptr},
      {"preview",
       "the live view's stream (docs/live-view.md; off without this object): {fps: 4,\n"
       "max_width: 640, jpeg_quality: 75, enabled: true}: JPEG thumbnails of every colour\n"
       "frame on /rigsense/preview/<sensor> and the 3-D scene on /rigsense/preview/scene",
       nullptr},
      {"primitive_layout",
       "\"rigsense\" (default: report 001's ports, every result with its state) or \"dream\"\n"
       "(the DREAM component's /sensoryAnalysis/<name>:o ports and layouts, valid results\n"
       "only, millimetres; + dream_log.csv): docs/primitives.md",
       nullptr},
      {"dream",
       "{frame: \"kinect0_camera\" | \"world\", child_voice_label, and ObjectFile.xml's\n"
       "settings as rigsense-calibrate import-dream --settings writes them: table_roi_px,\n"
       "object_threshold, desk_world_R, gaze_radius_m (sets F1's rule), face_size_mm,\n"
       "use_camera_mutual_gaze, mutual_gaze_bounds_m, camera_ids}",
       nullptr},
      {"robot_head",
       "[x, y, z]: the robot's head in the world frame, metres (F1 checkMutualGaze; unset: F1\n"
       "is published with state 0 and says so)",
       nullptr},
      {"pupil_distance_m",
       "the watched person's interpupillary distance (default {default}, an adult's; a child's\n"
       "is 0.050-0.057): the face model is scaled to it, so head and eye positions are right",
       [](const RunnerConfig& c) { return number_text(c.pupil_distance_m); }},
      {"speech_dictionary",
       "keyword dictionary for the \"speech\" module, one \"[ID:] phrase [/threshold/]\" per line\n"
       "(docs/audio.md); thresholds.speech_level (linear RMS, default 0.01) starts an utterance",
       nullptr},
      {"identity_model",
       "a saved LBP face recogniser (rigsense.face.FaceRecognizer.save) for the\n"
       "\"face_recognition\" module: F17 identifyFace gives its label; below\n"
       "thresholds.face_id_min_probability (default 0) the face is published as unknown",
       nullptr},
      {"expression_model",
       "the same for F18 identifyFaceExpression; labels 0 neutral, 1 happy, 2 sad, 3 angry,\n"
       "4 fearful (the seed's codes)",
       nullptr},
      {"voice_model",
       "a saved speaker model (rigsense.audio.SpeakerRecognizer.save) for the \"voice\"\n"
       "module: F21 identifyVoice gives the label of who spoke each utterance (cut as the\n"
       "speech module cuts them); below thresholds.voice_min_probability it is unknown",
       nullptr},
      {"pupil_refiner_model",
       "the gaze module's learned pupil refinement after the improved IDO\n"
       "(rigsense.face.PupilRefiner.save, docs/face-eyes.md): \"default\" for the committed\n"
       "model (trained on FG-NET, research use), a file, or unset for the IDO alone",
       nullptr},
      {"landmark_model",
       "the camera_selection module's SDM landmarks (rigsense.face.LandmarkDetector files):\n"
       "unset or \"default\" for the committed model, \"turned\" for the one also trained on\n"
       "turned faces (a better head pose from side cameras; use it with gaze_calibration,\n"
       "docs/runner.md), or a file",
       nullptr},
      {"gaze_calibration",
       "the gaze module's eq 3-4 parameters for this child, {gamma, epsilon, theta_bias,\n"
       "phi_bias} as rigsense.face.calibrate_gaze returns them (unset: gamma = epsilon = 2,\n"
       "no biases, uncalibrated)",
       nullptr},
      {"multi_view_head_pose",
       "true: the head rotation is fitted to every camera that sees the face\n"
       "(rigsense.face.head_pose_multi_view), not the selected camera's alone (default false)",
       nullptr},
      {"parallel_modules",
       "true: the face modules (camera_selection, gaze, face_recognition) run on a thread\n"
       "of their own beside the others, the same primitives in less time per set (default false)",
       nullptr},
      {"node", "{id, simulated_clock_offset_s}                              (node mode)", nullptr},
      {"nodes", "[{id, publish, control}]                                    (fuse mode)", nullptr},
      {"fuse",
       "{node_timeout_s, clock_probe_every_s, rate_hz, tolerance_s, curve: {server_public,\n"
       "client_public, client_secret}}                              (fuse mode)",
       nullptr},
  };
  return keys;
}

}  // namespace
namespace {
using nlohmann::json;
namespace fs = std::filesystem;

std::string resolve(const std::string& path, const std::string& base_dir) {
  if (path.empty() || path.find("://") != std::string::npos) return path;
  const fs::path p(path);
  return p.is_absolute() ? path : (fs::path(base_dir) / p).lexically_normal().string();
}

DropPolicy drop_policy_from(const std::string& name, const std::string& where) {
  if (name == "drop_oldest") return DropPolicy::drop_oldest;
  if (name == "drop_newest") return DropPolicy::drop_newest;
  if (name == "block") return DropPolicy::block;
  throw InvalidArgument(where + ".drop_policy: must be drop_oldest, drop_newest or block, got '" + name +
                        "'");
}

CurveKeys curve_from(const json& j, const std::string& where) {
  ConfigObject object(j, where);
  CurveKeys keys;
  keys.server_public = object.text("server_public", "");
  keys.server_secret = object.text("server_secret", "");
  keys.client_public = object.text("client_public", "");
  keys.client_secret = object.text("client_secret", "");
  keys.allowed_clients = object.texts("allowed_clients");
  keys.allow_any_client = object.boolean("allow_any_client", false);
  object.finish();  // "public" / "secret" (a key pair's own names) are refused, not ignored
  return keys;
}

EndpointOptions endpoint_from(const json& j, EndpointOptions fallback, const std::string& where,
                              const std::vector<std::string>& also_allowed = {}) {
  if (j.is_string()) {
    fallback.endpoint = j.get<std::string>();
    return fallback;
  }
  ConfigObject object(j, where);
  fallback.endpoint = object.text("bind", fallback.endpoint);
  fallback.allow_remote = object.boolean("allow_remote", fallback.allow_remote);
  fallback.allow_plaintext = object.boolean("allow_plaintext", fallback.allow_plaintext);
  if (object.has("curve")) fallback.curve = curve_from(object.raw("curve"), object.path("curve"));
  object.allow(also_allowed);
  object.finish();
  return fallback;
}

SourceConfig source_from(const json& j, const std::string& where, const std::string& base_dir) {
  ConfigObject object(j, where);
  SourceConfig s;
  s.id = object.text("id", "");
  s.kind = object.text("kind", "");
  s.uri = resolve(object.text("uri", ""), base_dir);
  s.device_index = int(object.integer("device", -1));
  s.realtime = object.boolean("realtime", true);
  s.speed = object.number("speed", 1.0);
  s.loop = object.boolean("loop", false);
  if (object.has("streams")) s.streams = object.texts("streams");
  s.fps = object.number("fps", s.fps);
  s.width = int(object.integer("width", s.width));
  s.height = int(object.integer("height", s.height));
  const std::int64_t seed = object.integer("seed", s.seed);
  if (seed < 0 || seed > 0xffffffffLL) throw InvalidArgument(object.path("seed") + ": must be in [0, 2^32)");
  s.seed = std::uint32_t(seed);
  s.duration_s = object.number("duration_s", 0.0);
  s.fail_after_frames = object.integer("fail_after_frames", 0);
  s.corrupt_every = object.integer("corrupt_every", 0);
  s.people = int(object.integer("people", s.people));
  s.clock_offset_s = object.number("clock_offset_s", 0.0);
  s.clock_endpoint = object.text("clock_endpoint", "");
  s.lost_after_s = object.number("lost_after_s", s.lost_after_s);
  s.clock_probe_every_s = object.number("clock_probe_every_s", s.clock_probe_every_s);
  // A tracker that comes back is taken back within a few seconds (the backoff's cap), not eight.
  if (s.source_kind() == SourceKind::tracker) s.worker.reconnect_max_s = 2.0;
  const std::int64_t queue = object.integer("queue", std::int64_t(s.worker.queue_capacity));
  if (queue < 1)
    throw InvalidArgument(object.path("queue") + ": must be at least 1, got " + std::to_string(queue));
  s.worker.queue_capacity = std::size_t(queue);
  // A replay never drops a recorded frame (if the pipeline falls behind, the replay slows);
  // live sensors keep the freshest.
  const std::string policy =
      object.text("drop_policy", s.source_kind() == SourceKind::replay ? "block" : "drop_oldest");
  s.worker.drop_policy = drop_policy_from(policy, where);
  s.worker.reconnect_initial_s = object.number("reconnect_initial_s", s.worker.reconnect_initial_s);
  s.worker.reconnect_max_s = object.number("reconnect_max_s", s.worker.reconnect_max_s);
  s.worker.max_reconnects = int(object.integer("max_reconnects", s.worker.max_reconnects));
  object.allow({"comment"});
  object.finish();
  return s;
}

}  // namespace

RunnerMode RunnerConfig::run_mode() const {
  if (mode == "node") return RunnerMode::node;
  if (mode == "fuse") return RunnerMode::fuse;
  require(mode == "run", "mode", "must be run, node or fuse, got '", mode, "'");
  return RunnerMode::run;
}

void RunnerConfig::check() const {
  const RunnerMode m = run_mode();
  if (m != RunnerMode::fuse)
    require(!sources.empty(), "sources", "run and node modes need at least one source");
  if (m == RunnerMode::fuse) require(!nodes.empty(), "nodes", "fuse mode needs at least one node");
  for (const auto& s : sources) {
    if (s.id != "*") s.check();
  }
  for (const auto& m : modules) make_module(m);  // throws naming an unknown one
  require(detection_every >= 1, "detection_every", "must be >= 1, got ", detection_every);
  require(tracking_confidence_min >= 0 && tracking_confidence_min <= 1, "tracking_confidence_min",
          "must be in [0, 1], got ", tracking_confidence_min);
  matcher.check();
  check_bind(control, "control");
  check_bind(publish.bind, "publish");
  require(duration_s >= 0, "duration_s", "must be >= 0, got ", duration_s);
  require(stale_after_s > 0, "stale_after_s", "must be positive, got ", stale_after_s);
  require(world_up.allFinite() && world_up.norm() > 0, "world_up", "must be a non-zero vector");
  require(!robot_head_in_world || robot_head_in_world->allFinite(), "robot_head", "must be finite");
  people.check();
  body_pose.check();
  preview.check();
  require(primitive_layout == "rigsense" || primitive_layout == "dream", "primitive_layout",
          "must be rigsense (report 001's ports) or dream (the DREAM component's), got '", primitive_layout,
          "'");
  dream_layout.check();
  const auto module_at = [&](const char* name) { return std::find(modules.begin(), modules.end(), name); };
  require(module_at("body_pose") == modules.end() || module_at("skeleton") == modules.end() ||
              module_at("body_pose") < module_at("skeleton"),
          "modules", "body_pose must come before skeleton (the skeleton module uses its bodies)");
  require(pupil_distance_m >= 0.03 && pupil_distance_m <= 0.09, "pupil_distance_m",
          "must be in [0.03, 0.09] m, got ", pupil_distance_m);
  // The model-based modules: their files must be named and readable.
  const auto listed = [&](const char* name) {
    return std::find(modules.begin(), modules.end(), name) != modules.end();
  };
  const auto readable = [](const char* field, const std::string& path) {
    require(path.empty() || std::ifstream(path).good(), field, "cannot read '", path, "'");
  };
  if (listed("speech")) {
    require(!speech_dictionary.empty(), "speech_dictionary",
            "the \"speech\" module needs a keyword dictionary file (one \"[ID:] phrase\" per line)");
    readable("speech_dictionary", speech_dictionary);
  }
  if (listed("voice")) {
    require(!voice_model.empty(), "voice_model",
            "the \"voice\" module needs a speaker model (rigsense.audio.SpeakerRecognizer.save)");
    readable("voice_model", voice_model);
  }
  if (!pupil_refiner_model.empty()) {
    require(listed("gaze"), "pupil_refiner_model",
            "refines the \"gaze\" module's pupils, which is not listed");
    readable("pupil_refiner_model", pupil_refiner_model);
  }
  if (!landmark_model.empty()) {
    require(listed("camera_selection"), "landmark_model",
            "sets the \"camera_selection\" module's landmarks, which is not listed");
    readable("landmark_model", landmark_model);
  }
  if (gaze_calibration) {
    require(listed("gaze"), "gaze_calibration", "calibrates the \"gaze\" module, which is not listed");
    gaze_calibration->check();
  }
  if (multi_view_head_pose) {
    require(listed("camera_selection"), "multi_view_head_pose",
            "sets the \"camera_selection\" module's head pose, which is not listed");
  }
  if (listed("face_recognition")) {
    require(!identity_model.empty() || !expression_model.empty(), "identity_model",
            "the \"face_recognition\" module needs identity_model or expression_model (or both)");
    readable("identity_model", identity_model);
    readable("expression_model", expression_model);
  }
  // gaze and face_recognition read the landmarks (and head pose) camera_selection writes in the
  // same frame set.
  const auto position = [&](const char* name) { return std::find(modules.begin(), modules.end(), name); };
  for (const char* reader : {"gaze", "face_recognition"}) {
    require(position(reader) == modules.end() || position("camera_selection") < position(reader), "modules",
            "\"", reader, "\" needs \"camera_selection\" before it in the list");
  }
  require(node_timeout_s > 0 && clock_probe_every_s > 0 && fuse_rate_hz > 0 && fuse_tolerance_s >= 0, "nodes",
          "node_timeout_s, clock_probe_every_s, fuse_rate_hz must be positive");
  for (const auto& n : nodes) {
    require(!n.id.empty() && !n.publish.empty() && !n.control.empty(), "nodes",
            "each node needs id, publish and control endpoints");
  }
}

namespace {

/// The "gaze_calibration" object: eq 3-4's parameters as rigsense.face.calibrate_gaze returns them.
/// Its report-only keys (success, message, rms_*) may stay in; a failed calibration is refused.
face::GazeAngleParameters gaze_calibration_from(const nlohmann::json& object) {
  ConfigObject o(object, "gaze_calibration");
  if (!o.boolean("success", true)) {
    throw InvalidArgument("gaze_calibration: the calibration it comes from failed (" +
                          o.text("message", "no message") + ")");
  }
  o.text("message", "");
  o.number("rms_theta_rad", 0);
  o.number("rms_phi_rad", 0);
  face::GazeAngleParameters p;
  p.gamma = o.number("gamma", p.gamma);
  p.epsilon = o.number("epsilon", p.epsilon);
  p.theta_bias = o.number("theta_bias", p.theta_bias);
  p.phi_bias = o.number("phi_bias", p.phi_bias);
  o.finish();
  return p;
}

Eigen::Vector3d point_from(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 3 || !value[0].is_number() || !value[1].is_number() ||
      !value[2].is_number())
    throw InvalidArgument(where + ": must be [x, y, z] in metres, world frame");
  return {value[0].get<double>(), value[1].get<double>(), value[2].get<double>()};
}

/// The "people" object: the person tracker's gates and the child's seat and table (people_options.hpp).
PeopleOptions people_from(const json& object) {
  ConfigObject o(object, "people");
  PeopleOptions p;
  if (o.has("seat")) {
    const json& value = o.raw("seat");
    if (!value.is_object() || !value.contains("min") || !value.contains("max") || value.size() != 2)
      throw InvalidArgument(
          "people.seat: must be {\"min\": [x, y, z], \"max\": [x, y, z]} (world frame, metres)");
    p.child_seat_in_world = Eigen::AlignedBox3d(point_from(value["min"], "people.seat.min"),
                                                point_from(value["max"], "people.seat.max"));
  }
  if (o.has("table_centre"))
    p.table_centre_in_world = point_from(o.raw("table_centre"), "people.table_centre");
  p.child_switch_after_s = o.number("child_switch_after_s", p.child_switch_after_s);
  if (o.has("child_face_id")) p.child_face_id = int(o.integer("child_face_id", 0));
  p.tracker.gate_m = o.number("gate_m", p.tracker.gate_m);
  p.tracker.max_gate_m = o.number("max_gate_m", p.tracker.max_gate_m);
  p.tracker.max_speed_m_s = o.number("max_speed_m_s", p.tracker.max_speed_m_s);
  p.tracker.confirm_hits = int(o.integer("confirm_hits", p.tracker.confirm_hits));
  p.tracker.forget_after_s = o.number("forget_after_s", p.tracker.forget_after_s);
  o.finish();
  return p;
}

/// The "body_pose" object: the pose network's variant, rate and models (people_options.hpp).
BodyPoseOptions body_pose_from(const json& object, const std::string& base_dir) {
  ConfigObject o(object, "body_pose");
  BodyPoseOptions p;
  if (o.has("variant"))
    p.estimator.variant = body::pose_model_variant_from_name(o.text("variant", ""), "body_pose.variant");
  p.every = int(o.integer("every", p.every));
  if (o.has("background")) p.background = o.boolean("background", false);
  p.estimator.redetect_interval = int(o.integer("redetect_interval", p.estimator.redetect_interval));
  p.estimator.empty_redetect_interval =
      int(o.integer("empty_redetect_interval", p.estimator.empty_redetect_interval));
  p.estimator.max_people = int(o.integer("max_people", p.estimator.max_people));
  if (o.has("model_dir")) p.estimator.model_dir = resolve(o.text("model_dir", ""), base_dir);
  o.finish();
  return p;
}

/// The "preview" object: the live view's thumbnails (preview.hpp). Its presence turns them on
/// unless it says "enabled": false.
PreviewOptions preview_from(const json& object) {
  ConfigObject o(object, "preview");
  PreviewOptions p;
  p.enabled = o.boolean("enabled", true);
  p.fps = o.number("fps", p.fps);
  p.max_width = int(o.integer("max_width", p.max_width));
  p.jpeg_quality = int(o.integer("jpeg_quality", p.jpeg_quality));
  o.finish();
  p.check();
  return p;
}

/// The "dream" object: DREAM's layout options and ObjectFile.xml's settings (runner_config.hpp).
void dream_from(const json& j, DreamLayoutOptions& layout, RunnerConfig::DreamSettings& settings) {
  ConfigObject o(j, "dream");
  const std::string frame = o.text("frame", "kinect0_camera");
  if (frame == "world") {
    layout.dream_from_world = Eigen::Matrix3d::Identity();
  } else if (frame != "kinect0_camera") {
    throw InvalidArgument("dream.frame: must be kinect0_camera (DREAM's) or world (rigsense's axes), got '" +
                          frame + "'");
  }
  if (o.has("child_voice_label")) layout.child_voice_label = int(o.integer("child_voice_label", 0));
  if (o.has("table_roi_px")) {
    const json& r = o.raw("table_roi_px");
    if (!r.is_array() || r.size() != 4 ||
        !std::all_of(r.begin(), r.end(), [](const json& v) { return v.is_number_integer(); }))
      throw InvalidArgument("dream.table_roi_px: must be [x, y, w, h] in whole pixels");
    settings.table_roi_px =
        std::array<int, 4>{r[0].get<int>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>()};
  }
  if (o.has("object_threshold")) settings.object_threshold = o.number("object_threshold", 0);
  if (o.has("gaze_radius_m")) {
    settings.gaze_radius_m = o.number("gaze_radius_m", 0);
    require(*settings.gaze_radius_m > 0 && *settings.gaze_radius_m < 5, "dream.gaze_radius_m",
            "must be in (0, 5) m, got ", *settings.gaze_radius_m);
  }
  if (o.has("face_size_mm")) settings.face_size_mm = o.number("face_size_mm", 0);
  if (o.has("use_camera_mutual_gaze"))
    settings.use_camera_mutual_gaze = o.boolean("use_camera_mutual_gaze", false);
  if (o.has("desk_world_R")) {
    const json& r = o.raw("desk_world_R");
    Eigen::Matrix3d R;
    if (!r.is_array() || r.size() != 3) throw InvalidArgument("dream.desk_world_R: must be a 3x3 list");
    for (int i = 0; i < 3; ++i) {
      if (!r[i].is_array() || r[i].size() != 3)
        throw InvalidArgument("dream.desk_world_R: must be a 3x3 list");
      for (int k = 0; k < 3; ++k) {
        if (!r[i][k].is_number()) throw InvalidArgument("dream.desk_world_R: must hold numbers");
        R(i, k) = r[i][k].get<double>();
      }
    }
    require((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-3, "dream.desk_world_R",
            "must be a rotation (orthonormal)");
    settings.desk_world_R = R;
  }
  if (o.has("mutual_gaze_bounds_m")) {
    ConfigObject b(o.raw("mutual_gaze_bounds_m"), "dream.mutual_gaze_bounds_m");
    settings.mutual_gaze_bounds_m = std::array<double, 4>{b.number("min_x", 0), b.number("max_x", 0),
                                                          b.number("min_y", 0), b.number("max_y", 0)};
    b.finish();
  }
  if (o.has("camera_ids")) {
    const json& ids = o.raw("camera_ids");
    if (!ids.is_object()) throw InvalidArgument("dream.camera_ids: must be {sensor id: camera id}");
    for (const auto& [sensor, id] : ids.items()) {
      if (!id.is_number_integer())
        throw InvalidArgument("dream.camera_ids." + sensor + ": must be a whole number");
      settings.camera_ids[sensor] = id.get<int>();
    }
  }
  o.allow({"comment"});
  o.finish();
}

}  // namespace

RunnerConfig parse_runner_config(const std::string& json_text, const std::string& origin,
                                 const std::string& base_dir) {
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number like 1e309
    throw FileError(origin + ": not valid JSON: " + e.what());
  }
  if (!root.is_object()) throw FileError(origin + ": must be a JSON object");
  for (const auto& [key, value] : root.items()) {
    const auto& keys = top_level_keys();
    if (key != "comment" &&
        std::none_of(keys.begin(), keys.end(), [&](const TopLevelKey& k) { return key == k.name; })) {
      throw FileError(origin + ": unknown field '" + key + "' (see rigsense-runner --help)");
    }
  }
  RunnerConfig c;
  try {
    ConfigObject top(root, "");  // for the typed reads; unknown top-level keys are refused above
    c.mode = top.text("mode", c.mode);
    c.rig_file = resolve(top.text("rig", ""), base_dir);
    if (root.contains("sources")) {
      if (!root["sources"].is_array()) throw InvalidArgument("sources: must be a list of sources");
      for (std::size_t i = 0; i < root["sources"].size(); ++i) {
        c.sources.push_back(source_from(root["sources"][i], "sources[" + std::to_string(i) + "]", base_dir));
        for (std::size_t k = 0; k + 1 < c.sources.size(); ++k) {
          // a second source of one id would double every frame set (and a tracker beside its
          // Kinect shares the id on purpose: different kinds)
          if (c.sources[k].id == c.sources.back().id && c.sources[k].kind == c.sources.back().kind)
            throw InvalidArgument("sources[" + std::to_string(i) + "].id: '" + c.sources.back().id +
                                  "' is already sources[" + std::to_string(k) + "]");
        }
      }
    }
    if (top.has("modules")) c.modules = top.texts("modules");
    c.detection_every = int(top.integer("detection_every", c.detection_every));
    c.tracking_confidence_min = top.number("tracking_confidence_min", c.tracking_confidence_min);
    c.matcher.tolerance_s = top.number("match_tolerance_s", c.matcher.tolerance_s);
    c.matcher.max_wait_s = top.number("match_max_wait_s", c.matcher.max_wait_s);
    if (root.contains("publish")) {
      c.publish.bind = endpoint_from(root["publish"], c.publish.bind, "publish", {"high_water_mark"});
      if (root["publish"].is_object()) {
        ConfigObject publish(root["publish"], "publish");
        const std::int64_t hwm = publish.integer("high_water_mark", c.publish.send_high_water_mark);
        if (hwm < 1 || hwm > 10'000'000)
          throw InvalidArgument("publish.high_water_mark: must be in [1, 10000000], got " +
                                std::to_string(hwm));
        c.publish.send_high_water_mark = int(hwm);
      }
    }
    if (root.contains("control")) c.control = endpoint_from(root["control"], c.control, "control");
    c.output_dir = resolve(top.text("output", ""), base_dir);
    c.overwrite_output = top.boolean("overwrite_output", c.overwrite_output);
    c.record_dir = resolve(top.text("record", ""), base_dir);
    if (root.contains("thresholds")) {
      if (!root["thresholds"].is_object())
        throw InvalidArgument("thresholds: must be an object {name: value}");
      for (const auto& [k, v] : root["thresholds"].items()) {
        if (!v.is_number()) throw InvalidArgument("thresholds." + k + ": must be a number");
        check_threshold(k, v.get<double>(), "thresholds");
        c.thresholds[k] = v.get<double>();
      }
    }
    c.duration_s = top.number("duration_s", c.duration_s);
    c.stale_after_s = top.number("stale_after_s", c.stale_after_s);
    if (root.contains("world_up")) {
      const auto up = root["world_up"].get<std::vector<double>>();
      if (up.size() != 3) throw InvalidArgument("world_up: must be [x, y, z]");
      c.world_up = Eigen::Vector3d(up[0], up[1], up[2]);
    }
    c.pupil_distance_m = top.number("pupil_distance_m", c.pupil_distance_m);
    c.speech_dictionary = resolve(top.text("speech_dictionary", ""), base_dir);
    c.identity_model = resolve(top.text("identity_model", ""), base_dir);
    c.expression_model = resolve(top.text("expression_model", ""), base_dir);
    c.voice_model = resolve(top.text("voice_model", ""), base_dir);
    c.pupil_refiner_model = pupil_refiner_model_path(top.text("pupil_refiner_model", ""), base_dir);
    c.landmark_model = landmark_model_setting_path(top.text("landmark_model", ""), base_dir);
    if (root.contains("gaze_calibration"))
      c.gaze_calibration = gaze_calibration_from(root["gaze_calibration"]);
    c.parallel_modules = top.boolean("parallel_modules", c.parallel_modules);
    c.multi_view_head_pose = top.boolean("multi_view_head_pose", c.multi_view_head_pose);
    if (root.contains("people")) c.people = people_from(root["people"]);
    if (root.contains("body_pose")) c.body_pose = body_pose_from(root["body_pose"], base_dir);
    if (root.contains("preview")) c.preview = preview_from(root["preview"]);
    c.primitive_layout = top.text("primitive_layout", c.primitive_layout);
    if (root.contains("dream")) dream_from(root["dream"], c.dream_layout, c.dream);
    c.dream_layout.up_in_world = c.world_up;
    if (root.contains("robot_head")) {
      const auto head = root["robot_head"].get<std::vector<double>>();
      if (head.size() != 3) throw InvalidArgument("robot_head: must be [x, y, z] in metres, world frame");
      c.robot_head_in_world = Eigen::Vector3d(head[0], head[1], head[2]);
    }
    if (root.contains("node")) {
      ConfigObject node(root["node"], "node");
      c.node_id = node.text("id", c.node_id);
      c.simulated_clock_offset_s = node.number("simulated_clock_offset_s", 0.0);
      node.finish();
    }
    if (root.contains("nodes")) {
      if (!root["nodes"].is_array()) throw InvalidArgument("nodes: must be a list of {id, publish, control}");
      for (std::size_t i = 0; i < root["nodes"].size(); ++i) {
        ConfigObject n(root["nodes"][i], "nodes[" + std::to_string(i) + "]");
        c.nodes.push_back({n.text("id", ""), n.text("publish", ""), n.text("control", "")});
        n.allow({"comment"});
        n.finish();
      }
    }
    if (root.contains("fuse")) {
      ConfigObject f(root["fuse"], "fuse");
      c.node_timeout_s = f.number("node_timeout_s", c.node_timeout_s);
      c.clock_probe_every_s = f.number("clock_probe_every_s", c.clock_probe_every_s);
      c.fuse_rate_hz = f.number("rate_hz", c.fuse_rate_hz);
      c.fuse_tolerance_s = f.number("tolerance_s", c.fuse_tolerance_s);
      if (f.has("curve")) c.node_curve = curve_from(f.raw("curve"), "fuse.curve");
      f.finish();
    }
    c.check();
  } catch (const json::exception& e) {
    throw FileError(origin + ": " + e.what());
  } catch (const InvalidArgument& e) {
    throw FileError(origin + ": " + e.what());
  }
  return c;
}

RunnerConfig load_runner_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path + ": cannot open the runner config");
  std::stringstream text;
  text << in.rdbuf();
  return parse_runner_config(text.str(), path, fs::absolute(path).parent_path().string());
}

std::string pupil_refiner_model_path(const std::string& value, const std::string& base_dir) {
  if (value == "default") return face::default_pupil_refiner_path();
  return base_dir.empty() ? value : resolve(value, base_dir);
}

std::string landmark_model_setting_path(const std::string& value, const std::string& base_dir) {
  if (value.empty()) return value;
  if (value == "default" || value == "turned") return face::landmark_model_path(value);
  return base_dir.empty() ? value : resolve(value, base_dir);
}

std::string runner_config_help() {
  std::string out =
      "CONFIG FILE (JSON; relative paths are relative to the file; docs/runner.md has the details)\n";
  const RunnerConfig defaults;
  for (const TopLevelKey& key : top_level_keys()) {
    std::string help = key.help;
    if (key.default_text) help.replace(help.find("{default}"), 9, key.default_text(defaults));
    std::string name = std::string("  ") + key.name;
    name += std::string(name.size() < 18 ? 18 - name.size() : 1, ' ');
    for (std::size_t at = 0; at != std::string::npos; name = std::string(18, ' ')) {
      const std::size_t end = help.find('\n', at);
      out += name + help.substr(at, end == std::string::npos ? end : end - at) + "\n";
      at = end == std::string::npos ? end : end + 1;
    }
  }
  return out +
         "Binding a non-loopback address needs allow_remote: true and CURVE keys (rigsense-runner keygen "
         "prints\n"
         "{server_public, server_secret}) to encrypt and authenticate, or allow_plaintext: true to go "
         "without\n"
         "(warned of). Unknown keys are refused at every level, and a wrong type names its key.";
}

}  // namespace rigsense::rig
