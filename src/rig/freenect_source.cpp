// Kinect v1 through libfreenect: colour (640x480 RGB -> BGR), depth in millimetres (FREENECT_DEPTH_MM,
// unregistered: registration is the rig file's colour_from_depth), and the four microphones
// (32-bit PCM at 16 kHz -> float). libfreenect delivers through callbacks from
// freenect_process_events; read() pumps events for up to 100 ms and returns what arrived.
#include "rigsense/rig/sources.hpp"

#ifdef RIGSENSE_HAVE_FREENECT
#include <libfreenect.h>
#include <libfreenect_audio.h>
#include <sys/time.h>

#include <opencv2/imgproc.hpp>

#include "rigsense/rig/clock.hpp"
#endif

namespace rigsense::rig {
namespace {

#ifdef RIGSENSE_HAVE_FREENECT
class FreenectSource final : public Source {
 public:
  explicit FreenectSource(SourceConfig config) : config_(std::move(config)) {}
  ~FreenectSource() override { close(); }
  const std::string& id() const override { return config_.id; }
  std::string kind() const override { return "freenect"; }

  void open() override {
    close();
    if (freenect_init(&context_, nullptr) < 0) {
      context_ = nullptr;
      throw SourceError(config_.id + ": device not found: libfreenect cannot initialise USB");
    }
    freenect_set_log_level(context_, FREENECT_LOG_FATAL);  // the library never prints
    int subdevices = FREENECT_DEVICE_CAMERA;
    if (has_stream(config_, "audio")) subdevices |= FREENECT_DEVICE_AUDIO;
    freenect_select_subdevices(context_, freenect_device_flags(subdevices));
    const int index = std::max(0, config_.device_index);
    const int count = freenect_num_devices(context_);
    if (count <= index) {
      close();
      throw SourceError(config_.id + ": device not found: libfreenect sees " + std::to_string(count) +
                        " Kinect v1, wanted device " + std::to_string(index));
    }
    if (freenect_open_device(context_, &device_, index) < 0) {
      device_ = nullptr;
      close();
      throw SourceError(config_.id + ": cannot open Kinect v1 device " + std::to_string(index) +
                        " (in use, or no permission on the USB device)");
    }
    freenect_set_user(device_, this);
    if (has_stream(config_, "colour")) {
      freenect_set_video_mode(device_,
                              freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_VIDEO_RGB));
      freenect_set_video_callback(device_, &FreenectSource::on_video);
      freenect_start_video(device_);
    }
    if (has_stream(config_, "depth")) {
      freenect_set_depth_mode(device_,
                              freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_DEPTH_MM));
      freenect_set_depth_callback(device_, &FreenectSource::on_depth);
      freenect_start_depth(device_);
    }
    if (has_stream(config_, "audio")) {
      freenect_set_audio_in_callback(device_, &FreenectSource::on_audio);
      freenect_start_audio(device_);
    }
  }

  ReadResult read() override {
    ReadResult result;
    timeval timeout{0, 100000};
    if (freenect_process_events_timeout(context_, &timeout) < 0) {
      result.status = ReadStatus::failed;
      result.message = config_.id + ": libfreenect lost the device (unplugged?)";
      return result;
    }
    result.frames.swap(pending_);
    result.status = result.frames.empty() ? ReadStatus::timeout : ReadStatus::frames;
    return result;
  }

  void close() override {
    if (device_) {
      freenect_stop_video(device_);
      freenect_stop_depth(device_);
      freenect_stop_audio(device_);
      freenect_close_device(device_);
      device_ = nullptr;
    }
    if (context_) {
      freenect_shutdown(context_);
      context_ = nullptr;
    }
    pending_.clear();
  }

 private:
  static constexpr double kTimestampHz = 60e6;  // the Kinect's frame timestamp counter

  Frame make(world::StreamKind stream, std::int64_t& sequence, std::uint32_t device_ticks) {
    Frame frame;
    frame.sensor_id = config_.id;
    frame.stream = stream;
    frame.sequence = sequence++;
    frame.host_time_s = wall_time_s();
    frame.capture_time_s = frame.host_time_s;
    frame.device_time_s = double(device_ticks) / kTimestampHz;
    return frame;
  }
  static void on_video(freenect_device* device, void* rgb, std::uint32_t timestamp) {
    auto* self = static_cast<FreenectSource*>(freenect_get_user(device));
    Frame frame = self->make(world::StreamKind::colour, self->colour_sequence_, timestamp);
    cv::cvtColor(cv::Mat(480, 640, CV_8UC3, rgb), frame.image, cv::COLOR_RGB2BGR);
    self->pending_.push_back(std::move(frame));
  }
  static void on_depth(freenect_device* device, void* depth_mm, std::uint32_t timestamp) {
    auto* self = static_cast<FreenectSource*>(freenect_get_user(device));
    Frame frame = self->make(world::StreamKind::depth, self->depth_sequence_, timestamp);
    frame.image = cv::Mat(480, 640, CV_16UC1, depth_mm).clone();
    self->pending_.push_back(std::move(frame));
  }
  static void on_audio(freenect_device* device, int samples, std::int32_t* mic1, std::int32_t* mic2,
                       std::int32_t* mic3, std::int32_t* mic4, std::int16_t*, void*) {
    auto* self = static_cast<FreenectSource*>(freenect_get_user(device));
    Frame frame = self->make(world::StreamKind::audio, self->audio_sequence_, 0);
    frame.device_time_s = std::numeric_limits<double>::quiet_NaN();
    frame.audio_rate_hz = 16000;
    frame.audio = cv::Mat(samples, 4, CV_32FC1);
    const std::int32_t* mics[4] = {mic1, mic2, mic3, mic4};
    for (int i = 0; i < samples; ++i) {
      for (int c = 0; c < 4; ++c) frame.audio.at<float>(i, c) = float(double(mics[c][i]) / 2147483648.0);
    }
    self->pending_.push_back(std::move(frame));
  }

  SourceConfig config_;
  freenect_context* context_ = nullptr;
  freenect_device* device_ = nullptr;
  std::vector<Frame> pending_;
  std::int64_t colour_sequence_ = 0, depth_sequence_ = 0, audio_sequence_ = 0;
};
#else
class FreenectSource final : public Source {
 public:
  explicit FreenectSource(SourceConfig config) : config_(std::move(config)) {}
  const std::string& id() const override { return config_.id; }
  std::string kind() const override { return "freenect"; }
  void open() override {
    throw SourceError(config_.id +
                      ": device not found: this build has no libfreenect (install libfreenect-dev)");
  }
  ReadResult read() override { return ReadResult::failure("no libfreenect"); }
  void close() override {}

 private:
  SourceConfig config_;
};
#endif

}  // namespace

std::unique_ptr<Source> make_freenect_source(const SourceConfig& config) {
  return std::make_unique<FreenectSource>(config);
}

}  // namespace rigsense::rig
