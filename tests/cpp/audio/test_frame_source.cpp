// The streaming frame source (live buffers of any length, libfreenect's int32) and a user-given,
// non-linear array searched over the full circle.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "rigsense/audio/doa.hpp"
#include "rigsense/audio/frame_source.hpp"
#include "rigsense/audio/room_simulator.hpp"
#include "test_support_audio.hpp"

namespace rigsense::audio {
namespace {

TEST(FrameSource, OverlappingFramesFromOddChunksAndInt32Scaling) {
  FrameSource source(2, 8, 4);
  std::vector<int32_t> pcm;
  for (int i = 0; i < 30; ++i) pcm.insert(pcm.end(), {int32_t(i) << 24, -(int32_t(i) << 24)});
  source.push_int32(pcm.data(), 5);  // not a whole frame yet
  EXPECT_FALSE(source.ready());
  source.push_int32(pcm.data() + 10, 25);
  int frames = 0;
  while (source.ready()) {
    const float* frame = source.peek();
    const long long start = source.frame_start_sample();
    EXPECT_EQ(start, 4LL * frames);
    for (int i = 0; i < 8; ++i) {
      EXPECT_FLOAT_EQ(frame[2 * i], float(start + i) / 128.0f);  // (i << 24) / 2^31
      EXPECT_FLOAT_EQ(frame[2 * i + 1], -float(start + i) / 128.0f);
    }
    source.pop();
    ++frames;
  }
  EXPECT_EQ(frames, (30 - 8) / 4 + 1);
  EXPECT_FALSE(source.pop());
  EXPECT_THROW(FrameSource(2, 8, 9), InvalidArgument);
}

TEST(UserArray, TriangleResolvesTheFullCircle) {
  // Three microphones in the x-z plane (not linear): front and back are distinguishable.
  MicArray triangle;
  triangle.name = "triangle";
  triangle.positions_m = {{0.0, 0.0, 0.06}, {-0.052, 0.0, -0.03}, {0.052, 0.0, -0.03}};
  DoaOptions options;
  options.srp.azimuth_min_deg = -180;
  options.srp.azimuth_max_deg = 179;
  for (double azimuth : {-150.0, -30.0, 45.0, 120.0}) {
    RoomOptions room;
    room.rt60_s = 0.0;
    room.snr_db = 30;
    const AudioClip clip =
        simulate_room(testing::syllable_bursts(0.5, 16000, 8), triangle, azimuth, 0.7, room);
    const DoaEstimate e = estimate_doa(clip.samples.data(), clip.frames(), 3, 16000, triangle, options);
    ASSERT_TRUE(e.success);
    EXPECT_NEAR(e.azimuth_deg, azimuth, 1.5);
  }
}

}  // namespace
}  // namespace rigsense::audio
