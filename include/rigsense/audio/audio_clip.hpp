#pragma once
// Multichannel audio in memory and WAV files (RIFF PCM int16 / int32, IEEE float32, also inside
// WAVE_FORMAT_EXTENSIBLE). Samples are float32 in [-1, 1], interleaved frame-major
// (samples[frame * channels + channel]), which is exactly a C-contiguous numpy (N, C) array.
#include <cstddef>
#include <string>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::audio {

struct AudioClip {
  std::vector<float> samples;  ///< interleaved, frame-major
  int channels = 0;
  double sample_rate_hz = 0;
  /// Set by read_wav(path, true) when the file ends before its data chunk does (a recording cut
  /// off): what the header declared and what was read. Empty for a complete file.
  std::string truncation;

  size_t frames() const { return channels > 0 ? samples.size() / size_t(channels) : 0; }
  double duration_s() const { return sample_rate_hz > 0 ? double(frames()) / sample_rate_hz : 0.0; }
  float at(size_t frame, int channel) const { return samples[frame * size_t(channels) + size_t(channel)]; }
};

enum class WavSampleFormat { int16, int32, float32 };

/// Reads a WAV file. Throws FileError naming the file when it is missing, not RIFF/WAVE, in an
/// unsupported encoding, or truncated (a data chunk longer than the file). With
/// `allow_truncated`, a truncated data chunk gives the whole frames up to the cut instead, and
/// `truncation` says what is missing (nothing recorded before the cut is lost).
AudioClip read_wav(const std::string& path, bool allow_truncated = false);

/// Writes `clip` as a WAV file; samples outside [-1, 1] are clipped for the integer formats.
/// Throws InvalidArgument for an inconsistent clip, FileError when the file cannot be written.
void write_wav(const std::string& path, const AudioClip& clip,
               WavSampleFormat format = WavSampleFormat::int16);

}  // namespace rigsense::audio
