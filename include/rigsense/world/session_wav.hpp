#pragma once
// Multichannel WAV (RIFF, PCM 16/24/32-bit integer or 32-bit float) for session audio streams; the
// container itself (chunks, header, sample codes) is rigsense/core/wav_format.hpp, shared with audio.
// The writer keeps the header's sizes current after every append, so a recording cut off at any
// moment is a valid WAV up to its last complete block; the reader accepts a header whose sizes
// exceed the file (it uses the complete sample frames present and says so).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace rigsense::world {

struct WavInfo {
  int sample_rate_hz = 0;
  int channels = 0;
  int bits_per_sample = 0;
  bool is_float = false;
  std::int64_t frames = 0;                ///< complete sample frames present in the file
  std::int64_t data_offset = 0;           ///< byte offset of the first sample
  std::optional<std::string> truncation;  ///< set when the header promises more than the file holds
};

/// Parses the header; throws FileError naming the file for anything that is not a PCM/float WAV.
WavInfo read_wav_info(const std::filesystem::path& path);
/// All samples as (frames, channels) CV_32F in [-1, 1].
cv::Mat read_wav(const std::filesystem::path& path, WavInfo* info = nullptr);

/// Blocks of a WAV file read when asked for, so a replay of a long session holds one block in
/// memory, not the whole recording (a 40-minute session once peaked at 1.5 GB).
class WavBlockReader {
 public:
  /// Throws FileError naming the file for anything read_wav_info refuses.
  explicit WavBlockReader(const std::filesystem::path& path);
  const WavInfo& info() const { return info_; }
  /// Frames [first, first + count) as (count, channels) CV_32F in [-1, 1], cut at the end of the
  /// file; throws FileError naming the file when they cannot be read.
  cv::Mat read(std::int64_t first, std::int64_t count);

 private:
  std::filesystem::path path_;
  WavInfo info_;
  std::ifstream in_;
};

/// Appends 16-bit PCM blocks to a WAV file, rewriting the header sizes after each block.
class WavWriter {
 public:
  WavWriter(const std::filesystem::path& path, int sample_rate_hz, int channels);
  ~WavWriter();
  WavWriter(const WavWriter&) = delete;
  WavWriter& operator=(const WavWriter&) = delete;

  /// `samples`: (frames, channels) CV_32F in [-1, 1] (clipped) or CV_16S. Throws FileError when
  /// the block cannot be written whole; the file is then cut back to the blocks before it.
  void append(const cv::Mat& samples);
  std::int64_t frames_written() const { return frames_; }
  int channels() const { return channels_; }
  int sample_rate_hz() const { return sample_rate_hz_; }

 private:
  void write_header();
  std::int64_t wav_header_bytes() const;
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  int sample_rate_hz_ = 0;
  int channels_ = 0;
  std::int64_t frames_ = 0;
};

}  // namespace rigsense::world
