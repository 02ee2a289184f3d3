// rigsense-extract's columns (columns.hpp): the table of docs/extract.md and the two writers.
#include "columns.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <cstdio>
#include <limits>

#include "rigsense/core/errors.hpp"

namespace rigsense::extract {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / M_PI;

Cell number(double v) { return Cell{v, {}, false, false}; }
Cell integer(double v) { return Cell{v, {}, false, true}; }
Cell text(std::string s) { return Cell{0, std::move(s), true, false}; }

using Face = face::ExtractedFace;

/// The head pose's rotation vector (Rodrigues), radians; NaN when the pose failed.
cv::Vec3d rotation_vector(const Face& f) {
  if (!f.head_pose.success) return {kNaN, kNaN, kNaN};
  cv::Mat R;
  cv::eigen2cv(Eigen::Matrix3d(f.head_pose.pose.R()), R);
  cv::Vec3d r;
  cv::Rodrigues(R, r);
  return r;
}

std::vector<Column> make_columns() {
  std::vector<Column> c;
  const auto add = [&](std::string name, std::function<Cell(const FrameInfo&, const Face&)> value) {
    c.push_back({std::move(name), std::move(value)});
  };
  add("frame", [](const FrameInfo& i, const Face&) { return integer(double(i.frame)); });
  add("timestamp_s", [](const FrameInfo& i, const Face&) { return number(i.timestamp_s); });
  add("source", [](const FrameInfo& i, const Face&) { return text(i.source); });
  add("face_id", [](const FrameInfo&, const Face& f) { return integer(f.face_id); });
  add("success", [](const FrameInfo&, const Face& f) { return integer(f.success ? 1 : 0); });
  add("stage", [](const FrameInfo&, const Face& f) { return text(f.stage); });
  add("confidence",
      [](const FrameInfo&, const Face& f) { return number(f.face_id >= 0 ? f.confidence : 0.0); });
  const auto box = [](const Face& f, int which) {
    if (f.face_id < 0) return kNaN;
    return double(which == 0 ? f.box.x : which == 1 ? f.box.y : which == 2 ? f.box.width : f.box.height);
  };
  add("box_x", [box](const FrameInfo&, const Face& f) { return integer(box(f, 0)); });
  add("box_y", [box](const FrameInfo&, const Face& f) { return integer(box(f, 1)); });
  add("box_w", [box](const FrameInfo&, const Face& f) { return integer(box(f, 2)); });
  add("box_h", [box](const FrameInfo&, const Face& f) { return integer(box(f, 3)); });
  for (int axis = 0; axis < 2; ++axis) {
    for (int i = 0; i < face::fgnet::num_points; ++i) {
      add((axis == 0 ? "x_" : "y_") + std::to_string(i), [axis, i](const FrameInfo&, const Face& f) {
        return number(f.success ? f.landmarks(i, axis) : kNaN);
      });
    }
  }
  add("pose_success", [](const FrameInfo&, const Face& f) { return integer(f.head_pose.success ? 1 : 0); });
  for (int k = 0; k < 3; ++k) {
    add(std::string("pose_T") + "xyz"[k], [k](const FrameInfo&, const Face& f) {
      return number(f.head_pose.success ? f.head_pose.pose.t()(k) : kNaN);
    });
  }
  for (int k = 0; k < 3; ++k) {
    add(std::string("pose_R") + "xyz"[k],
        [k](const FrameInfo&, const Face& f) { return number(rotation_vector(f)[k]); });
  }
  add("pose_yaw_deg", [](const FrameInfo&, const Face& f) {
    return number(f.head_pose.success ? f.head_pose.yaw_rad * kDeg : kNaN);
  });
  add("pose_pitch_deg", [](const FrameInfo&, const Face& f) {
    return number(f.head_pose.success ? f.head_pose.pitch_rad * kDeg : kNaN);
  });
  add("pose_roll_deg", [](const FrameInfo&, const Face& f) {
    return number(f.head_pose.success ? f.head_pose.roll_rad * kDeg : kNaN);
  });
  add("pose_rms_px", [](const FrameInfo&, const Face& f) {
    return number(f.head_pose.success ? f.head_pose.rms_residual_px : kNaN);
  });
  for (int e = 0; e < 2; ++e) {
    const std::string p = e == 0 ? "eye_left_" : "eye_right_";
    add(p + "success", [e](const FrameInfo&, const Face& f) { return integer(f.eyes[e].success ? 1 : 0); });
    add(p + "x", [e](const FrameInfo&, const Face& f) {
      return number(f.eyes[e].success ? f.eyes[e].centre_px.x : kNaN);
    });
    add(p + "y", [e](const FrameInfo&, const Face& f) {
      return number(f.eyes[e].success ? f.eyes[e].centre_px.y : kNaN);
    });
    add(p + "radius_px", [e](const FrameInfo&, const Face& f) {
      return number(f.eyes[e].success ? f.eyes[e].radius_px : kNaN);
    });
    add(p + "confidence", [e](const FrameInfo&, const Face& f) {
      return number(f.eyes[e].success ? f.eyes[e].confidence : 0.0);
    });
    add(p + "ido_x", [e](const FrameInfo&, const Face& f) {
      return number(f.eyes[e].success ? f.eyes[e].ido_centre_px.x : kNaN);
    });
    add(p + "ido_y", [e](const FrameInfo&, const Face& f) {
      return number(f.eyes[e].success ? f.eyes[e].ido_centre_px.y : kNaN);
    });
    add(p + "theta_deg", [e](const FrameInfo&, const Face& f) {
      return number(f.eyes[e].success ? f.eyes[e].angles.theta_rad * kDeg : kNaN);
    });
    add(p + "phi_deg", [e](const FrameInfo&, const Face& f) {
      return number(f.eyes[e].success ? f.eyes[e].angles.phi_rad * kDeg : kNaN);
    });
  }
  add("gaze_success", [](const FrameInfo&, const Face& f) { return integer(f.gaze_success ? 1 : 0); });
  add("gaze_theta_deg", [](const FrameInfo&, const Face& f) {
    return number(f.gaze_success ? f.gaze_in_head.theta_rad * kDeg : kNaN);
  });
  add("gaze_phi_deg", [](const FrameInfo&, const Face& f) {
    return number(f.gaze_success ? f.gaze_in_head.phi_rad * kDeg : kNaN);
  });
  for (int k = 0; k < 3; ++k) {
    add(std::string("gaze_cam_") + "xyz"[k],
        [k](const FrameInfo&, const Face& f) { return number(f.gaze_success ? f.gaze_in_cam(k) : kNaN); });
  }
  add("gaze_yaw_deg",
      [](const FrameInfo&, const Face& f) { return number(f.gaze_success ? f.gaze_yaw_rad * kDeg : kNaN); });
  add("gaze_pitch_deg", [](const FrameInfo&, const Face& f) {
    return number(f.gaze_success ? f.gaze_pitch_rad * kDeg : kNaN);
  });
  add("time_ms", [](const FrameInfo&, const Face& f) { return number(f.time_ms); });
  return c;
}

std::string format_number(const Cell& cell, bool json) {
  if (!std::isfinite(cell.number)) return json ? "null" : "nan";
  char buffer[32];
  if (cell.is_integer) {
    std::snprintf(buffer, sizeof buffer, "%lld", static_cast<long long>(std::llround(cell.number)));
  } else {
    std::snprintf(buffer, sizeof buffer, "%.10g", cell.number);
  }
  return buffer;
}

std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string json_text(const std::string& s) {
  std::string out = "\"";
  for (unsigned char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += char(ch);
    } else if (ch < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", ch);
      out += buffer;
    } else {
      out += char(ch);
    }
  }
  return out + "\"";
}

}  // namespace

const std::vector<Column>& all_columns() {
  static const std::vector<Column> columns = make_columns();
  return columns;
}

std::vector<const Column*> select_columns(const std::string& list) {
  std::vector<const Column*> out;
  const auto& columns = all_columns();
  if (list.empty()) {
    for (const auto& c : columns) out.push_back(&c);
    return out;
  }
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t end = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, end - start);
    start = end + 1;
    if (name.empty()) continue;
    bool any = false;
    const bool prefix = name.back() == '*';
    const std::string stem = prefix ? name.substr(0, name.size() - 1) : name;
    for (const auto& c : columns) {
      if (prefix ? c.name.compare(0, stem.size(), stem) == 0 : c.name == name) {
        out.push_back(&c);
        any = true;
      }
    }
    if (!any) throw InvalidArgument("--columns: no column '" + name + "' (docs/extract.md lists them)");
  }
  return out;
}

RowWriter::RowWriter(const std::string& path, Format format, std::vector<const Column*> columns)
    : path_(path), format_(format), columns_(std::move(columns)), out_(path) {
  if (!out_) throw FileError(path + ": cannot create the output file");
  if (format_ == Format::csv) {
    for (std::size_t i = 0; i < columns_.size(); ++i) out_ << (i ? "," : "") << columns_[i]->name;
    out_ << '\n';
  }
}

void RowWriter::write(const FrameInfo& frame, const face::ExtractedFace& face) {
  std::string line;
  line.reserve(4096);
  if (format_ == Format::jsonl) line += '{';
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    const Cell cell = columns_[i]->value(frame, face);
    if (format_ == Format::csv) {
      if (i) line += ',';
      line += cell.is_text ? csv_text(cell.text) : format_number(cell, false);
    } else {
      if (i) line += ", ";
      line += json_text(columns_[i]->name) + ": " +
              (cell.is_text ? json_text(cell.text) : format_number(cell, true));
    }
  }
  if (format_ == Format::jsonl) line += '}';
  line += '\n';
  out_ << line;
  if (!out_) throw FileError(path_ + ": write failed");
}

}  // namespace rigsense::extract
