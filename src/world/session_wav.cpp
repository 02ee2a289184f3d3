#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/core/wav_format.hpp"
#include "rigsense/world/session_wav.hpp"

namespace rigsense::world {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw FileError(path.string() + ": " + what);
}

}  // namespace

WavInfo read_wav_info(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail(path, "cannot open the WAV file");
  const std::int64_t file_size = std::int64_t(in.tellg());
  in.seekg(0);
  const wav::WavLayout layout = wav::read_wav_layout(in, file_size, path.string() + ": ");
  WavInfo info;
  info.channels = layout.channels;
  info.sample_rate_hz = int(layout.sample_rate_hz);
  info.bits_per_sample = layout.bits_per_sample;
  info.is_float = layout.format == wav::kFormatFloat;
  info.data_offset = layout.data_offset;
  // A recording cut off (or a header never rewritten) still replays up to its last whole frame.
  std::int64_t bytes = layout.declared_data_bytes;
  if (layout.open_ended()) {
    bytes = layout.whole_frames_in_file_bytes();
  } else if (bytes > layout.available_data_bytes) {
    info.truncation = "header declares " + std::to_string(bytes) + " data bytes, the file holds " +
                      std::to_string(layout.available_data_bytes) +
                      " (cut off); reading the complete frames present";
    bytes = layout.whole_frames_in_file_bytes();
  }
  info.frames = bytes / layout.block_align;
  return info;
}

cv::Mat read_wav(const std::filesystem::path& path, WavInfo* info_out) {
  WavBlockReader reader(path);
  if (info_out) *info_out = reader.info();
  return reader.read(0, reader.info().frames);
}

WavBlockReader::WavBlockReader(const std::filesystem::path& path)
    : path_(path), info_(read_wav_info(path)), in_(path, std::ios::binary) {
  if (!in_) fail(path, "cannot open the WAV file");
}

cv::Mat WavBlockReader::read(std::int64_t first, std::int64_t count) {
  first = std::clamp<std::int64_t>(first, 0, info_.frames);
  count = std::clamp<std::int64_t>(count, 0, info_.frames - first);
  cv::Mat samples(int(count), info_.channels, CV_32F);
  if (count == 0) return samples;
  const int bytes = info_.bits_per_sample / 8;
  const std::size_t values = std::size_t(count) * std::size_t(info_.channels);
  std::vector<unsigned char> raw(values * std::size_t(bytes));
  in_.clear();
  in_.seekg(std::streamoff(info_.data_offset + first * info_.channels * bytes));
  if (!in_.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size())))
    fail(path_, "cannot read the samples");
  float* out = samples.ptr<float>();
  for (std::size_t i = 0; i < values; ++i)
    out[i] = wav::decode_sample(&raw[i * std::size_t(bytes)], info_.is_float, info_.bits_per_sample);
  return samples;
}

WavWriter::WavWriter(const std::filesystem::path& path, int sample_rate_hz, int channels)
    : path_(path), sample_rate_hz_(sample_rate_hz), channels_(channels) {
  require(sample_rate_hz > 0, "sample_rate_hz", "must be positive, got ", sample_rate_hz);
  require(channels > 0 && channels <= 64, "channels", "must be in 1..64, got ", channels);
  file_ = std::fopen(path.string().c_str(), "wb+");
  if (!file_) fail(path, "cannot create the WAV file");
  write_header();
}

WavWriter::~WavWriter() {
  if (file_) std::fclose(file_);
}

void WavWriter::write_header() {
  std::vector<unsigned char> h;
  wav::append_wav_header(h, wav::kFormatPcm, std::uint16_t(channels_), std::uint32_t(sample_rate_hz_), 16,
                         std::uint32_t(frames_ * channels_ * 2));
  std::fseek(file_, 0, SEEK_SET);
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size()) fail(path_, "write failed");
  std::fseek(file_, 0, SEEK_END);
}

void WavWriter::append(const cv::Mat& samples) {
  require(samples.empty() || samples.cols == channels_, "samples", "must have ", channels_,
          " columns (channels), got ", samples.cols);
  require(samples.empty() || samples.type() == CV_32F || samples.type() == CV_16S, "samples",
          "must be CV_32F in [-1, 1] or CV_16S");
  if (samples.empty()) return;
  std::vector<unsigned char> raw;
  raw.reserve(std::size_t(samples.rows) * channels_ * 2);
  for (int r = 0; r < samples.rows; ++r) {
    for (int c = 0; c < channels_; ++c) {
      std::int16_t value;
      if (samples.type() == CV_16S) {
        value = samples.at<std::int16_t>(r, c);
      } else {
        const float x = std::max(-1.0f, std::min(1.0f, samples.at<float>(r, c)));
        value = std::int16_t(std::lround(x * 32767.0f));
      }
      wav::put16(raw, std::uint16_t(value));
    }
  }
  // Whole blocks or nothing: a write that fails (a full disk) is cut back to the last whole
  // block, so the file stays a valid WAV of everything before it.
  const long end = long(wav_header_bytes() + frames_ * channels_ * 2);
  const bool written = std::fwrite(raw.data(), 1, raw.size(), file_) == raw.size() && std::fflush(file_) == 0;
  if (!written) {
    const std::string reason = std::strerror(errno);
    std::clearerr(file_);
    if (::ftruncate(::fileno(file_), end) == 0) std::fseek(file_, end, SEEK_SET);
    fail(path_, "cannot write the audio (" + reason + ")");
  }
  frames_ += samples.rows;
  write_header();
  std::fflush(file_);
}

std::int64_t WavWriter::wav_header_bytes() const {
  std::vector<unsigned char> h;
  wav::append_wav_header(h, wav::kFormatPcm, std::uint16_t(channels_), std::uint32_t(sample_rate_hz_), 16, 0);
  return std::int64_t(h.size());
}

}  // namespace rigsense::world
