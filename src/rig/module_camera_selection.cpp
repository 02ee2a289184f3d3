// The camera selection module (report 001 §5.1, Fig. 5.1/5.2) as wired today: detection stage =
// OpenCV's frontal-face LBP cascade (lbpcascade_frontalface_improved, ~3x faster than the Haar one
// at equal recall here) on every camera, each camera scored by the cascade's level weight of its
// best face (a frontal face passes more stages with more margin than a turned one, so the weight
// orders views by frontality); the camera with the highest score is selected. The detection stage
// runs on its own thread, beside the pipeline: the runner asks for it every N sets or on a
// confidence drop, keeps tracking meanwhile, and adopts the result when it is ready, so a slow
// detector lowers the selection's update rate, not the frame rate. Tracking stage = normalised
// cross-correlation of the last face patch in a window around it on the selected camera only; its peak is the
// tracking confidence, and a drop below the runner's threshold brings the detection stage back. The face
// front end's landmark-based score (the report's score) replaces the cascade weight once it lands
// (docs/runner.md). Face positions in 3-D assume a face 0.16 m wide (no depth on the USB cameras): Z = fx *
// 0.16 / width_px, then x_in_world = world_from_sensor * x_in_cam.
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <optional>
#include <thread>

#include "rigsense/rig/module.hpp"

namespace rigsense::rig {
namespace {

constexpr double kFaceWidthM = 0.16;
constexpr const char* kCascade = "/usr/share/opencv4/lbpcascades/lbpcascade_frontalface_improved.xml";

struct CameraFace {
  cv::Rect box_px;  ///< in the full-size image
  double score = 0;
  double timestamp_s = 0;
};

class CameraSelectionModule final : public Module {
 public:
  CameraSelectionModule() {
    if (!cascade_.load(kCascade))
      load_error_ = std::string("cannot load ") + kCascade + " (install opencv-data)";
    detector_ = std::thread([this] { detector_loop(); });
  }
  ~CameraSelectionModule() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    cv_.notify_all();
    detector_.join();
  }
  std::string name() const override { return "camera_selection"; }

  void process(const FrameSet& set, bool detection_stage, ModuleContext& context) override {
    std::vector<const Frame*> cameras;
    for (const auto& [key, frame] : set.frames) {
      if (frame.stream != StreamKind::colour || frame.corrupt || frame.image.empty()) continue;
      const auto& kind = context.rig.sensor(frame.sensor_id).kind;
      if (kind == "camera") cameras.push_back(&frame);
    }
    if (cameras.empty()) return;
    if (!load_error_.empty()) {
      invalidate(set.timestamp_s, load_error_, context);
      return;
    }
    if (detection_stage) submit(cameras, set.timestamp_s);
    adopt_detection();
    const Frame* selected = nullptr;
    for (const Frame* f : cameras) {
      if (f->sensor_id == selected_) selected = f;
    }
    if (has_face_ && selected && !fresh_detection_) track(*selected);
    fresh_detection_ = false;
    publish(has_face_ ? selected : nullptr, set.timestamp_s, context);
  }

  /// With no face there is nothing to track: the periodic detection stage looks again.
  double tracking_confidence() const override { return has_face_ ? confidence_ : 1.0; }
  std::map<std::string, std::string> status() const override {
    return {{"selected_camera", has_face_ ? selected_ : std::string("none")}};
  }

 private:
  struct Job {
    std::vector<std::pair<std::string, cv::Mat>> images;  ///< camera id, colour image (shared, not copied)
    double timestamp_s = 0;
  };
  struct Detection {
    std::map<std::string, CameraFace> faces;
    std::string best;
    cv::Mat best_image;
  };

  void submit(const std::vector<const Frame*>& cameras, double timestamp_s) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (busy_) return;  // the last detection is still running: keep tracking
    Job job;
    for (const Frame* f : cameras) job.images.emplace_back(f->sensor_id, f->image);
    job.timestamp_s = timestamp_s;
    job_ = std::move(job);
    busy_ = true;
    cv_.notify_all();
  }

  void adopt_detection() {
    std::optional<Detection> done;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done.swap(result_);
    }
    if (!done) return;
    faces_ = done->faces;
    has_face_ = !done->best.empty();
    if (!has_face_) return;
    selected_ = done->best;
    const cv::Rect image(0, 0, done->best_image.cols, done->best_image.rows);
    cv::cvtColor(done->best_image(faces_[selected_].box_px & image), template_, cv::COLOR_BGR2GRAY);
    confidence_ = 1.0;
    fresh_detection_ = false;
  }

  void detector_loop() {
    while (true) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [&] { return quit_ || job_.has_value(); });
        if (quit_) return;
        job = std::move(*job_);
        job_.reset();
      }
      Detection detection = detect(job);
      std::lock_guard<std::mutex> lock(mutex_);
      result_ = std::move(detection);
      busy_ = false;
    }
  }

  Detection detect(const Job& job) {
    Detection out;
    double best_score = 0;
    for (const auto& [id, colour] : job.images) {
      cv::Mat grey, small;
      cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
      const double scale = colour.cols > 800 ? 0.5 : 1.0;  // VGA at full size: half misses 80 px faces
      cv::resize(grey, small, cv::Size(), scale, scale, cv::INTER_AREA);
      cv::equalizeHist(small, small);
      std::vector<cv::Rect> boxes;
      std::vector<int> levels;
      std::vector<double> weights;
      cascade_.detectMultiScale(small, boxes, levels, weights, 1.15, 3, 0, cv::Size(24, 24), cv::Size(),
                                true);
      CameraFace face;
      for (std::size_t i = 0; i < boxes.size(); ++i) {
        if (weights[i] > face.score) {
          face.score = weights[i];
          const cv::Rect& b = boxes[i];
          face.box_px =
              cv::Rect(int(b.x / scale), int(b.y / scale), int(b.width / scale), int(b.height / scale));
        }
      }
      face.timestamp_s = job.timestamp_s;
      out.faces[id] = face;
      if (face.score > best_score) best_score = face.score, out.best = id, out.best_image = colour;
    }
    return out;
  }

  void track(const Frame& frame) {
    CameraFace& face = faces_[frame.sensor_id];
    const cv::Rect image(0, 0, frame.image.cols, frame.image.rows);
    const cv::Rect window =
        cv::Rect(face.box_px.x - face.box_px.width / 2, face.box_px.y - face.box_px.height / 2,
                 face.box_px.width * 2, face.box_px.height * 2) &
        image;
    if (template_.empty() || window.width < template_.cols || window.height < template_.rows) {
      confidence_ = 0;
      return;
    }
    cv::Mat grey, response;
    cv::cvtColor(frame.image(window), grey, cv::COLOR_BGR2GRAY);
    cv::matchTemplate(grey, template_, response, cv::TM_CCOEFF_NORMED);
    double peak;
    cv::Point at;
    cv::minMaxLoc(response, nullptr, &peak, nullptr, &at);
    confidence_ = std::max(0.0, peak);
    face.box_px.x = window.x + at.x;
    face.box_px.y = window.y + at.y;
  }

  // V2 (selected camera: its index in the rig file), V6 + V18 (the face, and which camera saw it),
  // V11 (the head: the face's centre).
  void publish(const Frame* selected, double timestamp_s, ModuleContext& context) {
    const bool valid = has_face_ && selected != nullptr;
    if (!valid) {
      invalidate(timestamp_s, "no face on any camera", context);
      return;
    }
    int index = -1;
    for (std::size_t i = 0; i < context.rig.sensors.size(); ++i) {
      if (context.rig.sensors[i].id == selected_) index = int(i);
    }
    const auto& sensor = context.rig.sensor(selected_);
    const CameraFace& face = faces_[selected_];
    const auto& K = sensor.colour.intrinsics();
    const double z = K.fx * kFaceWidthM / std::max(1, face.box_px.width);
    const Eigen::Vector3d in_cam((face.box_px.x + face.box_px.width / 2.0 - K.cx) * z / K.fx,
                                 (face.box_px.y + face.box_px.height / 2.0 - K.cy) * z / K.fy, z);
    const Eigen::Vector3d in_world = sensor.world_from_sensor * in_cam;
    context.world.set_selected_camera(timestamp_s, index);
    context.world.set_faces(timestamp_s, {in_world}, index);
    context.world.set_head(timestamp_s, in_world);
    for (const char* entry : {"selected_camera", "faces", "head"}) context.sources.set(entry, {selected_});
  }

  void invalidate(double timestamp_s, const std::string& why, ModuleContext& context) {
    for (const char* entry : {"selected_camera", "faces", "head"}) {
      context.world.invalidate(entry, timestamp_s);
      context.sources.set(entry, {}, why);
    }
  }

  cv::CascadeClassifier cascade_;  // used by the detector thread only
  std::thread detector_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<Job> job_;
  std::optional<Detection> result_;
  bool busy_ = false, quit_ = false, fresh_detection_ = false;
  std::string load_error_;
  std::map<std::string, CameraFace> faces_;
  std::string selected_;
  bool has_face_ = false;
  double confidence_ = 0;
  cv::Mat template_;
};

}  // namespace

std::unique_ptr<Module> make_camera_selection_module() { return std::make_unique<CameraSelectionModule>(); }

}  // namespace rigsense::rig
