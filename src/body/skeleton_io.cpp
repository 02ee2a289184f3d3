// Readers and the writer of include/rigsense/body/skeleton_io.hpp.
#include "rigsense/body/skeleton_io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace rigsense::body {
namespace {

[[noreturn]] void fail(const std::string& path, long line, const std::string& what) {
  throw FileError(path + ":" + std::to_string(line) + ": " + what);
}

/// Whitespace-separated numbers (strtod: accepts "nan" and "inf", which iostreams do not).
std::vector<double> numbers_of(const std::string& text, bool* clean) {
  std::vector<double> values;
  const char* cursor = text.c_str();
  *clean = true;
  while (true) {
    while (*cursor == ' ' || *cursor == '\t' || *cursor == '\r') ++cursor;
    if (*cursor == '\0') break;
    char* end = nullptr;
    const double value = std::strtod(cursor, &end);
    if (end == cursor) {
      *clean = false;
      break;
    }
    values.push_back(value);
    cursor = end;
  }
  return values;
}

bool blank_or_comment(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == '#';
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

bool parse_double(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  while (end && (*end == ' ' || *end == '\r')) ++end;
  return end && *end == '\0';
}

std::string format_double(double value, const char* format) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

}  // namespace

SkeletonSequence load_utkinect(const std::string& path, const UtkinectOptions& options) {
  options.check();
  std::ifstream in(path);
  if (!in) throw FileError(path + ": cannot open the UTKinect joints file");
  const int joints = joint_count(JointSet::kinect_v1);
  SkeletonSequence sequence;
  sequence.joint_set = JointSet::kinect_v1;
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (blank_or_comment(line)) continue;
    bool clean = true;
    const std::vector<double> v = numbers_of(line, &clean);
    if (!clean || int(v.size()) != 1 + 3 * joints) {
      fail(path, number,
           "expected 'frame_no x1 y1 z1 ... x20 y20 z20' (61 numbers), got " + std::to_string(v.size()) +
               (clean ? "" : " and text that is not a number"));
    }
    if (!std::isfinite(v[0]) || v[0] < 0 || v[0] != double(std::int64_t(v[0]))) {
      fail(path, number, "frame_no must be a non-negative integer");
    }
    const auto frame = std::int64_t(v[0]);
    if (!sequence.frame_numbers.empty()) {
      if (frame == sequence.frame_numbers.back()) {
        ++sequence.duplicate_rows_dropped;
        continue;
      }
      if (frame < sequence.frame_numbers.back()) {
        ++sequence.out_of_order_rows_dropped;
        continue;
      }
    }
    Skeleton skeleton(JointSet::kinect_v1, double(frame) / options.frame_rate_hz, 0);
    for (int j = 0; j < joints; ++j) {
      const Eigen::Vector3d p(v[1 + 3 * j], v[2 + 3 * j], v[3 + 3 * j]);
      if (p.allFinite()) {
        skeleton.set(j, p);
      } else {
        ++sequence.non_finite_joints;
      }
    }
    sequence.frames.push_back(std::move(skeleton));
    sequence.frame_numbers.push_back(frame);
  }
  if (sequence.frames.empty()) throw FileError(path + ": no skeleton rows (empty file)");
  return sequence;
}

std::string trajectory_log_header(JointSet joint_set) {
  std::string header = "timestamp_s,body_id";
  for (int j = 0; j < joint_count(joint_set); ++j) {
    const std::string name = joint_name(joint_set, j);
    header += "," + name + "_x," + name + "_y," + name + "_z," + name + "_state";
  }
  return header;
}

TrajectoryLogWriter::TrajectoryLogWriter(const std::string& path, JointSet joint_set)
    : path_(path), joint_set_(joint_set), out_(path, std::ios::out | std::ios::trunc) {
  if (!out_) throw FileError(path + ": cannot create the trajectory log");
  out_ << trajectory_log_header(joint_set) << '\n';
  out_.flush();
  if (!out_) throw FileError(path + ": cannot write the trajectory log");
}

bool TrajectoryLogWriter::write(const Skeleton& skeleton) {
  require(skeleton.joint_set == joint_set_, "skeleton", "is ", joint_set_name(skeleton.joint_set),
          " but the log is ", joint_set_name(joint_set_));
  skeleton.check();
  if (skeleton.timestamp_s < last_timestamp_s_) {
    ++out_of_order_dropped_;
    return false;
  }
  // The whole line is built first and written with one call, so a crash leaves a short last line
  // (which the reader drops), never a line with shifted fields.
  std::string line = format_double(skeleton.timestamp_s, "%.6f") + "," + std::to_string(skeleton.body_id);
  for (int j = 0; j < skeleton.size(); ++j) {
    if (skeleton.usable(j)) {
      const Eigen::Vector3d p = skeleton.position(j);
      line += "," + format_double(p.x(), "%.6f") + "," + format_double(p.y(), "%.6f") + "," +
              format_double(p.z(), "%.6f") + "," + std::to_string(int(skeleton.states[std::size_t(j)]));
    } else {
      line += ",,,,0";
    }
  }
  line += '\n';
  out_.write(line.data(), std::streamsize(line.size()));
  out_.flush();
  if (!out_) throw FileError(path_ + ": writing the trajectory log failed");
  last_timestamp_s_ = skeleton.timestamp_s;
  ++lines_written_;
  return true;
}

SkeletonSequence read_trajectory_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open the trajectory log");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.empty()) throw FileError(path + ": empty file (no header line)");
  const bool ends_with_newline = text.back() == '\n';
  std::vector<std::string> lines;
  {
    std::istringstream lines_in(text);
    std::string line;
    while (std::getline(lines_in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines.push_back(line);
    }
  }
  const std::vector<std::string> header = split_commas(lines[0]);
  JointSet joint_set = JointSet::kinect_v1;
  bool known = false;
  for (JointSet candidate :
       {JointSet::kinect_v1, JointSet::kinect_v2, JointSet::upper_body, JointSet::azure_kinect}) {
    if (lines[0] == trajectory_log_header(candidate)) {
      joint_set = candidate;
      known = true;
    }
  }
  if (!known) fail(path, 1, "the header is not a trajectory log header of a known joint set");
  const int joints = joint_count(joint_set);
  const std::size_t fields_expected = 2 + 4 * std::size_t(joints);
  SkeletonSequence sequence;
  sequence.joint_set = joint_set;
  double last_timestamp = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const long number = long(i) + 1;
    const bool last = i + 1 == lines.size();
    if (lines[i].empty()) continue;
    const std::vector<std::string> fields = split_commas(lines[i]);
    const bool cut_off = last && (!ends_with_newline || fields.size() < fields_expected);
    if (cut_off) {
      sequence.truncated_last_line = true;
      break;
    }
    if (fields.size() != fields_expected) {
      fail(path, number,
           "expected " + std::to_string(fields_expected) + " fields, got " + std::to_string(fields.size()));
    }
    double timestamp = 0, id = 0;
    if (!parse_double(fields[0], &timestamp) || !std::isfinite(timestamp))
      fail(path, number, "bad timestamp_s");
    if (!parse_double(fields[1], &id)) fail(path, number, "bad body_id");
    if (timestamp < last_timestamp) {
      ++sequence.out_of_order_rows_dropped;
      continue;
    }
    Skeleton skeleton(joint_set, timestamp, int(id));
    for (int j = 0; j < joints; ++j) {
      const std::size_t base = 2 + 4 * std::size_t(j);
      double state = 0;
      if (!parse_double(fields[base + 3], &state) || (state != 0 && state != 1 && state != 2)) {
        fail(path, number, "bad state of joint " + joint_name(joint_set, j));
      }
      if (state == 0) continue;
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) {
        if (!parse_double(fields[base + std::size_t(k)], &p[k])) {
          fail(path, number, "bad coordinate of joint " + joint_name(joint_set, j));
        }
      }
      if (!p.allFinite()) {
        ++sequence.non_finite_joints;
        continue;
      }
      skeleton.set(j, p, TrackingState(int(state)), 1.0);
    }
    sequence.frames.push_back(std::move(skeleton));
    last_timestamp = timestamp;
  }
  return sequence;
}

}  // namespace rigsense::body
