// WAV reading and writing (RIFF/WAVE, little-endian). Only what recordings of microphone arrays
// use: PCM int16 / int24 / int32, IEEE float32, plain or WAVE_FORMAT_EXTENSIBLE.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "rigsense/audio/audio_clip.hpp"
#include "rigsense/core/wav_format.hpp"

namespace rigsense::audio {

AudioClip read_wav(const std::string& path, bool allow_truncated) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  if (!file) throw FileError("read_wav: " + path + ": cannot open");
  const std::int64_t file_size = std::int64_t(file.tellg());
  file.seekg(0);
  const std::string prefix = "read_wav: " + path + ": ";
  const wav::WavLayout layout = wav::read_wav_layout(file, file_size, prefix);
  AudioClip clip;
  std::int64_t data_size = layout.declared_data_bytes;
  const std::int64_t whole_frames_in_file = layout.whole_frames_in_file_bytes();
  if (layout.open_ended()) {  // a streaming writer's header: read to the end of the file
    data_size = whole_frames_in_file;
  } else if (data_size > layout.available_data_bytes) {
    const std::string what = "the data chunk declares " + std::to_string(data_size) + " bytes (" +
                             std::to_string(data_size / layout.block_align) + " frames), the file holds " +
                             std::to_string(layout.available_data_bytes);
    if (!allow_truncated)
      throw FileError(prefix + "truncated: " + what +
                      " (read_wav(..., allow_truncated=true) reads up to the cut)");
    data_size = whole_frames_in_file;
    clip.truncation = "truncated: " + what + "; read the " + std::to_string(data_size / layout.block_align) +
                      " whole frames before the cut";
  }
  if (data_size % layout.block_align != 0)
    throw FileError(prefix + "data chunk is not a whole number of frames");
  std::string bytes(static_cast<size_t>(data_size), '\0');
  if (!file.read(bytes.data(), std::streamsize(bytes.size())))
    throw FileError(prefix + "cannot read the samples");
  clip.channels = layout.channels;
  clip.sample_rate_hz = layout.sample_rate_hz;
  const size_t bytes_per_sample = layout.bits_per_sample / 8, count = bytes.size() / bytes_per_sample;
  clip.samples.resize(count);
  const auto* src = reinterpret_cast<const unsigned char*>(bytes.data());
  for (size_t i = 0; i < count; ++i, src += bytes_per_sample)
    clip.samples[i] = wav::decode_sample(src, layout.format == wav::kFormatFloat, layout.bits_per_sample);
  return clip;
}

void write_wav(const std::string& path, const AudioClip& clip, WavSampleFormat format) {
  require(clip.channels >= 1 && clip.channels <= 65535, "clip", "channels must be in [1, 65535], got ",
          clip.channels);
  require(clip.sample_rate_hz > 0 && clip.sample_rate_hz < 4.3e9 &&
              clip.sample_rate_hz == std::floor(clip.sample_rate_hz),
          "clip", "sample_rate_hz must be a positive whole number, got ", clip.sample_rate_hz);
  require(clip.samples.size() % size_t(clip.channels) == 0, "clip", "samples (", clip.samples.size(),
          ") is not a multiple of channels (", clip.channels, ")");
  const uint16_t bits = format == WavSampleFormat::int16 ? 16 : 32;
  const uint16_t tag = format == WavSampleFormat::float32 ? wav::kFormatFloat : wav::kFormatPcm;
  const uint64_t data_size = uint64_t(clip.samples.size()) * (bits / 8);
  require(data_size < 0xFFFFFFF0ull, "clip", "too long for a WAV file");

  std::string out;
  out.reserve(44 + data_size);
  wav::append_wav_header(out, tag, uint16_t(clip.channels), uint32_t(clip.sample_rate_hz), bits,
                         uint32_t(data_size));
  for (float sample : clip.samples) {
    if (format == WavSampleFormat::float32) {
      uint32_t raw;
      std::memcpy(&raw, &sample, 4);
      wav::put32(out, raw);
      continue;
    }
    const double clipped = std::isnan(sample) ? 0.0 : std::clamp(double(sample), -1.0, 1.0);
    if (format == WavSampleFormat::int16) {
      wav::put16(out, uint16_t(int16_t(std::lround(std::clamp(clipped * 32768.0, -32768.0, 32767.0)))));
    } else {
      wav::put32(
          out,
          uint32_t(int32_t(std::llround(std::clamp(clipped * 2147483648.0, -2147483648.0, 2147483647.0)))));
    }
  }
  std::ofstream file(path, std::ios::binary);
  if (!file) throw FileError("write_wav: " + path + ": cannot open for writing");
  file.write(out.data(), std::streamsize(out.size()));
  if (!file) throw FileError("write_wav: " + path + ": write failed");
}

}  // namespace rigsense::audio
