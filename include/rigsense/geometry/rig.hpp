#pragma once
// The rig file: one JSON format for the whole project (docs/rig-file.md). Every sensor has its
// intrinsics and its pose in the world frame; depth sensors also the depth camera and
// colour_from_depth. Transforms are named by frames: x_in_world = world_from_sensor * x_in_sensor.
#include <optional>
#include <string>
#include <vector>

#include "rigsense/geometry/camera.hpp"
#include "rigsense/geometry/depth_image.hpp"
#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::geometry {

struct SensorCalibration {
  std::string id;                              ///< unique within the rig, e.g. "kinect0", "camera1"
  std::string kind;                            ///< "camera", "kinect_v1", "kinect_v2", "openni", ...
  PinholeCamera<double> colour;                ///< the colour (or only) camera
  std::optional<PinholeCamera<double>> depth;  ///< the depth camera, if any
  std::optional<RigidTransform<double>> colour_from_depth;  ///< how depth maps onto colour
  DepthEncoding depth_encoding;                             ///< how raw depth encodes metres
  RigidTransform<double> world_from_sensor;                 ///< pose of the colour camera in the world
  /// Report 001 §4.2's camera code for camID (0 middle, 1 left, 2 right); unset: cam_id_of() counts.
  std::optional<int> cam_id;
};

struct Rig {
  static constexpr int kFormatVersion = 1;
  int version = kFormatVersion;
  std::string world_frame = "kinect0";  ///< which sensor (or named frame) the world is
  std::vector<SensorCalibration> sensors;

  /// The sensor with this id; throws InvalidArgument naming the id and the ids there are.
  const SensorCalibration& sensor(const std::string& id) const;
  SensorCalibration& sensor(const std::string& id);
};

/// The camID of sensor `index` of the rig: its cam_id, else its place among the rig's cameras (kind
/// "camera") in file order; -1 for a sensor that is not a camera and has no cam_id.
int cam_id_of(const Rig& rig, int index);

/// Parses a rig from JSON text; `origin` names the source in error messages.
Rig parse_rig(const std::string& json_text, const std::string& origin = "<string>");
/// Reads a rig file; throws FileError naming the file and what is wrong in it.
Rig load_rig(const std::string& path);
std::string rig_to_json(const Rig& rig);
/// Writes the rig file (atomically: a temporary beside it, then renamed).
void save_rig(const Rig& rig, const std::string& path);

}  // namespace rigsense::geometry
