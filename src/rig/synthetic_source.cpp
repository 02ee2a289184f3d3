// A deterministic source for tests, benchmarks and nodes without hardware: a textured colour
// pattern with a moving disc, a depth ramp, and a Kinect v1 skeleton walking back and forth in
// the world (with `people` > 1, seated adults beside), seen from the sensor's pose. Faults on request: the
// device "unplugs" after N frames (and comes back on reopen), every k-th frame arrives corrupt, the wall
// clock is skewed.
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/sources.hpp"
#include "rigsense/rig/synthetic_person.hpp"

namespace rigsense::rig {
namespace {

class SyntheticSource final : public Source {
 public:
  explicit SyntheticSource(SourceConfig config) : config_(std::move(config)), random_(config_.seed) {
    base_ = cv::Mat(config_.height, config_.width, CV_8UC3);
    cv::randu(base_, cv::Scalar::all(40), cv::Scalar::all(200));
    cv::GaussianBlur(base_, base_, cv::Size(0, 0), 3.0);
  }
  const std::string& id() const override { return config_.id; }
  std::string kind() const override { return "synthetic"; }

  void open() override {
    if (opened_once_ && config_.fail_after_frames > 0) frames_since_open_ = 0;
    opened_once_ = true;
    if (!started_) {
      const double now_s = monotonic_time_s();
      start_monotonic_s_ = config_.start_monotonic_s > 0 ? config_.start_monotonic_s : now_s;
      start_wall_s_ = wall_time_s() + (start_monotonic_s_ - now_s);
      started_ = true;
    }
    frames_since_open_ = 0;
  }

  ReadResult read() override {
    ReadResult result;
    const double period = 1.0 / config_.fps;
    const double stream_time_s = double(sequence_) * period;
    if (config_.duration_s > 0 && stream_time_s >= config_.duration_s) {
      result.status = ReadStatus::ended;
      return result;
    }
    if (config_.fail_after_frames > 0 && frames_since_open_ >= config_.fail_after_frames) {
      result.status = ReadStatus::failed;
      result.message =
          config_.id + ": synthetic device unplugged after " + std::to_string(frames_since_open_) + " frames";
      return result;
    }
    if (config_.realtime) {
      const double due = start_monotonic_s_ + stream_time_s / config_.speed;
      const double wait = due - monotonic_time_s();
      if (wait > 0.1) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        return result;
      }
      if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    }
    const std::int64_t sequence = sequence_++;
    ++frames_since_open_;
    const bool corrupt = config_.corrupt_every > 0 && (sequence + 1) % config_.corrupt_every == 0;
    // Flat out, stream time is the clock (deterministic); live, the (skewed) wall clock.
    const double capture_time_s =
        (config_.realtime ? start_wall_s_ + stream_time_s / config_.speed : start_wall_s_ + stream_time_s) +
        config_.clock_offset_s;
    const double host_time_s = wall_time_s();
    auto make = [&](world::StreamKind stream) {
      Frame frame;
      frame.sensor_id = config_.id;
      frame.stream = stream;
      frame.sequence = sequence;
      frame.capture_time_s = capture_time_s;
      frame.device_time_s = stream_time_s;
      frame.host_time_s = host_time_s;
      frame.corrupt = corrupt;
      return frame;
    };
    if (has_stream(config_, "colour")) {
      Frame frame = make(world::StreamKind::colour);
      if (!corrupt) {
        frame.image = base_.clone();
        const double phase = 2 * M_PI * stream_time_s / 4.0;
        const cv::Point centre(int(config_.width * (0.5 + 0.3 * std::cos(phase))), int(config_.height * 0.5));
        cv::circle(frame.image, centre, std::max(4, config_.height / 8), cv::Scalar(30, 200, 240),
                   cv::FILLED);
      }
      result.frames.push_back(std::move(frame));
    }
    if (has_stream(config_, "depth")) {
      Frame frame = make(world::StreamKind::depth);
      if (!corrupt) {
        frame.image = cv::Mat(config_.height, config_.width, CV_16UC1);
        for (int v = 0; v < config_.height; ++v) frame.image.row(v).setTo(1000 + 4 * v);
      }
      result.frames.push_back(std::move(frame));
    }
    if (has_stream(config_, "audio")) {
      Frame frame = make(world::StreamKind::audio);
      frame.audio_rate_hz = 16000;
      const int samples = int(std::round(16000 * period));
      frame.audio = cv::Mat(samples, 4, CV_32FC1);
      std::normal_distribution<float> noise(0.f, 0.01f);
      for (int i = 0; i < samples; ++i) {
        for (int c = 0; c < 4; ++c) frame.audio.at<float>(i, c) = noise(random_);
      }
      result.frames.push_back(std::move(frame));
    }
    if (has_stream(config_, "skeleton")) {
      Frame frame = make(world::StreamKind::skeleton);
      if (!corrupt) {
        const auto sensor_from_world = config_.world_from_sensor.inverse();
        std::normal_distribution<double> noise(0.0, 0.005);
        const auto seen = [&](const world::Skeleton& in_world) {
          world::Skeleton in_sensor = in_world;
          for (auto& joint : in_sensor.joints)
            joint =
                sensor_from_world * joint + Eigen::Vector3d(noise(random_), noise(random_), noise(random_));
          return in_sensor;
        };
        frame.skeleton_in_sensor = seen(synthetic_person_in_world(stream_time_s));
        if (config_.people > 1) {
          frame.skeleton_in_sensor.id = 1;
          frame.bodies_in_sensor.push_back(frame.skeleton_in_sensor);
          for (int k = 1; k < config_.people; ++k)
            frame.bodies_in_sensor.push_back(seen(synthetic_adult_in_world(stream_time_s, k)));
        }
      }
      result.frames.push_back(std::move(frame));
    }
    result.status = ReadStatus::frames;
    return result;
  }

  void close() override {}

 private:
  SourceConfig config_;
  std::mt19937 random_;
  cv::Mat base_;
  bool started_ = false, opened_once_ = false;
  double start_monotonic_s_ = 0, start_wall_s_ = 0;
  std::int64_t sequence_ = 0, frames_since_open_ = 0;
};

}  // namespace

std::unique_ptr<Source> make_synthetic_source(const SourceConfig& config) {
  return std::make_unique<SyntheticSource>(config);
}

}  // namespace rigsense::rig
