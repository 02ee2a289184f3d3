// Module 3 of report 001 Fig. 2.1 (sound direction) as wired: the front Kinect's four microphones
// through the audio kernels' streaming SRP-PHAT (include/rigsense/audio/streaming_doa.hpp, Kinect v1
// array geometry), one estimate per ~0.25 s with 0.1 s of cross-spectral memory. F16
// getSoundDirection = [horizontal_deg, vertical_deg] as seen from the Kinect (the seed's frame for
// it); the Kinect's linear array gives no elevation, so vertical is 0. The module writes V17 (the
// direction and its loudness); F16's state is 1 only when the estimate succeeded and the loudest
// frame is above the "sound_level" threshold (linear RMS re full scale, settable over the control
// socket: the seed's /threshold:i port), which the runner applies when it evaluates F16.
#include <cmath>

#include "module_registry.hpp"
#include "rigsense/audio/streaming_doa.hpp"
#include "rigsense/rig/module.hpp"

namespace rigsense::rig {
namespace {

class SoundModule final : public Module {
 public:
  std::string name() const override { return "sound"; }

  void process(const FrameSet& set, bool, ModuleContext& context) override {
    for (const auto& [key, frame] : set.frames) {
      if (frame.stream != world::StreamKind::audio || frame.corrupt || frame.audio.empty()) continue;
      if (frame.audio.cols != 4 || frame.audio_rate_hz != 16000) continue;  // the Kinect v1 array only
      if (sensor_.empty()) sensor_ = frame.sensor_id;  // the first Kinect with audio: the front one
      if (frame.sensor_id != sensor_) continue;
      if (!doa_) {
        const auto array = audio::MicArray::kinect_v1();
        audio::DoaOptions options;
        const int hop = options.srp.hop_length;
        doa_ =
            std::make_unique<audio::StreamingDoa>(array, options, std::max(1, int(0.25 * 16000 / hop)), 0.1);
      }
      const cv::Mat samples = frame.audio.isContinuous() ? frame.audio : frame.audio.clone();
      const auto estimates = doa_->push(samples.ptr<float>(), std::size_t(samples.rows));
      // No estimate completed in this set: V17 keeps the time of the last one, so its age (and
      // the stale limit) says how old the direction is, rather than refreshing it every set.
      if (estimates.empty()) continue;
      last_ = estimates.back();
      // V17: the direction with its loudness; F16 compares the loudness with the sound_level
      // threshold when the runner evaluates it (PublishedPrimitiveArguments::sound_threshold_db).
      if (last_.success) {
        world::SoundDirection sound;
        sound.horizontal_rad = last_.azimuth_deg * M_PI / 180.0;
        sound.level_db = last_.rms_dbfs;
        sound.confidence = last_.confidence;  // the kernel's (DREAM's identifyVoice needed > 0.5)
        context.world.set_sound(set.timestamp_s, sound);
        context.sources.set("sound", {sensor_});
      } else {
        context.world.invalidate("sound", set.timestamp_s);
        context.sources.set("sound", {sensor_}, "no direction (silence)");
      }
    }
  }

 private:
  std::string sensor_;
  std::unique_ptr<audio::StreamingDoa> doa_;
  audio::DoaEstimate last_;  // the newest estimate (one per ~0.25 s of audio)
};

}  // namespace

ModuleEntry sound_module_entry() {
  return module_entry_without_options(
      "sound",
      "the front Kinect's 4 microphones through streaming SRP-PHAT (audio kernels): F16 getSoundDirection, "
      "gated by the sound_level threshold",
      [] { return std::make_unique<SoundModule>(); });
}

}  // namespace rigsense::rig
