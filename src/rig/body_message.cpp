#include "rigsense/rig/body_message.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace rigsense::rig {
namespace {
using nlohmann::json;

[[noreturn]] void malformed(const std::string& field, const std::string& what) {
  throw InvalidArgument("body message: " + field + ": " + what);
}

double number_at(const json& j, const char* field) {
  const auto it = j.find(field);
  if (it == j.end()) malformed(field, "missing");
  if (!it->is_number()) malformed(field, "must be a number, got " + std::string(it->type_name()));
  const double value = it->get<double>();
  if (!std::isfinite(value)) malformed(field, "must be finite");
  return value;
}

body::TrackingState tracking_from(const json& j, const std::string& where) {
  if (j.is_number_integer()) {
    const auto value = j.get<std::int64_t>();
    if (value < 0 || value > 2) malformed(where, "must be 0, 1 or 2, got " + std::to_string(value));
    return body::TrackingState(value);
  }
  if (j.is_string()) {
    const auto name = j.get<std::string>();
    if (name == "tracked") return body::TrackingState::tracked;
    if (name == "inferred") return body::TrackingState::inferred;
    if (name == "not_tracked") return body::TrackingState::not_tracked;
    malformed(where, "must be tracked, inferred or not_tracked, got '" + name + "'");
  }
  malformed(where, "must be a name or 0/1/2, got " + std::string(j.type_name()));
}

/// The joint's state from its confidence (the message's rule: >= 0.5 tracked, > 0 inferred).
body::TrackingState state_of(double confidence) {
  if (confidence >= 0.5) return body::TrackingState::tracked;
  return confidence > 0 ? body::TrackingState::inferred : body::TrackingState::not_tracked;
}

/// Reads one joint into `skeleton`; returns an empty string or why it was left out.
std::string read_joint(const std::string& name, const json& value, body::Skeleton& skeleton) {
  const int index = body::joint_index_by_name(skeleton.joint_set, name);
  if (index < 0) return "unknown joint of " + body::joint_set_name(skeleton.joint_set);
  if (!value.is_array() || (value.size() != 3 && value.size() != 4))
    return "must be [x, y, z] or [x, y, z, confidence]";
  double v[4] = {0, 0, 0, 1};
  for (std::size_t i = 0; i < value.size(); ++i) {
    if (!value[i].is_number()) return "element " + std::to_string(i) + " is not a number";
    v[i] = value[i].get<double>();
    if (!std::isfinite(v[i])) return "element " + std::to_string(i) + " is not finite";
  }
  if (v[3] < 0 || v[3] > 1) return "confidence must be in [0, 1]";
  const body::TrackingState state = state_of(v[3]);
  if (state == body::TrackingState::not_tracked) return {};  // sent, but the tracker has no position
  skeleton.set(index, Eigen::Vector3d(v[0], v[1], v[2]), state, v[3]);
  return {};
}

}  // namespace

const char* tracking_state_name(body::TrackingState state) {
  switch (state) {
    case body::TrackingState::tracked:
      return "tracked";
    case body::TrackingState::inferred:
      return "inferred";
    case body::TrackingState::not_tracked:
      return "not_tracked";
  }
  return "not_tracked";
}

BodyMessage parse_body_message(std::string_view payload) {
  json j;
  try {
    j = json::parse(payload.begin(), payload.end());
  } catch (const json::exception& e) {
    malformed("payload", std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) malformed("payload", "must be a JSON object, got " + std::string(j.type_name()));
  BodyMessage out;
  try {
    const auto sensor = j.find("sensor");
    if (sensor == j.end() || !sensor->is_string() || sensor->get<std::string>().empty())
      malformed("sensor", "must be the rig's sensor id (a non-empty string)");
    out.sensor = sensor->get<std::string>();
    out.time_s = number_at(j, "time_s");
    if (j.contains("device_time_s") && !j["device_time_s"].is_null())
      out.device_time_s = number_at(j, "device_time_s");
    if (j.contains("sequence")) {
      if (!j["sequence"].is_number_integer()) malformed("sequence", "must be an integer");
      out.sequence = j["sequence"].get<std::int64_t>();
    }
    const auto set = j.find("joint_set");
    if (set == j.end() || !set->is_string())
      malformed("joint_set", "missing (kinect_v1, kinect_v2, azure_kinect, upper_body)");
    try {
      out.joint_set = body::joint_set_from_name(set->get<std::string>(), "joint_set");
    } catch (const InvalidArgument& e) {
      malformed("joint_set", e.what());
    }
    const auto bodies = j.find("bodies");
    if (bodies == j.end() || !bodies->is_array())
      malformed("bodies", "must be a list (empty when nobody is seen)");
    const auto drop = [&](const std::string& where, const std::string& why) {
      if (out.dropped++ == 0) out.note = where + ": " + why;
    };
    for (std::size_t b = 0; b < bodies->size(); ++b) {
      const json& item = (*bodies)[b];
      const std::string where = "bodies[" + std::to_string(b) + "]";
      if (!item.is_object() || !item.contains("joints") || !item["joints"].is_object()) {
        drop(where, "must be an object with a \"joints\" object");
        continue;
      }
      TrackedBody tracked;
      if (item.contains("id")) {
        if (!item["id"].is_number_integer()) {
          drop(where + ".id", "must be an integer");
          continue;
        }
        tracked.id = int(item["id"].get<std::int64_t>());
      } else {
        tracked.id = int(b);
      }
      if (item.contains("tracking")) {
        try {
          tracked.tracking = tracking_from(item["tracking"], where + ".tracking");
        } catch (const InvalidArgument& e) {
          drop(where + ".tracking", e.what());
          continue;
        }
      }
      tracked.skeleton_in_sensor = body::Skeleton(out.joint_set, out.time_s, tracked.id);
      for (const auto& [name, value] : item["joints"].items()) {
        const std::string why = read_joint(name, value, tracked.skeleton_in_sensor);
        if (!why.empty()) drop(where + ".joints." + name, why);
      }
      out.bodies.push_back(std::move(tracked));
    }
  } catch (const InvalidArgument&) {
    throw;
  } catch (const std::exception& e) {
    malformed("payload", e.what());  // a json type_error we did not foresee: still malformed, never a crash
  }
  return out;
}

std::string body_message_json(const BodyMessage& message) {
  json bodies = json::array();
  for (const auto& b : message.bodies) {
    json joints = json::object();
    const auto& s = b.skeleton_in_sensor;
    for (int i = 0; i < s.size(); ++i) {
      if (!s.usable(i)) continue;
      joints[body::joint_name(s.joint_set, i)] = {s.positions_m(i, 0), s.positions_m(i, 1),
                                                  s.positions_m(i, 2), s.confidence(i)};
    }
    bodies.push_back({{"id", b.id}, {"tracking", tracking_state_name(b.tracking)}, {"joints", joints}});
  }
  json j{{"sensor", message.sensor},
         {"time_s", message.time_s},
         {"joint_set", body::joint_set_name(message.joint_set)},
         {"bodies", bodies}};
  if (std::isfinite(message.device_time_s)) j["device_time_s"] = message.device_time_s;
  if (message.sequence >= 0) j["sequence"] = message.sequence;
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace rigsense::rig
