#include <cstring>
#include <fstream>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/rig/session_wav.hpp"

namespace rigsense::rig {
namespace {

std::uint32_t le32(const unsigned char* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (std::uint32_t(p[3]) << 24);
}
std::uint16_t le16(const unsigned char* p) { return std::uint16_t(p[0] | (p[1] << 8)); }

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw FileError(path.string() + ": " + what);
}

void put32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back((v >> (8 * i)) & 0xff);
}
void put16(std::vector<unsigned char>& out, std::uint16_t v) {
  out.push_back(v & 0xff);
  out.push_back(v >> 8);
}

}  // namespace

WavInfo read_wav_info(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the WAV file");
  in.seekg(0, std::ios::end);
  const std::int64_t file_size = in.tellg();
  in.seekg(0);
  unsigned char riff[12];
  if (!in.read(reinterpret_cast<char*>(riff), 12) || std::memcmp(riff, "RIFF", 4) != 0 ||
      std::memcmp(riff + 8, "WAVE", 4) != 0) {
    fail(path, "not a RIFF/WAVE file");
  }
  WavInfo info;
  bool have_format = false;
  int format_tag = 0;
  while (true) {
    unsigned char header[8];
    if (!in.read(reinterpret_cast<char*>(header), 8))
      fail(path, "no 'data' chunk (file cut off before the samples?)");
    const std::uint32_t size = le32(header + 4);
    if (std::memcmp(header, "fmt ", 4) == 0) {
      std::vector<unsigned char> fmt(size);
      if (size < 16 || !in.read(reinterpret_cast<char*>(fmt.data()), size))
        fail(path, "malformed 'fmt ' chunk");
      format_tag = le16(&fmt[0]);
      info.channels = le16(&fmt[2]);
      info.sample_rate_hz = int(le32(&fmt[4]));
      info.bits_per_sample = le16(&fmt[14]);
      if (format_tag == 0xFFFE && size >= 26) format_tag = le16(&fmt[24]);  // WAVE_FORMAT_EXTENSIBLE
      have_format = true;
      if (size % 2) in.seekg(1, std::ios::cur);
    } else if (std::memcmp(header, "data", 4) == 0) {
      if (!have_format) fail(path, "'data' chunk before the 'fmt ' chunk");
      info.data_offset = in.tellg();
      const int bytes_per_frame = info.channels * info.bits_per_sample / 8;
      const std::int64_t available = file_size - info.data_offset;
      std::int64_t bytes = size;
      if (bytes > available) {
        info.truncation = "header declares " + std::to_string(size) + " data bytes, the file holds " +
                          std::to_string(available) + " (cut off); reading the complete frames present";
        bytes = available;
      }
      info.frames = bytes_per_frame > 0 ? bytes / bytes_per_frame : 0;
      break;
    } else {
      in.seekg(size + (size % 2), std::ios::cur);
    }
  }
  info.is_float = format_tag == 3;
  if (!(format_tag == 1 || format_tag == 3))
    fail(path, "unsupported WAV format tag " + std::to_string(format_tag));
  if (info.channels < 1) fail(path, "no channels");
  if (info.sample_rate_hz <= 0) fail(path, "sample rate must be positive");
  const bool supported = (!info.is_float && (info.bits_per_sample == 16 || info.bits_per_sample == 32)) ||
                         (info.is_float && info.bits_per_sample == 32);
  if (!supported) fail(path, "unsupported sample size " + std::to_string(info.bits_per_sample) + " bits");
  return info;
}

cv::Mat read_wav(const std::filesystem::path& path, WavInfo* info_out) {
  const WavInfo info = read_wav_info(path);
  if (info_out) *info_out = info;
  cv::Mat samples(int(info.frames), info.channels, CV_32F);
  std::ifstream in(path, std::ios::binary);
  in.seekg(info.data_offset);
  const std::size_t count = std::size_t(info.frames) * info.channels;
  const int bytes = info.bits_per_sample / 8;
  std::vector<unsigned char> raw(count * bytes);
  if (!in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size())))
    fail(path, "cannot read the samples");
  float* out = samples.ptr<float>();
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned char* p = &raw[i * bytes];
    if (info.is_float) {
      std::uint32_t bits = le32(p);
      std::memcpy(&out[i], &bits, 4);
    } else if (bytes == 2) {
      out[i] = float(std::int16_t(le16(p))) / 32768.0f;
    } else {
      out[i] = float(double(std::int32_t(le32(p))) / 2147483648.0);
    }
  }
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
  const std::uint32_t data_bytes = std::uint32_t(frames_ * channels_ * 2);
  std::vector<unsigned char> h;
  h.insert(h.end(), {'R', 'I', 'F', 'F'});
  put32(h, 36 + data_bytes);
  h.insert(h.end(), {'W', 'A', 'V', 'E', 'f', 'm', 't', ' '});
  put32(h, 16);
  put16(h, 1);
  put16(h, std::uint16_t(channels_));
  put32(h, std::uint32_t(sample_rate_hz_));
  put32(h, std::uint32_t(sample_rate_hz_ * channels_ * 2));
  put16(h, std::uint16_t(channels_ * 2));
  put16(h, 16);
  h.insert(h.end(), {'d', 'a', 't', 'a'});
  put32(h, data_bytes);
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
      put16(raw, std::uint16_t(value));
    }
  }
  if (std::fwrite(raw.data(), 1, raw.size(), file_) != raw.size()) fail(path_, "write failed");
  frames_ += samples.rows;
  write_header();
  std::fflush(file_);
}

}  // namespace rigsense::rig
