// Module 4 of report 001 Fig. 2.1: the child's skeleton from the Kinects. Each Kinect's skeleton
// is moved into the world (x_in_world = world_from_sensor * x_in_sensor, the rig file's pose);
// with two or more in the set they are fused joint by joint by the body kernels' fuse_views
// (weighted mean with rejection of disagreeing joints, thesis §2.4), and the result is the world
// state's skeleton (V20; its history V29 and the hands V12 follow from it).
#include "rigsense/body/fusion.hpp"
#include "rigsense/rig/module.hpp"
#include "rigsense/rig/skeleton_conversion.hpp"

namespace rigsense::rig {
namespace {

class SkeletonModule final : public Module {
 public:
  std::string name() const override { return "skeleton"; }

  void process(const FrameSet& set, bool, ModuleContext& context) override {
    std::vector<body::BodyView> views;
    std::vector<std::string> sensors;
    for (const auto& [key, frame] : set.frames) {
      if (frame.stream != StreamKind::skeleton) continue;
      sensors.push_back(frame.sensor_id);
      if (frame.corrupt || !frame.skeleton_in_sensor.tracked) continue;
      const auto& world_from_sensor = context.rig.sensor(frame.sensor_id).world_from_sensor;
      world::Skeleton in_world = frame.skeleton_in_sensor;
      for (auto& joint : in_world.joints) joint = world_from_sensor * joint;
      views.push_back({int(views.size()), to_body_skeleton(in_world, frame.capture_time_s)});
    }
    if (sensors.empty()) return;  // no skeleton stream in this set: keep the last state
    if (views.empty()) {
      context.world.invalidate("skeleton", set.timestamp_s);
      context.sources.set("skeleton", sensors, "no tracked skeleton");
      confidence_ = 0;
      return;
    }
    const body::Skeleton fused = views.size() == 1 ? views.front().skeleton_in_world
                                                   : body::fuse_views(views, int(views.size())).skeleton;
    context.world.set_skeleton(set.timestamp_s, to_world_skeleton(fused));
    context.sources.set("skeleton", sensors);
    confidence_ = 1;
  }
  double tracking_confidence() const override { return confidence_; }

 private:
  double confidence_ = 1;
};

}  // namespace

std::unique_ptr<Module> make_skeleton_module() { return std::make_unique<SkeletonModule>(); }

}  // namespace rigsense::rig
