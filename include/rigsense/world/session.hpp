#pragma once
// A recorded session: a folder with a manifest (session.json), the rig file, and per sensor its
// streams with per-frame timestamps (docs/session-format.md). The reader replays what is valid
// and lists what it skipped (file and line) instead of failing on the first bad frame; it throws
// FileError only where nothing can be replayed (no manifest, unknown version, unreadable rig).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rigsense/geometry/rig.hpp"
#include "rigsense/world/skeleton.hpp"

namespace rigsense::world {

inline constexpr int kSessionFormatVersion = 1;
inline constexpr const char* kSessionManifest = "session.json";
inline constexpr const char* kSessionFormatName = "rigsense-session";

enum class StreamKind { colour, depth, audio, skeleton, log };

/// "colour", "depth", "audio", "skeleton", "log": the stream's name in the session manifest and in
/// the runner's stream keys ("kinect0/depth"). Inline so frames need nothing compiled from the
/// session reader.
inline const char* stream_name(StreamKind kind) {
  switch (kind) {
    case StreamKind::colour:
      return "colour";
    case StreamKind::depth:
      return "depth";
    case StreamKind::audio:
      return "audio";
    case StreamKind::skeleton:
      return "skeleton";
    case StreamKind::log:
      return "log";
  }
  return "unknown";
}
inline std::string to_string(StreamKind kind) { return stream_name(kind); }
/// Throws InvalidArgument naming the text and the kinds there are.
StreamKind stream_kind_from_string(const std::string& text);

/// One thing the reader skipped, with where it is (line 0: the whole file).
struct SessionIssue {
  std::string file;  ///< path of the offending file
  int line = 0;      ///< 1-based line in that file, 0 when the issue concerns the whole file
  std::string message;
  /// "file:line: message" (or "file: message" for line 0).
  std::string to_string() const;
};

/// One image of a colour or depth stream.
struct FrameEntry {
  std::int64_t index = 0;      ///< frame number as recorded
  double timestamp_s = 0;      ///< session clock, seconds
  std::filesystem::path file;  ///< absolute path of the image
};

/// A multichannel WAV stream.
struct AudioInfo {
  std::filesystem::path file;
  int sample_rate_hz = 0;
  int channels = 0;
  std::int64_t frames = 0;       ///< complete sample frames present in the file
  double start_timestamp_s = 0;  ///< session time of the first sample
};

/// One instant of a skeleton stream: joints in the sensor's frame, metres. A stream with a
/// body_id column holds one row per body seen at that instant; the first row is the primary body.
/// (Not SkeletonSample: that name is the world state's V29 history entry, world frame, entries.hpp.)
struct SessionSkeletonSample {
  double timestamp_s = 0;
  Skeleton skeleton_in_sensor;             ///< the primary body (the only one in a file without body ids)
  std::vector<Skeleton> bodies_in_sensor;  ///< every body of the instant (ids from the file); empty
                                           ///< in a file without body ids
};

/// One row of a results log (or ground truth): values in the columns of the log.
struct LogRow {
  double timestamp_s = 0;
  std::vector<double> values;
};

struct Stream {
  std::string sensor;  ///< sensor id in the rig; empty for session-level logs
  StreamKind kind = StreamKind::colour;
  std::string name;  ///< logs: their name ("ground_truth/getArmAngle"); others: "<sensor>/<kind>"
  std::filesystem::path index_file;  ///< the CSV (or, for audio, the WAV) this stream was read from
  std::vector<FrameEntry> frames;    ///< colour, depth
  std::optional<AudioInfo> audio;    ///< audio
  std::vector<SessionSkeletonSample> skeletons;  ///< skeleton
  std::vector<std::string> columns;              ///< log: value column names (after timestamp_s)
  std::vector<LogRow> rows;                      ///< log

  /// Number of timestamped items (frames, skeletons, rows; audio: sample frames).
  std::size_t size() const;
};

struct Session {
  int version = kSessionFormatVersion;
  std::filesystem::path root;
  std::string name;
  geometry::Rig rig;
  double duration_s = 0;  ///< as declared by the writer (0 when unknown)
  std::vector<Stream> streams;
  std::vector<SessionIssue> issues;  ///< what was skipped and why; empty for a clean session

  /// The stream of this sensor and kind (and name, for logs); nullptr when absent.
  const Stream* find(const std::string& sensor, StreamKind kind) const;
  const Stream* find_log(const std::string& name) const;
};

struct SessionReadOptions {
  /// Decode the last image of every colour/depth stream and drop it if it does not decode
  /// (a recording cut off while writing it). Costs one decode per stream.
  bool verify_last_frame = true;
  /// Check that every image named in an index exists (one stat per frame).
  bool check_frame_files = true;
  /// Throw FileError when a listed stream is missing instead of skipping it.
  bool require_all_streams = false;
  void check() const {}
};

/// Reads the manifest, the rig and every stream index. Throws FileError (naming the file and the
/// line) when the manifest is missing or malformed, its version unknown, or the rig unreadable;
/// everything else that is wrong is skipped and listed in Session::issues.
Session open_session(const std::filesystem::path& directory, const SessionReadOptions& options = {});

/// The colour image of a frame (8-bit BGR); throws FileError naming the file.
cv::Mat read_colour(const FrameEntry& frame);
/// The depth image of a frame (16-bit, raw units of the sensor's depth_scale); throws FileError.
cv::Mat read_depth(const FrameEntry& frame);

/// The samples of an audio stream: (frames, channels) float32 in [-1, 1].
struct AudioClip {
  int sample_rate_hz = 0;
  double start_timestamp_s = 0;
  cv::Mat samples;  ///< CV_32F, one row per sample frame, one column per channel
};
AudioClip read_audio(const AudioInfo& audio);

}  // namespace rigsense::world
