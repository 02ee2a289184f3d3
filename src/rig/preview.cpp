#include "rigsense/rig/preview.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rigsense/core/errors.hpp"

namespace rigsense::rig {
using nlohmann::json;

void PreviewOptions::check() const {
  require(std::isfinite(fps) && fps > 0 && fps <= 30, "preview.fps", "must be in (0, 30], got ", fps);
  require(max_width >= 32 && max_width <= 4096, "preview.max_width", "must be in [32, 4096], got ",
          max_width);
  require(jpeg_quality >= 10 && jpeg_quality <= 100, "preview.jpeg_quality", "must be in [10, 100], got ",
          jpeg_quality);
}

PreviewImage preview_image(const cv::Mat& bgr, int max_width, int jpeg_quality) {
  require(!bgr.empty() && bgr.depth() == CV_8U && (bgr.channels() == 3 || bgr.channels() == 1), "bgr",
          "must be a non-empty 8-bit BGR or grey image");
  PreviewImage out;
  cv::Mat small = bgr;
  if (bgr.cols > max_width) {
    // INTER_AREA: the thumbnail averages the pixels it covers instead of aliasing them
    const double scale = double(max_width) / bgr.cols;
    cv::resize(bgr, small, cv::Size(max_width, std::max(1, int(std::lround(bgr.rows * scale)))), 0, 0,
               cv::INTER_AREA);
  }
  out.width = small.cols;
  out.height = small.rows;
  out.scale = double(small.cols) / bgr.cols;
  if (!cv::imencode(".jpg", small, out.jpeg, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality}))
    throw InvalidArgument("bgr: JPEG encoding failed");
  return out;
}

std::string preview_header_json(const std::string& sensor, double timestamp_s, const cv::Size& frame_size,
                                const PreviewImage& image, double encode_ms, bool corrupt) {
  const json j = {{"sensor", sensor},
                  {"stream", "colour"},
                  {"timestamp_s", timestamp_s},
                  {"width", image.width},
                  {"height", image.height},
                  {"scale", image.scale},
                  {"frame_width", frame_size.width},
                  {"frame_height", frame_size.height},
                  {"encode_ms", encode_ms},
                  {"corrupt", corrupt},
                  {"format", "jpeg"}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

namespace {

/// A point as [x, y, z], or null where it is not finite (a joint the sensors lost).
json point(const Eigen::Vector3d& p) {
  if (!p.allFinite()) return nullptr;
  return json::array({p.x(), p.y(), p.z()});
}

template <typename T>
bool fresh(const world::Timed<T>& entry, double timestamp_s, double stale_after_s) {
  return entry.valid && timestamp_s - entry.timestamp_s <= stale_after_s;
}

json skeleton_joints(const world::Skeleton& skeleton) {
  json joints = json::array();
  for (const auto& joint : skeleton.joints) joints.push_back(point(joint));
  return joints;
}

}  // namespace

std::string scene_json(const world::WorldSnapshot& s, const geometry::Rig& rig, double timestamp_s,
                       double stale_after_s) {
  const auto ok = [&](const auto& entry) { return fresh(entry, timestamp_s, stale_after_s); };
  json j;
  j["timestamp_s"] = timestamp_s;
  j["rig"] = json::parse(geometry::rig_to_json(rig));
  j["stale_after_s"] = stale_after_s;

  json people = json::array();
  if (ok(s.people)) {
    for (const auto& p : s.people.value)
      people.push_back({{"id", p.id},
                        {"is_child", p.is_child},
                        {"unseen_s", p.unseen_s},
                        {"joints", skeleton_joints(p.skeleton_in_world)}});
  } else if (ok(s.skeleton) && s.skeleton.value.tracked) {
    // a skeleton without the people tracker (a fuser of older nodes): the child alone
    people.push_back({{"id", s.skeleton.value.id},
                      {"is_child", true},
                      {"unseen_s", 0.0},
                      {"joints", skeleton_joints(s.skeleton.value)}});
  }
  j["people"] = people;

  json faces = json::array();
  if (ok(s.faces_in_world))
    for (const auto& f : s.faces_in_world.value) faces.push_back(point(f));
  j["faces"] = faces;
  j["head"] = ok(s.head_in_world) ? point(s.head_in_world.value) : json(nullptr);
  j["head_gaze"] = nullptr;
  if (ok(s.head_pose)) {
    const auto& pose = s.head_pose.value.world_from_head;
    j["head_gaze"] = {{"origin", point(pose.translation())},
                      {"direction", point(s.head_pose.value.forward_in_world())}};
  }
  j["eye_gaze"] = ok(s.gaze) ? json{{"origin", point(s.gaze.value.origin_in_world)},
                                    {"direction", point(s.gaze.value.direction_in_world)}}
                             : json(nullptr);
  j["eyes"] = ok(s.eyes) ? json{{"left", point(s.eyes.value.left_in_world)},
                                {"right", point(s.eyes.value.right_in_world)}}
                         : json(nullptr);
  j["landmarks"] = nullptr;
  if (ok(s.face_landmarks) && s.face_landmarks.value.camera >= 0 &&
      std::size_t(s.face_landmarks.value.camera) < rig.sensors.size()) {
    json points = json::array();
    for (const auto& p : s.face_landmarks.value.points_px) points.push_back({p.x(), p.y()});
    j["landmarks"] = {{"camera", s.face_landmarks.value.camera},
                      {"sensor", rig.sensors[std::size_t(s.face_landmarks.value.camera)].id},
                      {"points_px", points}};
  }
  json objects = json::array();
  if (ok(s.objects))
    for (const auto& o : s.objects.value)
      objects.push_back({{"id", o.id}, {"position", point(o.position_in_world)}});
  j["objects"] = objects;
  // The table is a fixture: its last known plane stays meaningful long after the tracker wrote it.
  j["table"] = s.table.valid
                   ? json::array({point(s.table.value.p0), point(s.table.value.p1), point(s.table.value.p2)})
                   : json(nullptr);
  j["robot_head"] = s.robot_head_in_world.valid ? point(s.robot_head_in_world.value) : json(nullptr);
  j["sound"] = nullptr;
  if (ok(s.sound)) {
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    j["sound"] = {{"horizontal_deg", s.sound.value.horizontal_rad * kDeg},
                  {"vertical_deg", s.sound.value.vertical_rad * kDeg},
                  {"level_db", s.sound.value.level_db},
                  {"confidence", s.sound.value.confidence}};
  }
  j["selected_camera"] = ok(s.face_source) ? json(s.face_source.value) : json(nullptr);
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace rigsense::rig
