#pragma once
// What the face modules (camera_selection, gaze) read of a frame set: the usable colour frames of
// the rig's cameras (sensor kind "camera"), keyed by sensor id. Corrupt and empty frames are left
// out, so a camera whose frame is bad this set counts as a camera without a face.
#include <map>
#include <string>

#include "rigsense/geometry/rig.hpp"
#include "rigsense/rig/stream_matcher.hpp"

namespace rigsense::rig {

inline std::map<std::string, const Frame*> camera_images(const FrameSet& set, const geometry::Rig& rig) {
  std::map<std::string, const Frame*> out;
  for (const auto& [key, frame] : set.frames) {
    if (frame.stream != world::StreamKind::colour || frame.corrupt || frame.image.empty()) continue;
    if (rig.sensor(frame.sensor_id).kind == "camera") out[frame.sensor_id] = &frame;
  }
  return out;
}

}  // namespace rigsense::rig
