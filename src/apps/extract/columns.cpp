// rigsense-extract's columns (columns.hpp): the tables of docs/extract.md and the two writers.
#include "columns.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <utility>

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

/// The columns every table starts with: frame, timestamp_s, source.
template <class Row>
void add_frame_columns(std::vector<ColumnOf<Row>>& c) {
  c.push_back({"frame", [](const FrameInfo& i, const Row&) { return integer(double(i.frame)); }});
  c.push_back({"timestamp_s", [](const FrameInfo& i, const Row&) { return number(i.timestamp_s); }});
  c.push_back({"source", [](const FrameInfo& i, const Row&) { return text(i.source); }});
}

std::vector<Column> make_columns() {
  std::vector<Column> c;
  const auto add = [&](std::string name, std::function<Cell(const FrameInfo&, const Face&)> value) {
    c.push_back({std::move(name), std::move(value)});
  };
  add_frame_columns(c);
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
  // The LBP recognisers (--identity-model, --expression-model): nan without the model, or when its
  // detector found no face in the landmarks' region.
  using Recognition = std::optional<face::FaceRecognition> face::ExtractedFace::*;
  for (const auto& [task, member] : {std::pair<std::string, Recognition>{"identity", &Face::identity},
                                     std::pair<std::string, Recognition>{"expression", &Face::expression}}) {
    add(task + "_label", [member = member](const FrameInfo&, const Face& f) {
      const auto& r = f.*member;
      return integer(r && r->success ? double(r->label) : kNaN);
    });
    add(task + "_probability", [member = member](const FrameInfo&, const Face& f) {
      const auto& r = f.*member;
      return number(r && r->success ? r->probability : kNaN);
    });
  }
  return c;
}

std::vector<BodyColumn> make_body_columns() {
  std::vector<BodyColumn> c;
  const auto add = [&](std::string name, std::function<Cell(const FrameInfo&, const BodyRow&)> value) {
    c.push_back({std::move(name), std::move(value)});
  };
  add_frame_columns(c);
  add("person_id", [](const FrameInfo&, const BodyRow& r) { return integer(r.person_id); });
  add("score",
      [](const FrameInfo&, const BodyRow& r) { return number(r.person_id >= 0 ? r.person.score : kNaN); });
  add("detection_score", [](const FrameInfo&, const BodyRow& r) {
    return number(r.person_id >= 0 ? r.person.detection_score : kNaN);
  });
  const auto box = [](const BodyRow& r, int which) {
    if (r.person_id < 0) return kNaN;
    const cv::Rect2d& b = r.person.box;
    return which == 0 ? b.x : which == 1 ? b.y : which == 2 ? b.width : b.height;
  };
  add("box_x", [box](const FrameInfo&, const BodyRow& r) { return number(box(r, 0)); });
  add("box_y", [box](const FrameInfo&, const BodyRow& r) { return number(box(r, 1)); });
  add("box_w", [box](const FrameInfo&, const BodyRow& r) { return number(box(r, 2)); });
  add("box_h", [box](const FrameInfo&, const BodyRow& r) { return number(box(r, 3)); });
  add("time_ms", [](const FrameInfo&, const BodyRow& r) { return number(r.time_ms); });
  const auto& names = body::pose_keypoint_names();
  for (int j = 0; j < int(names.size()); ++j) {
    for (int k = 0; k < 3; ++k) {
      add(names[std::size_t(j)] + (k == 0   ? "_x"
                                   : k == 1 ? "_y"
                                            : "_confidence"),
          [j, k](const FrameInfo&, const BodyRow& r) {
            const bool there = r.person_id >= 0 && j < r.person.keypoints.rows();
            return number(there ? r.person.keypoints(j, k) : kNaN);
          });
    }
  }
  return c;
}

/// The columns of `table` that `name` (a trailing '*': a prefix) names, appended to `out`.
template <class Row>
bool select_into(const std::vector<ColumnOf<Row>>& table, const std::string& name,
                 std::vector<const ColumnOf<Row>*>& out) {
  const bool prefix = !name.empty() && name.back() == '*';
  const std::string stem = prefix ? name.substr(0, name.size() - 1) : name;
  bool any = false;
  for (const auto& c : table) {
    if (prefix ? c.name.compare(0, stem.size(), stem) == 0 : c.name == name) {
      out.push_back(&c);
      any = true;
    }
  }
  return any;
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

const std::vector<BodyColumn>& all_body_columns() {
  static const std::vector<BodyColumn> columns = make_body_columns();
  return columns;
}

ColumnSelection select_columns(const std::string& list) {
  ColumnSelection out;
  if (list.empty()) {
    for (const auto& c : all_columns()) out.faces.push_back(&c);
    for (const auto& c : all_body_columns()) out.bodies.push_back(&c);
    return out;
  }
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t end = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, end - start);
    start = end + 1;
    if (name.empty()) continue;
    const bool face = select_into(all_columns(), name, out.faces);
    const bool body = select_into(all_body_columns(), name, out.bodies);
    if (!face && !body)
      throw InvalidArgument("--columns: no column '" + name + "' (docs/extract.md lists them)");
  }
  return out;
}

RowWriter::RowWriter(const std::string& path, Format format, std::vector<std::string> names)
    : path_(path), format_(format), names_(std::move(names)), out_(path) {
  if (!out_) throw FileError(path + ": cannot create the output file");
  if (format_ == Format::csv) {
    for (std::size_t i = 0; i < names_.size(); ++i) out_ << (i ? "," : "") << names_[i];
    out_ << '\n';
  }
}

void RowWriter::write(const std::vector<Cell>& cells) {
  std::string line;
  line.reserve(4096);
  if (format_ == Format::jsonl) line += '{';
  for (std::size_t i = 0; i < cells.size() && i < names_.size(); ++i) {
    const Cell& cell = cells[i];
    if (format_ == Format::csv) {
      if (i) line += ',';
      line += cell.is_text ? csv_text(cell.text) : format_number(cell, false);
    } else {
      if (i) line += ", ";
      line += json_text(names_[i]) + ": " + (cell.is_text ? json_text(cell.text) : format_number(cell, true));
    }
  }
  if (format_ == Format::jsonl) line += '}';
  line += '\n';
  out_ << line;
  if (!out_) throw FileError(path_ + ": write failed");
}

}  // namespace rigsense::extract
