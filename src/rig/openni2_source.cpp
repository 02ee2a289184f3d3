// OpenNI2: a live device (uri empty: the first one, else its URI) or an .oni recording (uri: the
// file; replayed at recorded speed, or as fast as possible when realtime is false). Colour is
// RGB888 -> BGR, depth DEPTH_1_MM (millimetres, the rig file's default depth_scale 1000).
#include "rigsense/rig/sources.hpp"

#ifdef RIGSENSE_HAVE_OPENNI2
#include <OpenNI.h>

#include <mutex>
#include <opencv2/imgproc.hpp>

#include "rigsense/rig/clock.hpp"
#endif

namespace rigsense::rig {
namespace {

#ifdef RIGSENSE_HAVE_OPENNI2
// OpenNI::initialize() is process-wide and reference-counted by OpenNI itself; guard the first call.
bool initialise_openni(std::string& error) {
  static std::once_flag once;
  static openni::Status status = openni::STATUS_OK;
  std::call_once(once, [] { status = openni::OpenNI::initialize(); });
  if (status != openni::STATUS_OK) error = openni::OpenNI::getExtendedError();
  return status == openni::STATUS_OK;
}

class OpenNI2Source final : public Source {
 public:
  explicit OpenNI2Source(SourceConfig config) : config_(std::move(config)) {}
  ~OpenNI2Source() override { close(); }
  const std::string& id() const override { return config_.id; }
  std::string kind() const override { return "openni2"; }

  void open() override {
    close();
    std::string error;
    if (!initialise_openni(error))
      throw SourceError(config_.id + ": device not found: OpenNI2 init failed: " + error);
    const char* uri = config_.uri.empty() ? openni::ANY_DEVICE : config_.uri.c_str();
    if (device_.open(uri) != openni::STATUS_OK) {
      throw SourceError(config_.id + ": device not found: OpenNI2 cannot open " +
                        (config_.uri.empty() ? std::string("any device") : "'" + config_.uri + "'") + ": " +
                        openni::OpenNI::getExtendedError());
    }
    if (auto* playback = device_.getPlaybackControl()) {
      playback->setRepeatEnabled(false);
      playback->setSpeed(config_.realtime ? float(config_.speed) : -1.0f);  // -1: as fast as read
    }
    streams_.clear();
    if (has_stream(config_, "colour") && device_.hasSensor(openni::SENSOR_COLOR)) add(openni::SENSOR_COLOR);
    if (has_stream(config_, "depth") && device_.hasSensor(openni::SENSOR_DEPTH)) add(openni::SENSOR_DEPTH);
    if (streams_.empty()) {
      device_.close();
      throw SourceError(config_.id + ": OpenNI2 device has none of the requested streams");
    }
  }

  ReadResult read() override {
    ReadResult result;
    std::vector<openni::VideoStream*> pointers;
    for (auto& stream : streams_) pointers.push_back(stream.get());
    int ready = -1;
    const auto status = openni::OpenNI::waitForAnyStream(pointers.data(), int(pointers.size()), &ready, 100);
    if (status == openni::STATUS_TIME_OUT) {
      if (auto* playback = device_.getPlaybackControl()) {
        // A recording that stops delivering has reached its end (repeat is off).
        if (++idle_waits_ > 10) result.status = ReadStatus::ended;
      }
      return result;
    }
    if (status != openni::STATUS_OK || ready < 0) {
      result.status = ReadStatus::failed;
      result.message = config_.id + ": OpenNI2 lost the device: " + openni::OpenNI::getExtendedError();
      return result;
    }
    idle_waits_ = 0;
    openni::VideoFrameRef ref;
    if (pointers[ready]->readFrame(&ref) != openni::STATUS_OK || !ref.isValid()) {
      Frame frame;
      frame.sensor_id = config_.id;
      frame.corrupt = true;
      frame.host_time_s = frame.capture_time_s = wall_time_s();
      result.frames.push_back(std::move(frame));
      result.status = ReadStatus::frames;
      return result;
    }
    Frame frame;
    frame.sensor_id = config_.id;
    frame.sequence = ref.getFrameIndex();
    frame.device_time_s = double(ref.getTimestamp()) * 1e-6;  // OpenNI timestamps are microseconds
    frame.host_time_s = wall_time_s();
    frame.capture_time_s = frame.host_time_s;
    const cv::Mat view(ref.getHeight(), ref.getWidth(),
                       ref.getSensorType() == openni::SENSOR_COLOR ? CV_8UC3 : CV_16UC1,
                       const_cast<void*>(ref.getData()), std::size_t(ref.getStrideInBytes()));
    if (ref.getSensorType() == openni::SENSOR_COLOR) {
      frame.stream = world::StreamKind::colour;
      cv::cvtColor(view, frame.image, cv::COLOR_RGB2BGR);
    } else {
      frame.stream = world::StreamKind::depth;
      frame.image = view.clone();
    }
    result.frames.push_back(std::move(frame));
    result.status = ReadStatus::frames;
    return result;
  }

  void close() override {
    for (auto& stream : streams_) {
      stream->stop();
      stream->destroy();
    }
    streams_.clear();
    if (device_.isValid()) device_.close();
  }

 private:
  void add(openni::SensorType type) {
    auto stream = std::make_unique<openni::VideoStream>();
    if (stream->create(device_, type) != openni::STATUS_OK) return;
    if (auto* playback = device_.getPlaybackControl(); !playback) {
      openni::VideoMode mode = stream->getVideoMode();
      mode.setPixelFormat(type == openni::SENSOR_COLOR ? openni::PIXEL_FORMAT_RGB888
                                                       : openni::PIXEL_FORMAT_DEPTH_1_MM);
      stream->setVideoMode(mode);
    }
    if (stream->start() != openni::STATUS_OK) return;
    streams_.push_back(std::move(stream));
  }

  SourceConfig config_;
  openni::Device device_;
  std::vector<std::unique_ptr<openni::VideoStream>> streams_;
  int idle_waits_ = 0;
};
#else
class OpenNI2Source final : public Source {
 public:
  explicit OpenNI2Source(SourceConfig config) : config_(std::move(config)) {}
  const std::string& id() const override { return config_.id; }
  std::string kind() const override { return "openni2"; }
  void open() override {
    throw SourceError(config_.id + ": device not found: this build has no OpenNI2 (install libopenni2-dev)");
  }
  ReadResult read() override { return ReadResult::failure("no OpenNI2"); }
  void close() override {}

 private:
  SourceConfig config_;
};
#endif

}  // namespace

std::unique_ptr<Source> make_openni2_source(const SourceConfig& config) {
  return std::make_unique<OpenNI2Source>(config);
}

}  // namespace rigsense::rig
