// Writing a session folder as it is recorded (docs/session-format.md).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "rigsense/core/errors.hpp"
#include "rigsense/world/session_wav.hpp"
#include "rigsense/world/session_writer.hpp"

namespace rigsense::world {
namespace fs = std::filesystem;
using nlohmann::json;

void SessionWriterOptions::check() const {
  require(colour_format == "jpg" || colour_format == "png", "colour_format",
          "must be \"jpg\" or \"png\", got \"", colour_format, "\"");
  require(jpeg_quality >= 1 && jpeg_quality <= 100, "jpeg_quality", "must be in 1..100, got ", jpeg_quality);
  require(std::isfinite(duration_s) && duration_s >= 0, "duration_s", "must be finite and >= 0, got ",
          duration_s);
  require(!name.empty(), "name", "must not be empty");
}

/// An index (or log) file that takes each line whole or not at all. Opened O_APPEND, so every write
/// lands at the file's end: after a failed line is cut back (ftruncate to the size before it), the
/// next one follows the last complete line. A std::ofstream did not: its position stayed past the
/// cut (its seekp failed with the unwritten bytes still buffered), and the next line left a hole of
/// NUL bytes that replay skipped as malformed lines.
class IndexFile {
 public:
  IndexFile() = default;
  IndexFile(const IndexFile&) = delete;
  IndexFile& operator=(const IndexFile&) = delete;
  ~IndexFile() { close(); }
  /// Creates (or empties) `path`; false when it cannot be opened.
  bool open(const fs::path& path) {
    path_ = path;
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
    size_ = 0;
    return fd_ >= 0;
  }
  bool is_open() const { return fd_ >= 0; }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  /// Appends `text` whole, or throws FileError (naming the file and why) with the file cut back
  /// to where it was, so the next line is not glued to half of this one.
  void append(const std::string& text) {
    int error = fd_ < 0 ? EBADF : 0;
    std::size_t done = 0;
    while (!error && done < text.size()) {
      const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
      if (n > 0) {
        done += std::size_t(n);
      } else if (n < 0 && errno != EINTR) {
        error = errno;
      } else if (n == 0) {
        error = ENOSPC;
      }
    }
    if (!error) {
      size_ += done;
      return;
    }
    // shrinking a file needs no space; were it to fail, a reader skips the half line and says so
    if (done > 0) (void)::ftruncate(fd_, off_t(size_));
    throw FileError(path_.string() + ": cannot write the index line (" + std::strerror(error) + ")");
  }

 private:
  fs::path path_;
  int fd_ = -1;
  std::uintmax_t size_ = 0;  ///< bytes of complete lines in the file
};

struct SessionWriter::OpenStream {
  std::string sensor;
  StreamKind kind = StreamKind::colour;
  std::string name;
  std::string relative;  ///< index (or WAV) path relative to the session root
  IndexFile index;
  std::unique_ptr<WavWriter> wav;
  double audio_start_s = 0;
  std::int64_t count = 0;
  std::optional<double> first_timestamp_s, last_timestamp_s;
  std::int64_t audio_frames = 0;
  std::string audio_stopped;  ///< why the audio recording stopped ("" while it goes on)
  int audio_rate_hz = 0;
  std::size_t columns = 0;
};

namespace {

std::string number_text(double value) {
  if (std::isnan(value)) return "nan";
  std::ostringstream out;
  out << std::setprecision(10) << value;
  return out.str();
}

/// Replaces `path` by `text` through path.tmp and a rename: the file is the old text or the new,
/// never half of one. When the temporary cannot be written (a full disk) it is removed, and the
/// file keeps its previous text; FileError names it and why.
void write_text_atomically(const fs::path& path, const std::string& text) {
  const fs::path temporary = path.string() + ".tmp";
  std::error_code error;
  bool written = false;
  {
    std::ofstream out(temporary);
    written = out && (out << text) && out.flush();
  }
  const std::string reason = std::strerror(errno ? errno : EIO);
  if (written) fs::rename(temporary, path, error);
  if (written && !error) return;
  std::error_code ignored;
  fs::remove(temporary, ignored);
  throw FileError(path.string() + (written ? ": cannot replace (" + error.message() + ")"
                                           : ": cannot write (" + reason + "); it keeps its previous text"));
}

/// Writes `bytes` to `path` whole or not at all: a full disk once left 0-byte PNGs that the
/// index pointed at. A failed file is removed; FileError names it and why.
void write_file_whole(const fs::path& path, const std::vector<uchar>& bytes) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  bool written = file && std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  const std::string reason = std::strerror(errno);
  if (file) written = std::fclose(file) == 0 && written;
  if (written) return;
  std::error_code ignored;
  fs::remove(path, ignored);
  throw FileError(path.string() + ": cannot write (" + reason + ")");
}

/// The stream's timestamps must not go backwards; records its first and last.
void require_increasing(std::optional<double>& first, std::optional<double>& last, double timestamp_s,
                        const std::string& stream) {
  require(std::isfinite(timestamp_s), "timestamp_s", "must be finite (stream ", stream, ")");
  require(!last || timestamp_s >= *last, "timestamp_s", "goes backwards in stream ", stream, ": ",
          timestamp_s, " s after ", last.value_or(0.0), " s");
  if (!first) first = timestamp_s;
  last = timestamp_s;
}

}  // namespace

SessionWriter::SessionWriter(const fs::path& directory, const geometry::Rig& rig,
                             const SessionWriterOptions& options)
    : root_(fs::absolute(directory)), rig_(rig), options_(options) {
  options_.check();
  std::error_code error;
  fs::create_directories(root_, error);
  if (error) throw FileError(root_.string() + ": cannot create the session folder (" + error.message() + ")");
  if (fs::exists(root_ / kSessionManifest)) {
    throw FileError((root_ / kSessionManifest).string() +
                    ": a session is already recorded here; choose a new folder");
  }
  // A folder that holds anything else is not written into either: the session's index files
  // (camera0/colour.csv, ...) would replace files of the same name without a word.
  if (fs::directory_iterator(root_) != fs::directory_iterator()) {
    throw FileError(root_.string() + ": the folder holds files already (" +
                    fs::directory_iterator(root_)->path().filename().string() +
                    ", ...); a session is recorded into a new or empty folder");
  }
  geometry::save_rig(rig_, (root_ / "rig.json").string());
  write_manifest();
}

SessionWriter::~SessionWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() explicitly to see write errors.
  }
}

void SessionWriter::require_sensor(const std::string& sensor) const {
  (void)rig_.sensor(sensor);  // throws InvalidArgument naming the sensor and those the rig has
}

SessionWriter::OpenStream& SessionWriter::stream(const std::string& key) { return *streams_.at(key); }

SessionWriter::OpenStream& SessionWriter::open_frame_stream(const std::string& sensor, StreamKind kind) {
  const std::string key = sensor + "/" + to_string(kind);
  auto it = streams_.find(key);
  if (it != streams_.end()) return *it->second;
  require_sensor(sensor);
  auto s = std::make_unique<OpenStream>();
  s->sensor = sensor;
  s->kind = kind;
  s->name = key;
  s->relative = key + ".csv";
  fs::create_directories(root_ / key);
  if (!s->index.open(root_ / s->relative))
    throw FileError((root_ / s->relative).string() + ": cannot create the stream index");
  std::string header = "frame,timestamp_s,file\n";
  if (kind == StreamKind::skeleton) {
    header = "timestamp_s,tracked,body_id";
    for (const auto& name : kJointNames) {
      const std::string joint(name);
      header += "," + joint + "_x," + joint + "_y," + joint + "_z";
    }
    header += '\n';
  }
  s->index.append(header);
  order_.push_back(key);
  streams_[key] = std::move(s);
  write_manifest();
  return *streams_[key];
}

void SessionWriter::add_colour(const std::string& sensor, double timestamp_s, const cv::Mat& image) {
  require(!image.empty() && image.depth() == CV_8U && (image.channels() == 3 || image.channels() == 1),
          "image", "must be a non-empty 8-bit BGR or grey image");
  std::lock_guard<std::mutex> lock(mutex_);
  require(!closed_, "writer", "is closed");
  OpenStream& s = open_frame_stream(sensor, StreamKind::colour);
  require_increasing(s.first_timestamp_s, s.last_timestamp_s, timestamp_s, s.name);
  char file[32];
  std::snprintf(file, sizeof file, "%06lld.%s", static_cast<long long>(s.count),
                options_.colour_format.c_str());
  std::vector<int> parameters;
  if (options_.colour_format == "jpg") parameters = {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality};
  const fs::path path = root_ / s.name / file;
  std::vector<uchar> bytes;
  if (!cv::imencode("." + options_.colour_format, image, bytes, parameters))
    throw FileError(path.string() + ": cannot encode the image");
  write_file_whole(path, bytes);
  // The index line goes last: a reader never sees a frame whose image is not complete.
  s.index.append(std::to_string(s.count) + ',' + number_text(timestamp_s) + ",colour/" + file + '\n');
  ++s.count;
}

void SessionWriter::add_depth(const std::string& sensor, double timestamp_s, const cv::Mat& depth) {
  require(!depth.empty() && depth.type() == CV_16UC1, "depth",
          "must be a non-empty 16-bit single-channel image");
  std::lock_guard<std::mutex> lock(mutex_);
  require(!closed_, "writer", "is closed");
  OpenStream& s = open_frame_stream(sensor, StreamKind::depth);
  require_increasing(s.first_timestamp_s, s.last_timestamp_s, timestamp_s, s.name);
  char file[32];
  std::snprintf(file, sizeof file, "%06lld.png", static_cast<long long>(s.count));
  const fs::path path = root_ / s.name / file;
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", depth, bytes)) throw FileError(path.string() + ": cannot encode the depth image");
  write_file_whole(path, bytes);
  s.index.append(std::to_string(s.count) + ',' + number_text(timestamp_s) + ",depth/" + file + '\n');
  ++s.count;
}

void SessionWriter::add_audio(const std::string& sensor, double start_timestamp_s, const cv::Mat& samples,
                              int sample_rate_hz) {
  std::lock_guard<std::mutex> lock(mutex_);
  require(!closed_, "writer", "is closed");
  const std::string key = sensor + "/audio";
  auto it = streams_.find(key);
  if (it == streams_.end()) {
    require_sensor(sensor);
    require(std::isfinite(start_timestamp_s), "start_timestamp_s", "must be finite");
    auto s = std::make_unique<OpenStream>();
    s->sensor = sensor;
    s->kind = StreamKind::audio;
    s->name = key;
    s->relative = sensor + "/audio.wav";
    s->audio_start_s = start_timestamp_s;
    fs::create_directories(root_ / sensor);
    s->wav = std::make_unique<WavWriter>(root_ / s->relative, sample_rate_hz, samples.cols);
    order_.push_back(key);
    it = streams_.emplace(key, std::move(s)).first;
    write_manifest();
  }
  OpenStream& s = *it->second;
  require(sample_rate_hz == s.wav->sample_rate_hz(), "sample_rate_hz", "must stay ", s.wav->sample_rate_hz(),
          " Hz within a stream, got ", sample_rate_hz);
  // After a failed block the audio stops (the WAV stays valid up to it): a gap cannot be told
  // in one file with one start time, and later samples would play early.
  if (!s.audio_stopped.empty()) throw FileError(s.audio_stopped);
  try {
    s.wav->append(samples);
  } catch (const FileError& e) {
    s.audio_stopped = std::string(e.what()) + "; the audio recording stopped at " +
                      number_text(s.audio_start_s + double(s.audio_frames) / sample_rate_hz) + " s";
    throw FileError(s.audio_stopped);
  }
  s.audio_frames += samples.rows;
  s.audio_rate_hz = sample_rate_hz;
}

void SessionWriter::add_skeleton(const std::string& sensor, double timestamp_s, const Skeleton& skeleton,
                                 const std::vector<Skeleton>& bodies) {
  std::lock_guard<std::mutex> lock(mutex_);
  require(!closed_, "writer", "is closed");
  OpenStream& s = open_frame_stream(sensor, StreamKind::skeleton);
  require_increasing(s.first_timestamp_s, s.last_timestamp_s, timestamp_s, s.name);
  std::ostringstream rows;  // one instant's bodies go in one write: all of them or none
  const auto row = [&](const Skeleton& body) {
    rows << number_text(timestamp_s) << ',' << (body.tracked ? 1 : 0) << ',' << body.id;
    for (const auto& joint : body.joints) {
      rows << ',' << number_text(joint.x()) << ',' << number_text(joint.y()) << ',' << number_text(joint.z());
    }
    rows << '\n';
  };
  row(skeleton);
  for (const auto& body : bodies) {
    if (body.id != skeleton.id) row(body);
  }
  s.index.append(rows.str());
  ++s.count;
}

void SessionWriter::add_log(const std::string& name, double timestamp_s, const std::vector<double>& values,
                            const std::vector<std::string>& columns) {
  require(!name.empty() && name.find("..") == std::string::npos && name.front() != '/', "name",
          "must be a relative name like \"results/getArmAngle\", got \"", name, "\"");
  std::lock_guard<std::mutex> lock(mutex_);
  require(!closed_, "writer", "is closed");
  auto it = streams_.find("log:" + name);
  if (it == streams_.end()) {
    require(!columns.empty(), "columns", "must name the values of log ", name);
    for (const auto& c : columns) {
      require(!c.empty() && c.find(',') == std::string::npos, "columns",
              "must be non-empty names without commas");
    }
    auto s = std::make_unique<OpenStream>();
    s->kind = StreamKind::log;
    s->name = name;
    s->relative = name + ".csv";
    s->columns = columns.size();
    fs::create_directories((root_ / s->relative).parent_path());
    if (!s->index.open(root_ / s->relative))
      throw FileError((root_ / s->relative).string() + ": cannot create the log");
    std::string header = "timestamp_s";
    for (const auto& c : columns) header += ',' + c;
    s->index.append(header + '\n');
    order_.push_back("log:" + name);
    it = streams_.emplace("log:" + name, std::move(s)).first;
    write_manifest();
  }
  OpenStream& s = *it->second;
  require(values.size() == s.columns, "values", "log ", name, " has ", s.columns, " columns, got ",
          values.size(), " values");
  require_increasing(s.first_timestamp_s, s.last_timestamp_s, timestamp_s, name);
  std::string line = number_text(timestamp_s);
  for (double v : values) line += ',' + number_text(v);
  s.index.append(line + '\n');
  ++s.count;
}

void SessionWriter::set_duration(double duration_s) {
  require(std::isfinite(duration_s) && duration_s >= 0, "duration_s", "must be finite and >= 0, got ",
          duration_s);
  std::lock_guard<std::mutex> lock(mutex_);
  options_.duration_s = duration_s;
  write_manifest();
}

void SessionWriter::write_manifest() {
  json streams = json::array();
  for (const auto& key : order_) {
    const OpenStream& s = *streams_.at(key);
    json entry = {{"kind", to_string(s.kind)}, {"name", s.name}};
    if (!s.sensor.empty()) entry["sensor"] = s.sensor;
    if (s.kind == StreamKind::audio) {
      entry["file"] = s.relative;
      entry["start_timestamp_s"] = s.audio_start_s;
    } else {
      entry["index"] = s.relative;
    }
    streams.push_back(entry);
  }
  const json manifest = {
      {"format", kSessionFormatName},
      {"version", kSessionFormatVersion},
      {"name", options_.name},
      {"rig", "rig.json"},
      {"clock", "seconds on the session clock (the recording machine's steady clock, 0 = start)"},
      {"duration_s", options_.duration_s},
      {"streams", streams}};
  write_text_atomically(root_ / kSessionManifest, manifest.dump(2) + "\n");
}

void SessionWriter::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return;
  closed_ = true;
  for (auto& [key, s] : streams_) {
    if (s->index.is_open()) s->index.close();
    s->wav.reset();
  }
  // A duration nobody declared (a recording: the runner cannot know it in advance) is what was
  // written, first sample to last, so the manifest does not say 0 for a recorded session.
  if (options_.duration_s == 0) {
    double first = std::numeric_limits<double>::infinity(), last = -first;
    for (const auto& [key, s] : streams_) {
      if (s->kind == StreamKind::audio && s->audio_rate_hz > 0) {
        first = std::min(first, s->audio_start_s);
        last = std::max(last, s->audio_start_s + double(s->audio_frames) / s->audio_rate_hz);
      } else if (s->last_timestamp_s) {
        first = std::min(first, *s->first_timestamp_s);
        last = std::max(last, *s->last_timestamp_s);
      }
    }
    if (last >= first) options_.duration_s = last - first;
  }
  write_manifest();
}

}  // namespace rigsense::world
