#pragma once
// One sample of one stream of one sensor, as a source thread hands it to the runner.
// Three times per frame (report 001 §5.1: streams are matched by time):
//   capture_time_s  the clock streams are matched on: the session's clock on replay, the host's
//                   wall clock at grab for live sensors (their own counters do not share a clock);
//   device_time_s   the sensor's own timestamp where it has one (freenect's 60 MHz counter in
//                   seconds, OpenNI's microseconds, a file's position), NaN otherwise;
//   host_time_s     host wall clock when the frame left the driver: frame-in for latencies.
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "rigsense/world/session.hpp"  // StreamKind and stream_name, shared with the session format
#include "rigsense/world/skeleton.hpp"

namespace rigsense::rig {

struct Frame {
  std::string sensor_id;  ///< the rig file's sensor id ("camera0", "kinect0", ...)
  world::StreamKind stream = world::StreamKind::colour;
  std::int64_t sequence = 0;  ///< per-stream counter from the source, gaps mean lost frames
  double capture_time_s = 0;
  double device_time_s = std::numeric_limits<double>::quiet_NaN();
  double host_time_s = 0;
  cv::Mat image;  ///< colour: CV_8UC3 BGR; depth: CV_16UC1 raw units (rig file's depth_scale)
  cv::Mat audio;  ///< CV_32FC1, samples x channels, in [-1, 1]
  int audio_rate_hz = 0;
  /// skeleton: the 10 upper-body joints of report 001 §3.2 in the sensor frame, metres: the
  /// sensor's primary body (the one a session's skeleton stream records).
  world::Skeleton skeleton_in_sensor;
  /// skeleton: every body the sensor sees (ids: the sensor's body ids), when the source knows more
  /// than one (a tracker); empty means skeleton_in_sensor is all there is.
  std::vector<world::Skeleton> bodies_in_sensor;
  bool corrupt = false;  ///< the source could not decode it; kept so the drop is counted, not hidden

  /// "kinect0/depth": the key streams are matched and reported by.
  std::string stream_key() const { return sensor_id + "/" + world::stream_name(stream); }
};

}  // namespace rigsense::rig
