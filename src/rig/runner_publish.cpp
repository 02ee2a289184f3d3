#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>

#include "rigsense/rig/dream_layout.hpp"
#include "rigsense/rig/node_people.hpp"
#include "rigsense/rig/preview.hpp"
#include "rigsense/rig/primitive_topics.hpp"
#include "rigsense/rig/skeleton_conversion.hpp"
#include "rigsense/rig/thresholds.hpp"
#include "runner_impl.hpp"

namespace rigsense::rig {
namespace fs = std::filesystem;
using nlohmann::json;

void Runner::Impl::record_latency(double latency_ms) {
  std::lock_guard<std::mutex> lock(status_mutex);
  latencies_ms.add(latency_ms);
  recent_latencies_ms.push_back(latency_ms);
  if (recent_latencies_ms.size() > 300) recent_latencies_ms.erase(recent_latencies_ms.begin());
}

PublishedPrimitiveArguments Runner::Impl::primitive_arguments() {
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
Message Runner::Impl::message_for(const EvaluatedPrimitive& p, double timestamp_s, const std::string& topic,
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
Message Runner::Impl::people_message(const world::WorldSnapshot& snapshot, double timestamp_s,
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

void Runner::Impl::publish_primitives(double timestamp_s, double frame_in_wall_s, const std::string& source) {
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
void Runner::Impl::publish_preview_if_due(const FrameSet& set) {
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
    if (frame.stream != world::StreamKind::colour || frame.image.empty()) continue;
    if (!due(preview_due_s[frame.sensor_id])) continue;
    const double started_s = monotonic_time_s();
    PreviewImage image;
    try {
      image = preview_image(frame.image, config.preview.max_width, config.preview.jpeg_quality);
    } catch (const InvalidArgument&) {
      continue;  // an image of another type (a corrupt frame's placeholder): no thumbnail this time
    }
    const double ms = (monotonic_time_s() - started_s) * 1e3;
    const std::string header = preview_header_json(frame.sensor_id, frame.capture_time_s, frame.image.size(),
                                                   image, ms, frame.corrupt);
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

void Runner::Impl::write_trajectory(const world::WorldSnapshot& snapshot, double timestamp_s) {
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
void Runner::Impl::flush_logs_if_due() {
  if (monotonic_time_s() - logs_flushed_s < 1.0) return;
  if (trajectory.is_open()) trajectory.flush();
  if (dream_log.is_open()) dream_log.flush();
  logs_flushed_s = monotonic_time_s();
}

void Runner::Impl::publish_node_results(const FrameSet& set) {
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

}  // namespace rigsense::rig
