// Reading a session folder (docs/session-format.md): strict about the manifest, tolerant about
// the streams (a bad line or a missing image is skipped and listed, the rest replays).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "rigsense/core/errors.hpp"
#include "rigsense/core/printable_text.hpp"
#include "rigsense/world/session.hpp"
#include "rigsense/world/session_wav.hpp"

namespace rigsense::world {
namespace fs = std::filesystem;
using nlohmann::json;

StreamKind stream_kind_from_string(const std::string& text) {
  for (StreamKind kind :
       {StreamKind::colour, StreamKind::depth, StreamKind::audio, StreamKind::skeleton, StreamKind::log}) {
    if (to_string(kind) == text) return kind;
  }
  throw InvalidArgument("kind: unknown stream kind '" + text +
                        "' (known: colour, depth, audio, skeleton, log)");
}

std::string SessionIssue::to_string() const {
  // printable: the message may quote a corrupted file's bytes
  return printable_text(line > 0 ? file + ":" + std::to_string(line) + ": " + message
                                 : file + ": " + message);
}

std::size_t Stream::size() const {
  switch (kind) {
    case StreamKind::colour:
    case StreamKind::depth:
      return frames.size();
    case StreamKind::audio:
      return audio ? std::size_t(audio->frames) : 0;
    case StreamKind::skeleton:
      return skeletons.size();
    case StreamKind::log:
      return rows.size();
  }
  return 0;
}

const Stream* Session::find(const std::string& sensor, StreamKind kind) const {
  for (const auto& s : streams) {
    if (s.sensor == sensor && s.kind == kind) return &s;
  }
  return nullptr;
}

const Stream* Session::find_log(const std::string& name) const {
  for (const auto& s : streams) {
    if (s.kind == StreamKind::log && s.name == name) return &s;
  }
  return nullptr;
}

namespace {

/// 1-based line of the first occurrence of `needle` in `text` (0 when absent).
int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  if (at == std::string::npos) return 0;
  return 1 + int(std::count(text.begin(), text.begin() + std::ptrdiff_t(at), '\n'));
}

[[noreturn]] void fail(const fs::path& file, int line, const std::string& what) {
  throw FileError(SessionIssue{file.string(), line, what}.to_string());
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool parse_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  if (text == "nan" || text == "NaN") {
    value = std::nan("");
    return true;
  }
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

/// A CSV with a header. Every complete line ends with '\n' (the writer guarantees it), so a last
/// line without one is a cut-off write and is skipped with an issue.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::pair<int, std::vector<std::string>>> rows;  ///< (line, cells)
};

std::optional<CsvTable> read_csv(const fs::path& path, std::vector<SessionIssue>& issues) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  CsvTable table;
  std::size_t start = 0;
  int line_number = 0;
  while (start < text.size()) {
    ++line_number;
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      issues.push_back({path.string(), line_number, "cut-off last line (no end of line) skipped"});
      break;
    }
    std::string line = text.substr(start, end - start);
    start = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (table.header.empty()) {
      table.header = split_csv(line);
    } else {
      table.rows.emplace_back(line_number, split_csv(line));
    }
  }
  if (table.header.empty()) issues.push_back({path.string(), 0, "empty file (no header)"});
  return table;
}

/// Parses the numeric cells of a row; records an issue and returns false on a malformed row.
bool numbers_of(const fs::path& path, int line, const std::vector<std::string>& cells, std::size_t expected,
                std::vector<double>& values, std::vector<SessionIssue>& issues) {
  if (cells.size() != expected) {
    issues.push_back({path.string(), line,
                      "expected " + std::to_string(expected) + " fields, got " +
                          std::to_string(cells.size()) + "; line skipped"});
    return false;
  }
  values.resize(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!parse_number(cells[i], values[i])) {
      issues.push_back(
          {path.string(), line,
           "field " + std::to_string(i + 1) + " '" + cells[i] + "' is not a number; line skipped"});
      return false;
    }
  }
  return true;
}

/// Time must not go backwards within a stream: a backward row is skipped (the earlier ones stand).
bool time_moves_forward(const fs::path& path, int line, double timestamp_s, std::optional<double>& last,
                        std::vector<SessionIssue>& issues) {
  if (!std::isfinite(timestamp_s)) {
    issues.push_back({path.string(), line, "timestamp is not finite; line skipped"});
    return false;
  }
  if (last && timestamp_s < *last) {
    std::ostringstream message;
    message << "timestamp " << timestamp_s << " s goes backwards (previous " << *last << " s); line skipped";
    issues.push_back({path.string(), line, message.str()});
    return false;
  }
  last = timestamp_s;
  return true;
}

void read_frames(Stream& stream, const SessionReadOptions& options, std::vector<SessionIssue>& issues) {
  const auto table = read_csv(stream.index_file, issues);
  if (!table) return;
  const auto& header = table->header;
  if (header.size() != 3 || header[0] != "frame" || header[1] != "timestamp_s" || header[2] != "file") {
    issues.push_back(
        {stream.index_file.string(), 1, "header must be 'frame,timestamp_s,file'; stream skipped"});
    return;
  }
  std::optional<double> last;
  for (const auto& [line, cells] : table->rows) {
    double index = 0, timestamp_s = 0;
    if (cells.size() != 3 || !parse_number(cells[0], index) || !parse_number(cells[1], timestamp_s) ||
        cells[2].empty()) {
      issues.push_back({stream.index_file.string(), line, "malformed frame line; skipped"});
      continue;
    }
    if (!time_moves_forward(stream.index_file, line, timestamp_s, last, issues)) continue;
    FrameEntry frame{std::int64_t(index), timestamp_s, stream.index_file.parent_path() / cells[2]};
    if (options.check_frame_files && !fs::exists(frame.file)) {
      issues.push_back(
          {stream.index_file.string(), line, "image " + frame.file.string() + " is missing; frame skipped"});
      continue;
    }
    stream.frames.push_back(std::move(frame));
  }
  if (options.verify_last_frame && !stream.frames.empty()) {
    const auto& file = stream.frames.back().file;
    if (cv::imread(file.string(), cv::IMREAD_UNCHANGED).empty()) {
      issues.push_back(
          {file.string(), 0, "last image does not decode (cut off while writing?); frame skipped"});
      stream.frames.pop_back();
    }
  }
}

void read_skeletons(Stream& stream, std::vector<SessionIssue>& issues) {
  const auto table = read_csv(stream.index_file, issues);
  if (!table) return;
  // Two layouts: "timestamp_s,tracked,<joints>" (one body per row, one row per instant) and, since
  // several people are tracked, "timestamp_s,tracked,body_id,<joints>" (a row per body; the rows of
  // one instant share its timestamp, the primary body first).
  const bool with_ids = table->header.size() > 2 && table->header[2] == "body_id";
  const std::size_t first_joint = with_ids ? 3 : 2;
  const std::size_t expected = first_joint + 3 * kJointCount;
  if (table->header.size() != expected || table->header[0] != "timestamp_s" ||
      table->header[1] != "tracked") {
    issues.push_back({stream.index_file.string(), 1,
                      "header must be 'timestamp_s,tracked[,body_id]' and 3 columns per joint (" +
                          std::to_string(expected) + " in all); stream skipped"});
    return;
  }
  std::optional<double> last;
  std::vector<double> values;
  for (const auto& [line, cells] : table->rows) {
    if (!numbers_of(stream.index_file, line, cells, expected, values, issues)) continue;
    if (!time_moves_forward(stream.index_file, line, values[0], last, issues)) continue;
    Skeleton body;
    body.tracked = values[1] != 0;
    if (with_ids) body.id = int(values[2]);
    for (int j = 0; j < kJointCount; ++j) {
      const std::size_t c = first_joint + 3 * std::size_t(j);
      body.joints[std::size_t(j)] = Eigen::Vector3d(values[c], values[c + 1], values[c + 2]);
    }
    if (with_ids && !stream.skeletons.empty() && stream.skeletons.back().timestamp_s == values[0]) {
      stream.skeletons.back().bodies_in_sensor.push_back(body);  // another body of the same instant
      continue;
    }
    SessionSkeletonSample sample;
    sample.timestamp_s = values[0];
    sample.skeleton_in_sensor = body;
    if (with_ids) sample.bodies_in_sensor.push_back(body);
    stream.skeletons.push_back(sample);
  }
}

void read_log(Stream& stream, std::vector<SessionIssue>& issues) {
  const auto table = read_csv(stream.index_file, issues);
  if (!table || table->header.empty()) return;
  if (table->header[0] != "timestamp_s") {
    issues.push_back({stream.index_file.string(), 1, "first column must be 'timestamp_s'; stream skipped"});
    return;
  }
  stream.columns.assign(table->header.begin() + 1, table->header.end());
  std::optional<double> last;
  std::vector<double> values;
  for (const auto& [line, cells] : table->rows) {
    if (!numbers_of(stream.index_file, line, cells, table->header.size(), values, issues)) continue;
    if (!time_moves_forward(stream.index_file, line, values[0], last, issues)) continue;
    stream.rows.push_back({values[0], std::vector<double>(values.begin() + 1, values.end())});
  }
}

void read_audio_stream(Stream& stream, const json& entry, std::vector<SessionIssue>& issues) {
  try {
    const WavInfo info = read_wav_info(stream.index_file);
    if (info.truncation) issues.push_back({stream.index_file.string(), 0, *info.truncation});
    AudioInfo audio;
    audio.file = stream.index_file;
    audio.sample_rate_hz = info.sample_rate_hz;
    audio.channels = info.channels;
    audio.frames = info.frames;
    audio.start_timestamp_s = entry.value("start_timestamp_s", 0.0);
    stream.audio = audio;
  } catch (const FileError& e) {
    issues.push_back({stream.index_file.string(), 0, std::string(e.what()) + "; stream skipped"});
  }
}

}  // namespace

Session open_session(const fs::path& directory, const SessionReadOptions& options) {
  options.check();
  const fs::path manifest_path = directory / kSessionManifest;
  std::ifstream in(manifest_path);
  if (!in) fail(manifest_path, 0, "cannot open the session manifest (is this a session folder?)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  json manifest;
  try {
    manifest = json::parse(text);
  } catch (const json::parse_error& e) {
    const int line = 1 + int(std::count(text.begin(),
                                        text.begin() + std::min<std::ptrdiff_t>(std::ptrdiff_t(e.byte),
                                                                                std::ptrdiff_t(text.size())),
                                        '\n'));
    fail(manifest_path, line, std::string("not valid JSON: ") + e.what());
  } catch (const json::exception& e) {  // a number out of range (1e309) is not a parse_error
    fail(manifest_path, 0, std::string("not valid JSON: ") + e.what());
  }
  if (!manifest.is_object()) fail(manifest_path, 1, "must be a JSON object");
  if (manifest.value("format", std::string()) != kSessionFormatName) {
    fail(manifest_path, line_of(text, "\"format\""),
         std::string("field 'format' must be \"") + kSessionFormatName + "\"");
  }
  if (!manifest.contains("version") || !manifest["version"].is_number_integer()) {
    fail(manifest_path, line_of(text, "\"version\""), "field 'version' must be an integer");
  }
  Session session;
  session.root = fs::absolute(directory);
  session.version = manifest["version"].get<int>();
  if (session.version != kSessionFormatVersion) {
    fail(manifest_path, line_of(text, "\"version\""),
         "unknown version " + std::to_string(session.version) + " (this build reads version " +
             std::to_string(kSessionFormatVersion) + ")");
  }
  session.name = manifest.value("name", std::string());
  session.duration_s = manifest.value("duration_s", 0.0);
  const std::string rig_file = manifest.value("rig", std::string("rig.json"));
  session.rig = geometry::load_rig((directory / rig_file).string());

  if (!manifest.contains("streams") || !manifest["streams"].is_array()) {
    fail(manifest_path, line_of(text, "\"streams\""), "field 'streams' must be an array");
  }
  const json& streams = manifest["streams"];
  for (std::size_t i = 0; i < streams.size(); ++i) {
    const json& entry = streams[i];
    const std::string where = "streams[" + std::to_string(i) + "]";
    Stream stream;
    try {
      stream.kind = stream_kind_from_string(entry.value("kind", std::string()));
    } catch (const InvalidArgument& e) {
      session.issues.push_back({manifest_path.string(), 0, where + ": " + e.what() + "; stream skipped"});
      continue;
    }
    stream.sensor = entry.value("sensor", std::string());
    const std::string relative =
        entry.value(stream.kind == StreamKind::audio ? "file" : "index", std::string());
    stream.name = entry.value("name", stream.sensor + "/" + to_string(stream.kind));
    if (relative.empty()) {
      session.issues.push_back({manifest_path.string(), line_of(text, "\"" + stream.name + "\""),
                                where + ": no 'index' (or 'file') given; stream skipped"});
      continue;
    }
    if (stream.kind != StreamKind::log && !stream.sensor.empty()) {
      bool known = false;
      for (const auto& s : session.rig.sensors) known = known || s.id == stream.sensor;
      if (!known) {
        session.issues.push_back(
            {manifest_path.string(), 0,
             where + ": sensor '" + stream.sensor + "' is not in the rig; stream skipped"});
        continue;
      }
    }
    stream.index_file = session.root / relative;
    if (!fs::exists(stream.index_file)) {
      const std::string message = "missing stream " + stream.name + " (listed in " + manifest_path.string() +
                                  " " + where + "); skipped";
      if (options.require_all_streams) fail(stream.index_file, 0, message);
      session.issues.push_back({stream.index_file.string(), 0, message});
      continue;
    }
    switch (stream.kind) {
      case StreamKind::colour:
      case StreamKind::depth:
        read_frames(stream, options, session.issues);
        break;
      case StreamKind::audio:
        read_audio_stream(stream, entry, session.issues);
        break;
      case StreamKind::skeleton:
        read_skeletons(stream, session.issues);
        break;
      case StreamKind::log:
        read_log(stream, session.issues);
        break;
    }
    session.streams.push_back(std::move(stream));
  }
  return session;
}

cv::Mat read_colour(const FrameEntry& frame) {
  cv::Mat image = cv::imread(frame.file.string(), cv::IMREAD_COLOR);
  if (image.empty()) fail(frame.file, 0, "cannot decode the colour image");
  return image;
}

cv::Mat read_depth(const FrameEntry& frame) {
  cv::Mat depth = cv::imread(frame.file.string(), cv::IMREAD_UNCHANGED);
  if (depth.empty()) fail(frame.file, 0, "cannot decode the depth image");
  if (depth.type() != CV_16UC1) fail(frame.file, 0, "depth image must be 16-bit single-channel");
  return depth;
}

AudioClip read_audio(const AudioInfo& audio) {
  AudioClip clip;
  clip.sample_rate_hz = audio.sample_rate_hz;
  clip.start_timestamp_s = audio.start_timestamp_s;
  clip.samples = read_wav(audio.file);
  return clip;
}

}  // namespace rigsense::world
