// Module 2 of report 001 Fig. 2.1 (objects on the table) as wired: the table Kinect's colour and
// depth through the tracking kernels' TableObjectTracker (table_tracker.hpp: table and blob
// detection, labelled GM-PHD over the image centres, depth lift, table plane). The table Kinect
// is the last Kinect in the rig file that delivers colour and depth in a frame set (report 001:
// the second, top Kinect over the table). Depth goes onto the colour grid by the rig file's
// depth camera and colour_from_depth (DepthToColourRegistration) when it has them, else it must
// already be on the colour grid (as a simulated session's is). The module writes V21/V22/V25
// (objects with ids, world frame; their history V26 follows) and V19 (three points of the
// fitted table top), so F8, F13-F15, F19 and F25 come from them.
#include <cmath>
#include <optional>

#include "depth_on_colour.hpp"
#include "module_registry.hpp"
#include "rigsense/rig/module.hpp"
#include "rigsense/tracking/table_tracker.hpp"

namespace rigsense::rig {
namespace {

class ObjectsModule final : public Module {
 public:
  std::string name() const override { return "objects"; }

  void process(const FrameSet& set, bool, ModuleContext& context) override {
    const Frame *colour = nullptr, *depth = nullptr;
    for (const auto& sensor : context.rig.sensors) {
      if (sensor.kind.rfind("kinect", 0) != 0 && sensor.kind != "openni") continue;
      const Frame* c = find(set, sensor.id, world::StreamKind::colour);
      const Frame* d = find(set, sensor.id, world::StreamKind::depth);
      if (c && d) colour = c, depth = d;
    }
    if (!colour) return;  // no table Kinect in this set: keep the last state
    const auto& sensor = context.rig.sensor(colour->sensor_id);
    const std::vector<std::string> sensors{sensor.id};
    if (colour->corrupt || depth->corrupt || colour->image.empty() || depth->image.empty()) {
      fail(set.timestamp_s, "corrupt table Kinect frame", sensors, context);
      return;
    }
    const cv::Mat depth_m = depth_.metres(sensor, depth->image, colour->image.size());
    if (depth_m.empty()) {
      fail(set.timestamp_s,
           "depth is not on the colour grid and the rig file has no depth camera / colour_from_depth",
           sensors, context);
      return;
    }
    const tracking::TableFrame frame = tracker_.process(colour->image, depth_m, sensor.colour);
    if (!frame.success) {
      fail(set.timestamp_s, "no table in view", sensors, context);
      return;
    }
    const auto& world_from_sensor = sensor.world_from_sensor;
    std::vector<world::TrackedObject> objects;
    for (const auto& o : frame.objects) {
      if (!o.position_in_cam.allFinite()) continue;  // no depth at its centre
      objects.push_back({int(o.id), world_from_sensor * o.position_in_cam});
    }
    context.world.set_objects(set.timestamp_s, objects);
    context.sources.set("objects", sensors);
    if (frame.plane.success) {
      context.world.set_table(set.timestamp_s, table_points(frame.plane, sensor));
      context.sources.set("table", sensors);
    }
    confidence_ = 1;
  }
  double tracking_confidence() const override { return confidence_; }

 private:
  static const Frame* find(const FrameSet& set, const std::string& sensor, world::StreamKind kind) {
    for (const auto& [key, frame] : set.frames) {
      if (frame.sensor_id == sensor && frame.stream == kind) return &frame;
    }
    return nullptr;
  }

  /// V19: where the rays through the colour image's centre and two points 40 px from it meet the
  /// fitted table plane (camera frame), moved into the world.
  static world::TablePoints table_points(const tracking::TablePlane& plane,
                                         const geometry::SensorCalibration& sensor) {
    const auto& K = sensor.colour.intrinsics();
    auto on_plane = [&](double u, double v) {
      const Eigen::Vector3d ray((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const double denominator = plane.normal.dot(ray);
      const double s = std::abs(denominator) > 1e-9 ? -plane.offset / denominator : 0.0;
      return Eigen::Vector3d(sensor.world_from_sensor * Eigen::Vector3d(s * ray));
    };
    return {on_plane(K.cx, K.cy), on_plane(K.cx + 40, K.cy), on_plane(K.cx, K.cy + 40)};
  }

  void fail(double timestamp_s, const std::string& why, const std::vector<std::string>& sensors,
            ModuleContext& context) {
    context.world.invalidate("objects", timestamp_s);
    context.sources.set("objects", sensors, why);
    confidence_ = 0;
  }

  tracking::TableObjectTracker tracker_;
  DepthOnColour depth_;
  double confidence_ = 1;
};

}  // namespace

ModuleEntry objects_module_entry() {
  return module_entry_without_options(
      "objects",
      "the table Kinect's colour + depth through the table tracker (table and blob detection, labelled "
      "GM-PHD, "
      "depth lift, table plane): F8 getGripLocation, F13/F14 getObjects, F15 getObjectTableDistance, F19 "
      "identifyObject, F25 trackObject",
      [] { return std::make_unique<ObjectsModule>(); });
}

}  // namespace rigsense::rig
