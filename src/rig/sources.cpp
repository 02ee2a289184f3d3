#include "rigsense/rig/sources.hpp"

#include <algorithm>

namespace rigsense::rig {

SourceKind parse_source_kind(const std::string& name, const std::string& source_id) {
  static const std::pair<const char*, SourceKind> kKinds[] = {
      {"video", SourceKind::video},   {"freenect", SourceKind::freenect},   {"openni2", SourceKind::openni2},
      {"replay", SourceKind::replay}, {"synthetic", SourceKind::synthetic}, {"tracker", SourceKind::tracker}};
  for (const auto& [known, kind] : kKinds) {
    if (name == known) return kind;
  }
  require(false, "sources[].kind",
          "must be one of video, freenect, openni2, replay, synthetic, tracker; got '", name, "' for ",
          source_id);
  return SourceKind::synthetic;  // not reached
}

void SourceConfig::check() const {
  require(!id.empty(), "sources[].id", "must name a sensor of the rig file");
  const SourceKind k = source_kind();
  if (k == SourceKind::video) {
    require(device_index >= 0 || !uri.empty(), "sources[].uri",
            "a video source needs a device index or a uri (", id, ")");
  }
  if (k == SourceKind::replay)
    require(!uri.empty(), "sources[].uri", "a replay source needs the session folder (", id, ")");
  if (k == SourceKind::tracker) {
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
  if (config.source_kind() == SourceKind::tracker) return stream == "skeleton";  // all a tracker can deliver
  return config.streams.empty() ||
         std::find(config.streams.begin(), config.streams.end(), stream) != config.streams.end();
}

std::unique_ptr<Source> make_source(const SourceConfig& config) {
  config.check();
  switch (config.source_kind()) {
    case SourceKind::video:
      return make_video_source(config);
    case SourceKind::freenect:
      return make_freenect_source(config);
    case SourceKind::openni2:
      return make_openni2_source(config);
    case SourceKind::replay:
      return make_replay_source(config);
    case SourceKind::tracker:
      return make_tracker_source(config);
    case SourceKind::synthetic:
      break;
  }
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
