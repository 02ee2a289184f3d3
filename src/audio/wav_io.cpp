// WAV reading and writing (RIFF/WAVE, little-endian). Only what recordings of microphone arrays
// use: PCM int16 / int24 / int32, IEEE float32, plain or WAVE_FORMAT_EXTENSIBLE.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

#include "rigsense/audio/audio_clip.hpp"

namespace rigsense::audio {
namespace {

constexpr uint16_t kFormatPcm = 1, kFormatFloat = 3, kFormatExtensible = 0xFFFE;

uint16_t u16(const unsigned char* p) { return uint16_t(p[0] | (p[1] << 8)); }
uint32_t u32(const unsigned char* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw FileError("read_wav: " + path + ": " + why);
}

void put16(std::string& out, uint16_t v) {
  out.push_back(char(v & 0xFF));
  out.push_back(char(v >> 8));
}
void put32(std::string& out, uint32_t v) {
  for (int shift = 0; shift < 32; shift += 8) out.push_back(char((v >> shift) & 0xFF));
}

}  // namespace

AudioClip read_wav(const std::string& path, bool allow_truncated) {
  std::ifstream file(path, std::ios::binary);
  if (!file) fail(path, "cannot open");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(file)),
                                         std::istreambuf_iterator<char>());
  if (bytes.size() < 12 || std::memcmp(bytes.data(), "RIFF", 4) != 0 ||
      std::memcmp(bytes.data() + 8, "WAVE", 4) != 0)
    fail(path, "not a RIFF/WAVE file");

  uint16_t format = 0, channels = 0, bits = 0, block_align = 0;
  uint32_t rate = 0;
  bool have_format = false;
  size_t pos = 12;
  while (pos + 8 <= bytes.size()) {
    const unsigned char* chunk = bytes.data() + pos;
    const uint32_t size = u32(chunk + 4);
    const size_t body = pos + 8, available = bytes.size() - body;
    if (std::memcmp(chunk, "fmt ", 4) == 0) {
      if (size < 16 || available < 16) fail(path, "fmt chunk truncated");
      format = u16(chunk + 8);
      channels = u16(chunk + 10);
      rate = u32(chunk + 12);
      block_align = u16(chunk + 20);
      bits = u16(chunk + 22);
      if (format == kFormatExtensible) {
        if (size < 40 || available < 40) fail(path, "WAVE_FORMAT_EXTENSIBLE fmt chunk truncated");
        format = u16(chunk + 8 + 24);  // the first two bytes of the sub-format GUID
      }
      have_format = true;
    } else if (std::memcmp(chunk, "data", 4) == 0) {
      if (!have_format) fail(path, "data chunk before the fmt chunk");
      if (channels == 0) fail(path, "0 channels");
      if (rate == 0) fail(path, "sample rate 0");
      const bool supported = (format == kFormatPcm && (bits == 16 || bits == 24 || bits == 32)) ||
                             (format == kFormatFloat && bits == 32);
      if (!supported)
        fail(path, "unsupported encoding (format " + std::to_string(format) + ", " + std::to_string(bits) +
                       " bits); supported: PCM int16/int24/int32, float32");
      const size_t bytes_per_sample = bits / 8;
      if (block_align != channels * bytes_per_sample)
        fail(path, "block_align does not match channels x bits");
      AudioClip clip;
      size_t data_size = size;
      const size_t whole_frames_in_file = available - available % block_align;  // bytes
      // Streaming writers leave 0 or 0xFFFFFFFF as the size: read to the end of the file then.
      if (size == 0 || size == 0xFFFFFFFFu) {
        data_size = whole_frames_in_file;
      } else if (size > available) {
        const std::string what = "the data chunk declares " + std::to_string(size) + " bytes (" +
                                 std::to_string(size / block_align) + " frames), the file holds " +
                                 std::to_string(available);
        if (!allow_truncated)
          fail(path, "truncated: " + what + " (read_wav(..., allow_truncated=true) reads up to the cut)");
        data_size = whole_frames_in_file;
        clip.truncation = "truncated: " + what + "; read the " + std::to_string(data_size / block_align) +
                          " whole frames before the cut";
      }
      if (data_size % block_align != 0) fail(path, "data chunk is not a whole number of frames");
      clip.channels = channels;
      clip.sample_rate_hz = rate;
      const size_t count = data_size / bytes_per_sample;
      clip.samples.resize(count);
      const unsigned char* src = bytes.data() + body;
      for (size_t i = 0; i < count; ++i, src += bytes_per_sample) {
        if (format == kFormatFloat) {
          float value;
          std::memcpy(&value, src, 4);
          clip.samples[i] = value;
        } else if (bits == 16) {
          clip.samples[i] = float(int16_t(u16(src))) / 32768.0f;
        } else if (bits == 24) {
          const int32_t value =
              int32_t(uint32_t(src[0]) << 8 | uint32_t(src[1]) << 16 | uint32_t(src[2]) << 24) >> 8;
          clip.samples[i] = float(value) / 8388608.0f;
        } else {
          clip.samples[i] = float(double(int32_t(u32(src))) / 2147483648.0);
        }
      }
      return clip;
    }
    pos = body + size + (size & 1);  // chunks are padded to an even size
  }
  fail(path, have_format ? "no data chunk (truncated?)" : "no fmt chunk (truncated?)");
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
  const uint16_t tag = format == WavSampleFormat::float32 ? kFormatFloat : kFormatPcm;
  const uint16_t block_align = uint16_t(clip.channels * bits / 8);
  const uint64_t data_size = uint64_t(clip.samples.size()) * (bits / 8);
  require(data_size < 0xFFFFFFF0ull, "clip", "too long for a WAV file");

  std::string out;
  out.reserve(44 + data_size);
  out += "RIFF";
  put32(out, uint32_t(36 + data_size));
  out += "WAVEfmt ";
  put32(out, 16);
  put16(out, tag);
  put16(out, uint16_t(clip.channels));
  put32(out, uint32_t(clip.sample_rate_hz));
  put32(out, uint32_t(clip.sample_rate_hz) * block_align);
  put16(out, block_align);
  put16(out, bits);
  out += "data";
  put32(out, uint32_t(data_size));
  for (float sample : clip.samples) {
    if (format == WavSampleFormat::float32) {
      uint32_t raw;
      std::memcpy(&raw, &sample, 4);
      put32(out, raw);
      continue;
    }
    const double clipped = std::isnan(sample) ? 0.0 : std::clamp(double(sample), -1.0, 1.0);
    if (format == WavSampleFormat::int16) {
      put16(out, uint16_t(int16_t(std::lround(std::clamp(clipped * 32768.0, -32768.0, 32767.0)))));
    } else {
      put32(out,
            uint32_t(int32_t(std::llround(std::clamp(clipped * 2147483648.0, -2147483648.0, 2147483647.0)))));
    }
  }
  std::ofstream file(path, std::ios::binary);
  if (!file) throw FileError("write_wav: " + path + ": cannot open for writing");
  file.write(out.data(), std::streamsize(out.size()));
  if (!file) throw FileError("write_wav: " + path + ": write failed");
}

}  // namespace rigsense::audio
