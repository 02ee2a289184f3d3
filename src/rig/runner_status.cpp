#include <algorithm>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rigsense/rig/thresholds.hpp"
#include "runner_impl.hpp"

namespace rigsense::rig {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
double percentile(std::vector<double> values, double q) {
  if (values.empty()) return std::nan("");
  const auto k = std::size_t(std::clamp(q, 0.0, 1.0) * double(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
  return values[k];
}
}  // namespace

std::string Runner::Impl::handle(const std::string& request) {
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

std::string Runner::Impl::status_json() const {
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
        {"last_message_age_s", n.messages > 0 ? json(wall_time_s() - n.last_arrival_wall_s) : json(nullptr)},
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
    j["recording"] = {{"folder", config.record_dir},          {"written", recorder->written()},
                      {"failed", recorder->failed()},         {"dropped", recorder->dropped()},
                      {"last_error", recorder->last_error()}, {"close_error", recorder->close_error()},
                      {"complete", recorder->complete()}};
  }
  return j.dump(-1, ' ', false, json::error_handler_t::replace);  // an event may quote odd bytes
}

std::string Runner::Impl::status_line() const {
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

}  // namespace rigsense::rig
