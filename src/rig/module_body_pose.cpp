// Skeletons from colour + depth, in the runner itself (issue 26 part 2): a Kinect v1 has no body
// tracker in libfreenect or OpenNI2, so on a live rig without an external tracker the bodies come
// from the images. For every Kinect of the rig with colour and depth in the set and no skeleton
// stream of its own, the pose network finds every person in the colour image (body::PoseEstimator:
// BlazePose's detector, then its landmark network on each person's region, tracked from frame to
// frame with the detector every redetect_interval frames), the keypoints are lifted with the depth
// registered to the colour image (body::lift_keypoints: the nearest depth cluster in a window,
// background rejection, the surface-to-centre offset per joint) into the colour camera's frame,
// which is the sensor's frame of the rig file, and become upper-body skeletons
// (body::skeleton_from_pose). They go to the skeleton module as skeleton frames of that sensor
// (ModuleContext::skeletons_from_images), which tracks the people and tells the child apart.
// On a live rig (BodyPoseOptions::background) the network runs on a thread of its own per Kinect,
// on that Kinect's latest frame when it is free: a set never waits for it, and its bodies join the
// first set after they are done, with their colour frame's capture time (module_skeleton.cpp takes
// them at that time when they are the set's only bodies).
#include <limits>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include "background_task.hpp"
#include "depth_on_colour.hpp"
#include "module_registry.hpp"
#include "rigsense/body/lift_keypoints.hpp"
#include "rigsense/body/pose_estimator.hpp"
#include "rigsense/body/pose_skeleton.hpp"
#include "rigsense/rig/module.hpp"
#include "rigsense/rig/skeleton_conversion.hpp"

namespace rigsense::rig {
namespace {

class BodyPoseModule final : public Module {
 public:
  explicit BodyPoseModule(BodyPoseModuleOptions options) : options_(std::move(options).body_pose) {}
  std::string name() const override { return "body_pose"; }

  /// One estimator per Kinect of the rig, made before the sensors start.
  void prepare(ModuleContext& context) override {
    for (const auto& sensor : context.rig.sensors) {
      if (sensor.kind.rfind("kinect", 0) != 0 && sensor.kind != "openni") continue;
      Camera& camera = cameras_[sensor.id];
      if (camera.estimator || !load(camera, context)) continue;
      // OpenCV dnn sets each network up at its first forward pass (about 0.1 s): run both once now.
      const auto& k = sensor.colour.intrinsics();
      const cv::Mat blank(k.height > 0 ? k.height : 480, k.width > 0 ? k.width : 640, CV_8UC3,
                          cv::Scalar::all(0));
      camera.estimator->detect(blank);
      body::PoseRoi roi;
      roi.centre_px = {blank.cols / 2.0, blank.rows / 2.0};
      roi.size_px = blank.rows / 2.0;
      camera.estimator->landmarks_in(blank, roi);
      camera.estimator->reset_tracking();
    }
  }

  void process(const FrameSet& set, bool, ModuleContext& context) override {
    // Unset: beside the sets when every source runs at sensor speed, in them when one is read flat out.
    const bool background = options_.background.value_or(!context.sources_flat_out);
    for (const auto& sensor : context.rig.sensors) {
      if (sensor.kind.rfind("kinect", 0) != 0 && sensor.kind != "openni") continue;
      Camera& camera = cameras_[sensor.id];
      if (auto done = camera.lane.take_finished(context.sources, {}, {}))
        deliver(camera, std::move(*done), context);
      const Frame* colour = set.find(sensor.id, world::StreamKind::colour);
      const Frame* depth = set.find(sensor.id, world::StreamKind::depth);
      if (!colour || !depth || set.find(sensor.id, world::StreamKind::skeleton))
        continue;  // a tracker's is better
      // Every `every`-th set; beside the sets, a due frame that finds the lane busy leaves the
      // turn to the next set's frame (not the next `every`-th).
      if (++camera.sets_since_run < std::uint64_t(options_.every)) continue;
      if (!camera.estimator && !load(camera, context)) continue;
      if (!background) {
        camera.sets_since_run = 0;
        deliver(camera, estimate(camera, sensor, *colour, *depth), context);
      } else if (camera.lane.busy()) {
        ++camera.skipped_busy;  // the network is still on an earlier frame: this one is left out
      } else {
        camera.sets_since_run = 0;
        // The frames' images are the sources' own (a new buffer each frame): copies of the
        // headers keep them alive for the lane.
        camera.lane.start([&camera, &sensor, colour = *colour, depth = *depth] {
          return estimate(camera, sensor, colour, depth);
        });
      }
    }
  }

  std::map<std::string, std::string> status() const override {
    std::map<std::string, std::string> out;
    for (const auto& [id, camera] : cameras_) {
      std::ostringstream text;
      text << camera.status << ", " << camera.people << " people, the network on " << camera.estimates
           << " frames";
      if (camera.skipped_busy > 0) text << " (" << camera.skipped_busy << " left out while it was busy)";
      out["body_pose." + id] = text.str();
    }
    return out;
  }

 private:
  /// The lanes yield to the frame thread: the sets keep their CPU, the network takes what is left.
  static constexpr int kLaneNiceIncrement = 10;

  /// One frame's bodies: a skeleton frame of the sensor (corrupt when its images were), or none
  /// with why.
  struct Estimate {
    std::optional<Frame> skeletons;
    std::string status;
  };

  struct Camera {
    std::unique_ptr<body::PoseEstimator> estimator;
    DepthOnColour depth;
    std::uint64_t sets_since_run = std::numeric_limits<std::uint32_t>::max();  ///< the first frame runs
    std::uint64_t estimates = 0;     ///< frames the network ran on (not corrupt ones)
    std::uint64_t skipped_busy = 0;  ///< frames left out while it was on an earlier one (background)
    int people = 0;
    bool failed = false;
    std::string status = "starting";
    /// The network beside the sets (background), one lane per Kinect: with two Kinects in view of
    /// two people it ran on 108 frames in 10 s against 84 for one lane taking the Kinects in turn,
    /// at no worse latency (scripts/bench-dream-rig --configs network --people-photo, two runs
    /// each). Last: its destructor waits for the work, which uses the members above.
    BackgroundTask<Estimate> lane{kLaneNiceIncrement};
  };

  /// The network and the lifting on one frame of `sensor` (on the set's thread or the camera's
  /// lane; only one at a time per camera uses its estimator and depth registration).
  static Estimate estimate(Camera& camera, const geometry::SensorCalibration& sensor, const Frame& colour,
                           const Frame& depth) {
    Frame out;
    out.sensor_id = sensor.id;
    out.stream = world::StreamKind::skeleton;
    out.sequence = colour.sequence;
    out.capture_time_s = colour.capture_time_s;
    out.device_time_s = colour.device_time_s;
    out.host_time_s = colour.host_time_s;
    if (colour.corrupt || depth.corrupt || colour.image.empty() || depth.image.empty()) {
      out.corrupt = true;
      return {std::move(out), ""};  // the status stays what it was
    }
    try {
      const cv::Mat depth_m = camera.depth.metres(sensor, depth.image, colour.image.size());
      if (depth_m.empty())
        return {std::nullopt, "depth is not on the colour grid and the rig file cannot register it"};
      const auto people = camera.estimator->track(colour.image);
      const Eigen::Matrix3d K = sensor.colour.intrinsics().matrix();
      for (std::size_t i = 0; i < people.size(); ++i) {
        const body::Joints3dc lifted = body::lift_keypoints(people[i].keypoints, depth_m, K);
        world::Skeleton upper = to_world_skeleton(
            body::skeleton_from_pose(lifted, body::JointSet::upper_body, colour.capture_time_s, int(i)));
        upper.id = int(i);
        if (upper.tracked) out.bodies_in_sensor.push_back(upper);
      }
    } catch (const std::exception& e) {
      return {std::nullopt, std::string("the pose network failed: ") + e.what()};
    }
    if (!out.bodies_in_sensor.empty()) out.skeleton_in_sensor = out.bodies_in_sensor.front();
    return {std::move(out), "running"};
  }

  /// An estimate to the skeleton module (this set's skeletons from images) and the status.
  static void deliver(Camera& camera, Estimate done, ModuleContext& context) {
    if (!done.status.empty()) camera.status = std::move(done.status);
    if (!done.skeletons) return;
    if (!done.skeletons->corrupt) {
      ++camera.estimates;
      camera.people = int(done.skeletons->bodies_in_sensor.size());
    }
    context.skeletons_from_images.push_back(std::move(*done.skeletons));
  }

  /// The estimator of one Kinect, made at its first frame; a missing model is said once in the
  /// module's status and the Kinect gives no bodies (the rest of the rig goes on).
  bool load(Camera& camera, const ModuleContext&) {
    if (camera.failed) return false;
    try {
      camera.estimator = std::make_unique<body::PoseEstimator>(options_.estimator);
      return true;
    } catch (const std::exception& e) {
      camera.failed = true;
      camera.status = std::string("no pose model: ") + e.what();
      return false;
    }
  }

  const BodyPoseOptions options_;
  std::map<std::string, Camera> cameras_;  // a map: a new camera leaves the lanes' references valid
};

/// The "body_pose" object: the pose network's variant, rate and models (people_options.hpp).
BodyPoseOptions body_pose_from(const nlohmann::json& object, const std::string& base_dir) {
  ConfigObject o(object, "body_pose");
  BodyPoseOptions p;
  if (o.has("variant"))
    p.estimator.variant = body::pose_model_variant_from_name(o.text("variant", ""), "body_pose.variant");
  p.every = int(o.integer("every", p.every));
  if (o.has("background")) p.background = o.boolean("background", false);
  p.estimator.redetect_interval = int(o.integer("redetect_interval", p.estimator.redetect_interval));
  p.estimator.empty_redetect_interval =
      int(o.integer("empty_redetect_interval", p.estimator.empty_redetect_interval));
  p.estimator.max_people = int(o.integer("max_people", p.estimator.max_people));
  if (o.has("model_dir")) p.estimator.model_dir = resolve_config_path(o.text("model_dir", ""), base_dir);
  o.finish();
  return p;
}

}  // namespace

BodyPoseModuleOptions BodyPoseModuleOptions::parse(ConfigObject& top, const std::string& base_dir) {
  BodyPoseModuleOptions o;
  if (top.has("body_pose")) o.body_pose = body_pose_from(top.raw("body_pose"), base_dir);
  return o;
}

void BodyPoseModuleOptions::check(const std::vector<std::string>& modules) const {
  body_pose.check();
  require(!listed(modules, module_name) || !listed(modules, "skeleton") ||
              position(modules, module_name) < position(modules, "skeleton"),
          "modules", "body_pose must come before skeleton (the skeleton module uses its bodies)");
}

ModuleEntry body_pose_module_entry() {
  const BodyPoseOptions d;
  return module_entry<BodyPoseModuleOptions>(
      "skeletons from each Kinect's colour + registered depth by a pretrained pose network (BlazePose in "
      "OpenCV dnn, lifted with depth) for the skeleton module, where a Kinect has no tracker: every "
      "person; before skeleton",
      {{"body_pose",
        std::string("the body_pose module's pose network (docs/runner.md, \"Skeletons from colour + "
                    "depth\"):\n{variant: \"full\" | \"lite\" | \"heavy\" (default \"") +
            body::pose_model_variant_name(d.estimator.variant) + "\"), every: " + std::to_string(d.every) +
            ",\nbackground: true | false (unset: true when every source runs at sensor speed),\n"
            "redetect_interval: " +
            std::to_string(d.estimator.redetect_interval) + ", empty_redetect_interval: " +
            std::to_string(d.estimator.empty_redetect_interval) + ", max_people: " +
            std::to_string(d.estimator.max_people) + ",\nmodel_dir: \"\" (scripts/fetch-pose-model's)}"}},
      [](const BodyPoseModuleOptions& o) { return std::make_unique<BodyPoseModule>(o); });
}

}  // namespace rigsense::rig
