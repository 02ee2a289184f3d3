#pragma once
// What a config file's "sources" entries become. Kinds:
//   video      OpenCV VideoCapture: a device index, a file, or a stream URL (rtsp://, http://)
//   freenect   Kinect v1 through libfreenect: colour, depth (11-bit, registered off), 4-channel audio
//   openni2    an OpenNI2 device (uri empty: the first one) or an .oni recording (uri: the file)
//   replay     a recorded session folder (docs/session-format.md), at recorded speed or flat out
//   synthetic  a deterministic test pattern and a walking skeleton, with fault injection
//   tracker    bodies from an external tracker over ZeroMQ (body_message.hpp): uri is its PUB
//              endpoint, clock_endpoint (optional) its REP for clock probes
// Drivers report a missing device by throwing SourceError from open(), so the worker shows
// "device not found" in status and retries with backoff.
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "rigsense/geometry/rigid_transform.hpp"
#include "rigsense/rig/source.hpp"
#include "rigsense/rig/source_worker.hpp"

namespace rigsense::rig {

/// What drives a source; the config names it (SourceConfig::kind), the code compares this.
enum class SourceKind { video, freenect, openni2, replay, synthetic, tracker };

/// The kind a config's name stands for; InvalidArgument naming the kinds for any other name.
SourceKind parse_source_kind(const std::string& name, const std::string& source_id = "");

struct SourceConfig {
  std::string id;         ///< the sensor id in the rig file
  std::string kind;       ///< video | freenect | openni2 | replay | synthetic | tracker
  std::string uri;        ///< video: file or URL; openni2: .oni file ("" = first device); replay: session
                          ///< folder; tracker: the sender's PUB endpoint
  int device_index = -1;  ///< video: camera index (>= 0 selects a device); freenect: device number
  bool realtime = true;   ///< files and replay: at recorded speed; false: as fast as possible
  double speed = 1.0;     ///< replay speed factor when realtime
  /// Streams this source delivers ("colour", "depth", "audio", "skeleton"); empty: all it has.
  std::vector<std::string> streams;
  SourceWorkerOptions worker;

  // replay only: every sensor of one session shares one time origin, so the threads stay in step
  double replay_origin_s =
      std::numeric_limits<double>::quiet_NaN();  ///< session time replayed first (NaN: own first)
  /// replay and synthetic: the monotonic time at which stream time 0 (a replay's replay_origin_s)
  /// plays; 0: when the source opens. The runner gives its replay and synthetic sources one, so
  /// their streams start in step: a flat-out synthetic stamps its frames from it, so two runs
  /// match the same frames into the same sets however the threads start.
  double start_monotonic_s = 0;
  double audio_block_s = 1.0 / 30;  ///< audio is delivered in blocks of this length
  /// replay: at the session's end, play it again from the start, its times moved on by the
  /// session's length (a sensor that stops recording early waits for the others), for ever.
  bool loop = false;

  // synthetic only
  double fps = 30;
  int width = 320, height = 240;
  std::uint32_t seed = 1;
  double duration_s = 0;               ///< 0: forever; else `ended` after this much stream time
  std::int64_t fail_after_frames = 0;  ///< > 0: the device "unplugs" after this many frames
  std::int64_t corrupt_every = 0;      ///< > 0: every k-th frame arrives corrupt
  double clock_offset_s = 0;           ///< added to capture times: a node's skewed wall clock
  geometry::RigidTransform<double> world_from_sensor;  ///< where the synthetic skeleton is seen from
  int people = 1;  ///< 1: the walking person (synthetic_person.hpp); more: seated adults beside them

  // tracker only
  std::string clock_endpoint;  ///< the sender's REP answering {"cmd": "time"} ("": clock from the messages)
  double lost_after_s = 1.0;   ///< no valid message for this long: the tracker is reported lost
  double clock_probe_every_s = 0.5;

  /// `kind` as a SourceKind (InvalidArgument when it names none).
  SourceKind source_kind() const { return parse_source_kind(kind, id); }
  void check() const;
};

bool has_stream(const SourceConfig& config, const std::string& stream);

std::unique_ptr<Source> make_source(const SourceConfig& config);
std::unique_ptr<Source> make_video_source(const SourceConfig& config);
std::unique_ptr<Source> make_synthetic_source(const SourceConfig& config);
std::unique_ptr<Source> make_freenect_source(const SourceConfig& config);
std::unique_ptr<Source> make_openni2_source(const SourceConfig& config);
std::unique_ptr<Source> make_replay_source(const SourceConfig& config);
std::unique_ptr<Source> make_tracker_source(const SourceConfig& config);

/// Which optional drivers this build has ("freenect", "openni2"), for --help and status.
std::vector<std::string> compiled_drivers();

}  // namespace rigsense::rig
