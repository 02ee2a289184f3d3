#pragma once
// Writes a session folder (docs/session-format.md) as it is recorded: every frame's image is
// written, then its index line appended and flushed, so a recording cut off at any moment reads
// back up to its last complete frame. The manifest is rewritten (atomically) whenever a stream
// appears. Thread-safe: several recording threads may share one writer.
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rigsense/geometry/rig.hpp"
#include "rigsense/world/session.hpp"
#include "rigsense/world/skeleton.hpp"

namespace rigsense::world {

struct SessionWriterOptions {
  std::string name = "session";
  std::string colour_format = "jpg";  ///< "jpg" (small) or "png" (lossless)
  int jpeg_quality = 90;              ///< 1..100
  double duration_s = 0;              ///< declared duration (0: unknown), written to the manifest
  /// Throws InvalidArgument naming the field.
  void check() const;
};

class SessionWriter {
 public:
  /// Creates `directory` (it must not hold a session.json already) and writes the rig file and
  /// the manifest. Throws FileError when the folder cannot be written.
  SessionWriter(const std::filesystem::path& directory, const geometry::Rig& rig,
                const SessionWriterOptions& options = {});
  ~SessionWriter();
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  /// 8-bit BGR (or grey) image of a sensor at a time; timestamps must increase per stream.
  void add_colour(const std::string& sensor, double timestamp_s, const cv::Mat& image);
  /// 16-bit depth image (raw units, the sensor's depth_scale per metre) as a 16-bit PNG.
  void add_depth(const std::string& sensor, double timestamp_s, const cv::Mat& depth);
  /// A block of audio, (frames, channels) CV_32F in [-1, 1] or CV_16S; the first block fixes the
  /// rate, the channel count and the start time (later start times are ignored: blocks are contiguous).
  void add_audio(const std::string& sensor, double start_timestamp_s, const cv::Mat& samples,
                 int sample_rate_hz);
  /// A skeleton in the sensor's frame.
  /// One instant of a skeleton stream: the primary body, then every other body of `bodies_in_sensor`
  /// (one row each, with its id; a body with the primary's id is the primary and not repeated).
  void add_skeleton(const std::string& sensor, double timestamp_s, const Skeleton& skeleton_in_sensor,
                    const std::vector<Skeleton>& bodies_in_sensor = {});
  /// A row of a results log (or ground truth) named e.g. "results/getArmAngle"; the first row fixes
  /// the columns, later rows must have as many values.
  void add_log(const std::string& name, double timestamp_s, const std::vector<double>& values,
               const std::vector<std::string>& columns);
  /// Sets the declared duration written to the manifest.
  void set_duration(double duration_s);
  /// Flushes and closes every stream and rewrites the manifest; the destructor calls it.
  void close();

  const std::filesystem::path& directory() const { return root_; }

 private:
  struct OpenStream;
  OpenStream& stream(const std::string& key);
  OpenStream& open_frame_stream(const std::string& sensor, StreamKind kind);
  void require_sensor(const std::string& sensor) const;
  void write_manifest();

  std::filesystem::path root_;
  geometry::Rig rig_;
  SessionWriterOptions options_;
  std::mutex mutex_;
  std::vector<std::string> order_;  ///< stream keys in the order they appeared
  std::map<std::string, std::unique_ptr<OpenStream>> streams_;
  bool closed_ = false;
};

}  // namespace rigsense::world
