#pragma once
// The RIFF/WAVE container, shared by the two WAV readers and writers: audio::read_wav / write_wav
// (whole clips) and the session's world::read_wav / WavWriter (streamed recordings). What is
// common: the chunk walk up to the data chunk (fmt, WAVE_FORMAT_EXTENSIBLE, odd-size padding),
// the canonical 44-byte header, and the sample codes (PCM int16 / int24 / int32, IEEE float32).
// What a reader does with a data chunk that the file does not hold in full is its own policy.
#include <cstdint>
#include <cstring>
#include <istream>
#include <string>

#include "rigsense/core/errors.hpp"

namespace rigsense::wav {

constexpr std::uint16_t kFormatPcm = 1, kFormatFloat = 3, kFormatExtensible = 0xFFFE;

inline std::uint16_t le16(const unsigned char* p) { return std::uint16_t(p[0] | (p[1] << 8)); }
inline std::uint32_t le32(const unsigned char* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
         (std::uint32_t(p[3]) << 24);
}
template <typename Bytes>
void put16(Bytes& out, std::uint16_t v) {
  out.push_back(typename Bytes::value_type(v & 0xFF));
  out.push_back(typename Bytes::value_type(v >> 8));
}
template <typename Bytes>
void put32(Bytes& out, std::uint32_t v) {
  for (int shift = 0; shift < 32; shift += 8) out.push_back(typename Bytes::value_type((v >> shift) & 0xFF));
}

/// What the header says, and where the samples are.
struct WavLayout {
  std::uint16_t format = 0;  ///< kFormatPcm or kFormatFloat (an extensible file's sub-format)
  std::uint16_t channels = 0;
  std::uint32_t sample_rate_hz = 0;
  std::uint16_t bits_per_sample = 0;
  std::uint16_t block_align = 0;          ///< bytes per frame
  std::int64_t data_offset = 0;           ///< bytes from the start of the file to the first sample
  std::uint32_t declared_data_bytes = 0;  ///< the data chunk's size field
  std::int64_t available_data_bytes = 0;  ///< from data_offset to the end of the file
  /// A streaming writer that never came back to the header leaves 0 or 0xFFFFFFFF as the size.
  bool open_ended() const { return declared_data_bytes == 0 || declared_data_bytes == 0xFFFFFFFFu; }
  /// The bytes of the whole frames the file holds after data_offset.
  std::int64_t whole_frames_in_file_bytes() const {
    return block_align ? available_data_bytes - available_data_bytes % block_align : 0;
  }
};

/// Walks the chunks of `in` (at its start; `file_size` bytes long) to the data chunk and checks
/// the encoding: PCM int16 / int24 / int32 or float32, channels and rate non-zero, block_align
/// matching. Leaves `in` at the first sample. Throws FileError(`error_prefix` + what is wrong).
inline WavLayout read_wav_layout(std::istream& in, std::int64_t file_size, const std::string& error_prefix) {
  auto fail = [&](const std::string& what) -> void { throw FileError(error_prefix + what); };
  unsigned char riff[12];
  if (!in.read(reinterpret_cast<char*>(riff), 12) || std::memcmp(riff, "RIFF", 4) != 0 ||
      std::memcmp(riff + 8, "WAVE", 4) != 0) {
    fail("not a RIFF/WAVE file");
  }
  WavLayout layout;
  bool have_format = false;
  while (true) {
    unsigned char header[8];
    if (!in.read(reinterpret_cast<char*>(header), 8))
      fail(have_format ? "no data chunk (cut off before the samples?)" : "no fmt chunk (cut off?)");
    const std::uint32_t size = le32(header + 4);
    if (std::memcmp(header, "fmt ", 4) == 0) {
      if (size < 16 || size > 4096) fail("malformed fmt chunk (" + std::to_string(size) + " bytes)");
      std::string fmt(size, '\0');
      if (!in.read(fmt.data(), size)) fail("fmt chunk cut off");
      const auto* f = reinterpret_cast<const unsigned char*>(fmt.data());
      layout.format = le16(f);
      layout.channels = le16(f + 2);
      layout.sample_rate_hz = le32(f + 4);
      layout.block_align = le16(f + 12);
      layout.bits_per_sample = le16(f + 14);
      if (layout.format == kFormatExtensible) {
        if (size < 40) fail("WAVE_FORMAT_EXTENSIBLE fmt chunk cut off");
        layout.format = le16(f + 24);  // the first two bytes of the sub-format GUID
      }
      have_format = true;
      if (size % 2) in.seekg(1, std::ios::cur);
    } else if (std::memcmp(header, "data", 4) == 0) {
      if (!have_format) fail("data chunk before the fmt chunk");
      layout.declared_data_bytes = size;
      layout.data_offset = std::int64_t(in.tellg());
      layout.available_data_bytes = file_size - layout.data_offset;
      break;
    } else {
      in.seekg(std::streamoff(size) + (size % 2), std::ios::cur);
    }
  }
  const int bits = layout.bits_per_sample;
  const bool supported = (layout.format == kFormatPcm && (bits == 16 || bits == 24 || bits == 32)) ||
                         (layout.format == kFormatFloat && bits == 32);
  if (!supported) {
    fail("unsupported encoding (format " + std::to_string(layout.format) + ", " + std::to_string(bits) +
         " bits); supported: PCM int16/int24/int32, float32");
  }
  if (layout.channels == 0) fail("0 channels");
  if (layout.sample_rate_hz == 0) fail("sample rate 0");
  if (layout.block_align != layout.channels * (bits / 8)) fail("block_align does not match channels x bits");
  return layout;
}

/// One sample in [-1, 1] from its bytes: IEEE float32, or PCM of `bits_per_sample` (16, 24, 32).
inline float decode_sample(const unsigned char* p, bool is_float, int bits_per_sample) {
  if (is_float) {
    float value;
    const std::uint32_t bits = le32(p);
    std::memcpy(&value, &bits, 4);
    return value;
  }
  switch (bits_per_sample) {
    case 16:
      return float(std::int16_t(le16(p))) / 32768.0f;
    case 24:
      return float(std::int32_t(std::uint32_t(p[0]) << 8 | std::uint32_t(p[1]) << 16 |
                                std::uint32_t(p[2]) << 24) >>
                   8) /
             8388608.0f;
    default:
      return float(double(std::int32_t(le32(p))) / 2147483648.0);
  }
}

/// The canonical 44-byte header (RIFF, a 16-byte fmt chunk, the data chunk's header).
template <typename Bytes>
void append_wav_header(Bytes& out, std::uint16_t format, std::uint16_t channels, std::uint32_t sample_rate_hz,
                       std::uint16_t bits_per_sample, std::uint32_t data_bytes) {
  const std::uint16_t block_align = std::uint16_t(channels * (bits_per_sample / 8));
  for (char c : std::string("RIFF")) out.push_back(typename Bytes::value_type(c));
  put32(out, 36 + data_bytes);
  for (char c : std::string("WAVEfmt ")) out.push_back(typename Bytes::value_type(c));
  put32(out, 16);
  put16(out, format);
  put16(out, channels);
  put32(out, sample_rate_hz);
  put32(out, sample_rate_hz * block_align);
  put16(out, block_align);
  put16(out, bits_per_sample);
  for (char c : std::string("data")) out.push_back(typename Bytes::value_type(c));
  put32(out, data_bytes);
}

}  // namespace rigsense::wav
