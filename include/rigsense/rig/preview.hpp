#pragma once
// The runner's opt-in preview stream (issue 28, part 3): what a live view needs beyond the 25
// primitives. At `fps` (wall clock, whatever the replay speed) the runner publishes, on its PUB
// socket and not in the JSONL log:
//   /rigsense/preview/<sensor>  [topic, JSON header, JPEG]  each colour frame of the set, scaled
//                               down to at most max_width pixels wide (preview_image)
//   /rigsense/preview/scene     [topic, JSON]  the rig and the world state's 3-D contents with ids
//                               (scene_json): people, faces, gaze, objects, table, sound
// Encoding only at that rate keeps its cost on the pipeline thread small (docs/live-view.md has
// the measured figure).
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "rigsense/geometry/rig.hpp"
#include "rigsense/world/state.hpp"

namespace rigsense::rig {

struct PreviewOptions {
  bool enabled = false;   ///< off unless the config has a "preview" object
  double fps = 4;         ///< previews per second of wall time, in (0, 30]
  int max_width = 640;    ///< thumbnails wider than this are scaled down, in [32, 4096]
  int jpeg_quality = 75;  ///< in [10, 100]
  void check() const;
};

inline constexpr const char* kPreviewTopicPrefix = "/rigsense/preview/";
inline constexpr const char* kPreviewSceneTopic = "/rigsense/preview/scene";

struct PreviewImage {
  std::vector<unsigned char> jpeg;
  int width = 0, height = 0;  ///< of the thumbnail; pixel (u, v) of the frame is (u, v) * scale
  double scale = 1;           ///< thumbnail width / frame width
};

/// `bgr` (CV_8UC3) scaled to at most `max_width` wide (area interpolation) and JPEG-encoded.
/// Throws InvalidArgument for an image that is not 8-bit BGR or grey.
PreviewImage preview_image(const cv::Mat& bgr, int max_width, int jpeg_quality);

/// The header part of a /rigsense/preview/<sensor> message (one line of JSON).
std::string preview_header_json(const std::string& sensor, double timestamp_s, const cv::Size& frame_size,
                                const PreviewImage& image, double encode_ms, bool corrupt);

/// The /rigsense/preview/scene payload: {"timestamp_s", "rig" (rig_to_json's object), "people":
/// [{"id", "is_child", "unseen_s", "joints": 10 x [x, y, z] or null}], "faces", "head", "head_gaze"
/// {"origin", "direction"}, "eye_gaze", "eyes", "landmarks" {"camera", "sensor", "points_px"},
/// "objects" [{"id", "position"}], "table" [p0, p1, p2], "robot_head", "sound" {"horizontal_deg",
/// "vertical_deg", "level_db", "confidence"}, "selected_camera"}; metres, world frame. An entry
/// that is not valid, or older than `stale_after_s` of data time, is null.
std::string scene_json(const world::WorldSnapshot& snapshot, const geometry::Rig& rig, double timestamp_s,
                       double stale_after_s);

}  // namespace rigsense::rig
