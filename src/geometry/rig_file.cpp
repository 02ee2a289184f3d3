#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rigsense/geometry/rig.hpp"

namespace rigsense::geometry {
namespace {

using nlohmann::json;

// Errors carry the JSON path ("sensors[1].intrinsics.fx") so the user can find the field.
[[noreturn]] void fail(const std::string& origin, const std::string& where, const std::string& what) {
  throw FileError(origin + ": " + where + ": " + what);
}

const json& field(const json& object, const char* key, const std::string& origin, const std::string& where) {
  if (!object.is_object()) fail(origin, where, "must be a JSON object");
  const auto it = object.find(key);
  if (it == object.end()) fail(origin, where, std::string("missing field '") + key + "'");
  return *it;
}

double number(const json& object, const char* key, const std::string& origin, const std::string& where,
              std::optional<double> fallback = std::nullopt) {
  if (fallback && (!object.is_object() || !object.contains(key))) return *fallback;
  const json& value = field(object, key, origin, where);
  if (!value.is_number()) fail(origin, where + "." + key, "must be a number");
  return value.get<double>();
}

PinholeCamera<double> parse_camera(const json& j, const std::string& origin, const std::string& where) {
  Intrinsics<double> K;
  K.width = int(number(j, "width", origin, where));
  K.height = int(number(j, "height", origin, where));
  K.fx = number(j, "fx", origin, where);
  K.fy = number(j, "fy", origin, where);
  K.cx = number(j, "cx", origin, where);
  K.cy = number(j, "cy", origin, where);
  K.skew = number(j, "skew", origin, where, 0.0);
  Distortion<double> distortion;
  if (j.contains("distortion")) {
    const json& d = j["distortion"];
    if (!d.is_array() || d.size() > 8)
      fail(origin, where + ".distortion", "must be an array of up to 8 numbers (k1 k2 p1 p2 k3 k4 k5 k6)");
    for (size_t i = 0; i < d.size(); ++i) {
      if (!d[i].is_number()) fail(origin, where + ".distortion", "must hold numbers only");
      distortion.coefficients[i] = d[i].get<double>();
    }
  }
  try {
    return PinholeCamera<double>(K, distortion);
  } catch (const InvalidArgument& e) {
    fail(origin, where, e.what());
  }
}

json camera_to_json(const PinholeCamera<double>& camera) {
  const auto& K = camera.intrinsics();
  json j = {{"width", K.width}, {"height", K.height}, {"fx", K.fx},    {"fy", K.fy},
            {"cx", K.cx},       {"cy", K.cy},         {"skew", K.skew}};
  j["distortion"] =
      std::vector<double>(camera.distortion().coefficients.begin(), camera.distortion().coefficients.end());
  return j;
}

RigidTransform<double> parse_transform(const json& j, const std::string& origin, const std::string& where) {
  const json& R = field(j, "R", origin, where);
  const json& t = field(j, "t", origin, where);
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  if (!R.is_array() || R.size() != 3) fail(origin, where + ".R", "must be a 3x3 array of rows");
  for (int r = 0; r < 3; ++r) {
    if (!R[r].is_array() || R[r].size() != 3) fail(origin, where + ".R", "must be a 3x3 array of rows");
    for (int c = 0; c < 3; ++c) {
      if (!R[r][c].is_number()) fail(origin, where + ".R", "must hold numbers only");
      rotation(r, c) = R[r][c].get<double>();
    }
  }
  if (!t.is_array() || t.size() != 3) fail(origin, where + ".t", "must be an array of 3 numbers (metres)");
  for (int i = 0; i < 3; ++i) {
    if (!t[i].is_number()) fail(origin, where + ".t", "must hold numbers only");
    translation(i) = t[i].get<double>();
  }
  try {
    // Calibrations printed to 5 decimals (report 001 Table 5.1) are orthonormal to ~1e-4 only.
    return RigidTransform<double>::from_approximate_rotation(rotation, translation);
  } catch (const InvalidArgument& e) {
    fail(origin, where, e.what());
  }
}

json transform_to_json(const RigidTransform<double>& T) {
  json R = json::array();
  for (int r = 0; r < 3; ++r) R.push_back({T.rotation()(r, 0), T.rotation()(r, 1), T.rotation()(r, 2)});
  return {{"R", R}, {"t", {T.translation().x(), T.translation().y(), T.translation().z()}}};
}

}  // namespace

const SensorCalibration& Rig::sensor(const std::string& id) const {
  for (const auto& s : sensors) {
    if (s.id == id) return s;
  }
  std::string known;
  for (const auto& s : sensors) known += (known.empty() ? "" : ", ") + s.id;
  throw InvalidArgument("sensor: no sensor '" + id + "' in the rig (it has: " + known + ")");
}

SensorCalibration& Rig::sensor(const std::string& id) {
  return const_cast<SensorCalibration&>(static_cast<const Rig&>(*this).sensor(id));
}

Rig parse_rig(const std::string& json_text, const std::string& origin) {
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::parse_error& e) {
    fail(origin, "byte " + std::to_string(e.byte), std::string("not valid JSON: ") + e.what());
  } catch (const json::exception& e) {  // a number out of range (1e309) is not a parse_error
    fail(origin, "JSON", std::string("not valid JSON: ") + e.what());
  }
  Rig rig;
  rig.version = int(number(root, "version", origin, "rig"));
  if (rig.version != Rig::kFormatVersion) {
    fail(origin, "rig.version",
         "unknown version " + std::to_string(rig.version) + " (this build reads version " +
             std::to_string(Rig::kFormatVersion) + ")");
  }
  if (root.contains("world_frame")) rig.world_frame = root["world_frame"].get<std::string>();
  const json& sensors = field(root, "sensors", origin, "rig");
  if (!sensors.is_array()) fail(origin, "rig.sensors", "must be an array");
  for (size_t i = 0; i < sensors.size(); ++i) {
    const std::string where = "sensors[" + std::to_string(i) + "]";
    const json& s = sensors[i];
    SensorCalibration sensor;
    const json& id = field(s, "id", origin, where);
    if (!id.is_string() || id.get<std::string>().empty())
      fail(origin, where + ".id", "must be a non-empty string");
    sensor.id = id.get<std::string>();
    for (const auto& other : rig.sensors) {
      if (other.id == sensor.id) fail(origin, where + ".id", "duplicate sensor id '" + sensor.id + "'");
    }
    sensor.kind = s.value("kind", std::string("camera"));
    sensor.colour = parse_camera(field(s, "intrinsics", origin, where), origin, where + ".intrinsics");
    if (s.contains("depth_intrinsics")) {
      sensor.depth = parse_camera(s["depth_intrinsics"], origin, where + ".depth_intrinsics");
    }
    if (s.contains("colour_from_depth")) {
      sensor.colour_from_depth =
          parse_transform(s["colour_from_depth"], origin, where + ".colour_from_depth");
    }
    sensor.depth_encoding.depth_scale = number(s, "depth_scale", origin, where, 1000.0);
    sensor.world_from_sensor =
        parse_transform(field(s, "world_from_sensor", origin, where), origin, where + ".world_from_sensor");
    if (s.contains("cam_id")) {
      if (!s["cam_id"].is_number_integer() || s["cam_id"].get<std::int64_t>() < 0)
        fail(origin, where + ".cam_id", "must be a non-negative integer (0 middle, 1 left, 2 right)");
      sensor.cam_id = int(s["cam_id"].get<std::int64_t>());
    }
    rig.sensors.push_back(std::move(sensor));
  }
  return rig;
}

int cam_id_of(const Rig& rig, int index) {
  require(index >= 0 && index < int(rig.sensors.size()), "index", "no sensor ", index, " in a rig of ",
          rig.sensors.size());
  const SensorCalibration& sensor = rig.sensors[std::size_t(index)];
  if (sensor.cam_id) return *sensor.cam_id;
  if (sensor.kind != "camera") return -1;
  int cameras_before = 0;
  for (int i = 0; i < index; ++i) cameras_before += rig.sensors[std::size_t(i)].kind == "camera" ? 1 : 0;
  return cameras_before;
}

Rig load_rig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path + ": cannot open the rig file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_rig(buffer.str(), path);
}

std::string rig_to_json(const Rig& rig) {
  json root = {{"version", rig.version}, {"world_frame", rig.world_frame}, {"sensors", json::array()}};
  for (const auto& s : rig.sensors) {
    json j = {{"id", s.id},
              {"kind", s.kind},
              {"intrinsics", camera_to_json(s.colour)},
              {"world_from_sensor", transform_to_json(s.world_from_sensor)},
              {"depth_scale", s.depth_encoding.depth_scale}};
    if (s.depth) j["depth_intrinsics"] = camera_to_json(*s.depth);
    if (s.colour_from_depth) j["colour_from_depth"] = transform_to_json(*s.colour_from_depth);
    if (s.cam_id) j["cam_id"] = *s.cam_id;
    root["sensors"].push_back(j);
  }
  return root.dump(2) + "\n";
}

void save_rig(const Rig& rig, const std::string& path) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary);
    if (!out) throw FileError(path + ": cannot write the rig file");
    out << rig_to_json(rig);
    if (!out.flush()) throw FileError(path + ": write failed");
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
    throw FileError(path + ": cannot replace the rig file");
}

}  // namespace rigsense::geometry
