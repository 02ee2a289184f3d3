// WAV round trips in the three formats, and the failures: missing, not RIFF, truncated.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "rigsense/audio/audio_clip.hpp"

namespace rigsense::audio {
namespace {

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("rigsense_audio_test_" + std::to_string(::getpid()) + "_" + name);
}

AudioClip ramp_clip(int channels, size_t frames) {
  AudioClip clip;
  clip.channels = channels;
  clip.sample_rate_hz = 16000;
  for (size_t i = 0; i < frames; ++i)
    for (int c = 0; c < channels; ++c)
      clip.samples.push_back(float(0.9 * std::sin(0.01 * double(i) * (c + 1))));
  return clip;
}

class WavRoundTrip : public ::testing::TestWithParam<std::pair<WavSampleFormat, double>> {};

TEST_P(WavRoundTrip, KeepsSamplesRateAndChannels) {
  const auto [format, tolerance] = GetParam();
  const AudioClip clip = ramp_clip(4, 1000);
  const auto path = temp_file("roundtrip.wav");
  write_wav(path.string(), clip, format);
  const AudioClip back = read_wav(path.string());
  std::filesystem::remove(path);
  ASSERT_EQ(back.channels, 4);
  ASSERT_EQ(back.sample_rate_hz, 16000);
  ASSERT_EQ(back.samples.size(), clip.samples.size());
  for (size_t i = 0; i < clip.samples.size(); ++i)
    EXPECT_NEAR(back.samples[i], clip.samples[i], tolerance) << i;
}

INSTANTIATE_TEST_SUITE_P(Formats, WavRoundTrip,
                         ::testing::Values(std::pair{WavSampleFormat::int16, 1.0 / 32768},
                                           std::pair{WavSampleFormat::int32, 1e-7},
                                           std::pair{WavSampleFormat::float32, 0.0}));

TEST(WavFile, IntegerFormatsClipOutOfRangeSamples) {
  AudioClip clip;
  clip.channels = 1;
  clip.sample_rate_hz = 8000;
  clip.samples = {2.0f, -3.0f, 0.5f};
  const auto path = temp_file("clip.wav");
  write_wav(path.string(), clip, WavSampleFormat::int16);
  const AudioClip back = read_wav(path.string());
  std::filesystem::remove(path);
  EXPECT_NEAR(back.samples[0], 32767.0 / 32768.0, 1e-6);
  EXPECT_EQ(back.samples[1], -1.0f);
  EXPECT_NEAR(back.samples[2], 0.5f, 1e-4);
}

TEST(WavFile, MissingNotRiffAndTruncatedFilesThrowFileError) {
  EXPECT_THROW(read_wav("/nonexistent/rigsense.wav"), FileError);
  const auto junk = temp_file("junk.wav");
  std::ofstream(junk) << "this is not a wav file at all, just text";
  EXPECT_THROW(read_wav(junk.string()), FileError);
  std::filesystem::remove(junk);

  const auto path = temp_file("truncated.wav");
  write_wav(path.string(), ramp_clip(4, 4000), WavSampleFormat::int16);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 1000);
  try {
    read_wav(path.string());
    ADD_FAILURE() << "a truncated file was read";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("allow_truncated"), std::string::npos) << e.what();
  }
  // A recording cut off: with allow_truncated, every whole frame before the cut, as written.
  const AudioClip whole = ramp_clip(4, 4000);
  const AudioClip cut = read_wav(path.string(), true);
  const size_t bytes_left = size_t(std::filesystem::file_size(path)) - 44 /* canonical header */;
  EXPECT_EQ(cut.frames(), bytes_left / (4 * 2));
  ASSERT_GT(cut.frames(), 0u);
  EXPECT_EQ(cut.channels, 4);
  EXPECT_EQ(cut.sample_rate_hz, whole.sample_rate_hz);
  for (size_t i = 0; i < cut.samples.size(); ++i)
    ASSERT_NEAR(cut.samples[i], whole.samples[i], 1.0 / 32768) << i;
  EXPECT_NE(cut.truncation.find("4000 frames"), std::string::npos) << cut.truncation;
  EXPECT_THROW(read_wav(path.string() + ".missing", true), FileError);  // still an error
  std::filesystem::resize_file(path, 30);                               // inside the header
  EXPECT_THROW(read_wav(path.string()), FileError);
  EXPECT_THROW(read_wav(path.string(), true), FileError);  // no samples at all: nothing to read
  std::filesystem::remove(path);
}

TEST(WavFile, InconsistentClipIsInvalidArgument) {
  AudioClip clip;
  clip.channels = 3;
  clip.sample_rate_hz = 16000;
  clip.samples = {0.f, 0.f};
  EXPECT_THROW(write_wav(temp_file("bad.wav").string(), clip), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::audio
