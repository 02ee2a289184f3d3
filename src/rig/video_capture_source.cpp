// OpenCV VideoCapture: a camera index, a video file or a stream URL.
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/sources.hpp"

namespace rigsense::rig {
namespace {

class VideoCaptureSource final : public Source {
 public:
  explicit VideoCaptureSource(SourceConfig config) : config_(std::move(config)) {}
  const std::string& id() const override { return config_.id; }
  std::string kind() const override { return "video"; }

  void open() override {
    const bool device = config_.device_index >= 0;
    {
      // One open at a time in the process: OpenCV probes its backends on open, and the gphoto2
      // one is not thread-safe (three cameras opening at once crashed the runner about 1 run in 5,
      // in lt_dlsym under gp_abilities_list_load).
      static std::mutex opening;
      std::lock_guard<std::mutex> lock(opening);
      if (device) {
        capture_.open(config_.device_index);
      } else {
        capture_.open(config_.uri);
      }
    }
    if (!capture_.isOpened()) {
      throw SourceError(
          config_.id + ": device not found: VideoCapture cannot open " +
          (device ? "camera index " + std::to_string(config_.device_index) : "'" + config_.uri + "'"));
    }
    // A file is paced at its own rate when realtime; devices and streams pace themselves.
    is_file_ = !device && config_.uri.find("://") == std::string::npos;
    file_fps_ = capture_.get(cv::CAP_PROP_FPS);
    if (!(file_fps_ > 0 && file_fps_ < 1000)) file_fps_ = config_.fps;
    frame_count_ = is_file_ ? std::int64_t(capture_.get(cv::CAP_PROP_FRAME_COUNT)) : -1;
    start_wall_s_ = wall_time_s();
    start_monotonic_s_ = monotonic_time_s();
    sequence_ = 0;
  }

  ReadResult read() override {
    ReadResult result;
    if (is_file_ && config_.realtime) {
      const double due = start_monotonic_s_ + double(sequence_) / (file_fps_ * config_.speed);
      const double wait = due - monotonic_time_s();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, 0.1)));
      if (due - monotonic_time_s() > 0) return result;  // timeout: come back for the rest of the wait
    }
    cv::Mat image;
    const bool ok = capture_.read(image);
    Frame frame;
    frame.sensor_id = config_.id;
    frame.stream = world::StreamKind::colour;
    frame.sequence = sequence_++;
    frame.host_time_s = wall_time_s();
    if (!ok || image.empty()) {
      if (is_file_) {
        // A failed decode before the last frame is one corrupt frame, not the end of the file.
        const auto position = std::int64_t(capture_.get(cv::CAP_PROP_POS_FRAMES));
        if (frame_count_ > 0 && position < frame_count_ - 1 && corrupt_in_a_row_ < 8) {
          ++corrupt_in_a_row_;
          frame.corrupt = true;
          frame.capture_time_s = frame.host_time_s;
          result.status = ReadStatus::frames;
          result.frames.push_back(std::move(frame));
          return result;
        }
        result.status = ReadStatus::ended;
        return result;
      }
      result.status = ReadStatus::failed;
      result.message = config_.id + ": VideoCapture returned no frame (device unplugged?)";
      return result;
    }
    corrupt_in_a_row_ = 0;
    if (is_file_) {
      frame.device_time_s = capture_.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
      frame.capture_time_s = start_wall_s_ + double(frame.sequence) / file_fps_;
    } else {
      frame.capture_time_s = frame.host_time_s;
    }
    if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
    frame.image = std::move(image);
    result.status = ReadStatus::frames;
    result.frames.push_back(std::move(frame));
    return result;
  }

  void close() override { capture_.release(); }

 private:
  SourceConfig config_;
  cv::VideoCapture capture_;
  bool is_file_ = false;
  double file_fps_ = 30;
  std::int64_t frame_count_ = -1;
  double start_wall_s_ = 0, start_monotonic_s_ = 0;
  std::int64_t sequence_ = 0;
  int corrupt_in_a_row_ = 0;
};

}  // namespace

std::unique_ptr<Source> make_video_source(const SourceConfig& config) {
  return std::make_unique<VideoCaptureSource>(config);
}

}  // namespace rigsense::rig
