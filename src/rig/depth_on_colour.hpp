#pragma once
// Private to src/rig: a Kinect's depth on its colour grid, in metres (CV_32FC1, NaN where no
// reading), for the modules that read colour and depth together (objects, body_pose). Depth is
// registered by the rig file's depth camera and colour_from_depth (DepthToColourRegistration)
// when it has them; otherwise it must already be on the colour grid (as a simulated session's is).
#include <cstdint>
#include <optional>

#include "rigsense/geometry/register_depth.hpp"
#include "rigsense/geometry/rig.hpp"

namespace rigsense::rig {

class DepthOnColour {
 public:
  /// Empty when the depth is not on the colour grid and the rig cannot register it.
  cv::Mat metres(const geometry::SensorCalibration& sensor, const cv::Mat& raw, cv::Size colour_size) {
    if (sensor.depth && sensor.colour_from_depth) {
      if (!registration_) {
        geometry::RegistrationOptions options;
        options.encoding = sensor.depth_encoding;
        registration_.emplace(*sensor.depth, sensor.colour, *sensor.colour_from_depth, colour_size, options);
      }
      return registration_->register_depth(raw);
    }
    if (raw.size() != colour_size) return {};
    cv::Mat metres(raw.size(), CV_32FC1);
    if (raw.type() == CV_16UC1) {
      const geometry::RawDepthRange range(sensor.depth_encoding);
      for (int v = 0; v < raw.rows; ++v) {
        const auto* in = raw.ptr<std::uint16_t>(v);
        auto* out = metres.ptr<float>(v);
        for (int u = 0; u < raw.cols; ++u) out[u] = range.metres(in[u]);
      }
    } else {
      for (int v = 0; v < raw.rows; ++v) {
        const auto* in = raw.ptr<float>(v);
        auto* out = metres.ptr<float>(v);
        for (int u = 0; u < raw.cols; ++u)
          out[u] = geometry::valid_depth_or_nan(in[u], sensor.depth_encoding);
      }
    }
    return metres;
  }

 private:
  std::optional<geometry::DepthToColourRegistration> registration_;
};

}  // namespace rigsense::rig
