#include "rigsense/rig/sources.hpp"

#include <algorithm>

namespace rigsense::rig {

void SourceConfig::check() const {
  require(!id.empty(), "sources[].id", "must name a sensor of the rig file");
  static const std::vector<std::string> kinds = {"video",  "freenect",  "openni2",
                                                 "replay", "synthetic", "tracker"};
  require(std::find(kinds.begin(), kinds.end(), kind) != kinds.end(), "sources[].kind",
          "must be one of video, freenect, openni2, replay, synthetic, tracker; got '", kind, "' for ", id);
  if (kind == "video") {
    require(device_index >= 0 || !uri.empty(), "sources[].uri",
            "a video source needs a device index or a uri (", id, ")");
  }
  if (kind == "replay")
    require(!uri.empty(), "sources[].uri", "a replay source needs the session folder (", id, ")");
  if (kind == "tracker") {
    require(!uri.empty(), "sources[].uri", "a tracker source needs the sender's endpoint (", id, ")");
    require(lost_after_s > 0, "sources[].lost_after_s", "must be positive, got ", lost_after_s);
    require(clock_probe_every_s > 0, "sources[].clock_probe_every_s", "must be positive, got ",
            clock_probe_every_s);
    for (const auto& stream : streams) {
      require(stream == "skeleton", "sources[].streams", "a tracker source delivers skeleton only, got '",
              stream, "' (", id, ")");
    }
  }
  require(people >= 1 && people <= 4, "sources[].people", "must be in [1, 4], got ", people, " (", id, ")");
  require(speed > 0, "sources[].speed", "must be positive, got ", speed);
  require(fps > 0 && fps <= 1000, "sources[].fps", "must be in (0, 1000], got ", fps);
  require(width > 0 && height > 0, "sources[].width", "must be positive, got ", width, "x", height);
  for (const auto& stream : streams) {
    require(stream == "colour" || stream == "depth" || stream == "audio" || stream == "skeleton",
            "sources[].streams", "unknown stream '", stream, "' (colour, depth, audio, skeleton)");
  }
  worker.check();
}

bool has_stream(const SourceConfig& config, const std::string& stream) {
  if (config.kind == "tracker") return stream == "skeleton";  // all a tracker can deliver
  return config.streams.empty() ||
         std::find(config.streams.begin(), config.streams.end(), stream) != config.streams.end();
}

std::unique_ptr<Source> make_source(const SourceConfig& config) {
  config.check();
  if (config.kind == "video") return make_video_source(config);
  if (config.kind == "freenect") return make_freenect_source(config);
  if (config.kind == "openni2") return make_openni2_source(config);
  if (config.kind == "replay") return make_replay_source(config);
  if (config.kind == "tracker") return make_tracker_source(config);
  return make_synthetic_source(config);
}

std::vector<std::string> compiled_drivers() {
  std::vector<std::string> drivers = {"video", "replay", "synthetic", "tracker"};
#ifdef RIGSENSE_HAVE_FREENECT
  drivers.push_back("freenect");
#endif
#ifdef RIGSENSE_HAVE_OPENNI2
  drivers.push_back("openni2");
#endif
  return drivers;
}

}  // namespace rigsense::rig
