// The runner's time matching (stream_matcher.hpp): nearest frame within the tolerance, waiting
// for a stream until it has shown a later frame, giving up on one that is down or silent, and,
// flat out, waiting for a slow stream for as long as it keeps delivering.
#include <gtest/gtest.h>

#include "rigsense/rig/stream_matcher.hpp"

namespace rigsense::rig {
namespace {

using world::StreamKind;

Frame frame(const std::string& sensor, StreamKind stream, double capture_time_s) {
  Frame f;
  f.sensor_id = sensor;
  f.stream = stream;
  f.capture_time_s = capture_time_s;
  f.host_time_s = capture_time_s;
  return f;
}

StreamMatcher two_streams(MatcherOptions options = {}) {
  StreamMatcher m(options);
  m.add_stream("camera0/colour", true);
  m.add_stream("kinect0/skeleton", false);
  return m;
}

TEST(StreamMatcher, TakesTheNearestFrameWithinTheTolerance) {
  StreamMatcher m = two_streams();
  m.push(frame("kinect0", StreamKind::skeleton, 0.985), 0.0);
  m.push(frame("kinect0", StreamKind::skeleton, 0.998), 0.0);
  m.push(frame("kinect0", StreamKind::skeleton, 1.015), 0.0);
  m.push(frame("camera0", StreamKind::colour, 1.000), 0.0);
  const auto sets = m.pop_ready(0.0);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].lead, "camera0/colour");
  EXPECT_DOUBLE_EQ(sets[0].timestamp_s, 1.0);
  const Frame* skeleton = sets[0].find("kinect0", StreamKind::skeleton);
  ASSERT_NE(skeleton, nullptr);
  EXPECT_DOUBLE_EQ(skeleton->capture_time_s, 0.998);
  EXPECT_EQ(m.unmatched(), 1u);  // 0.985 can serve no later lead frame better
}

// Audio is continuous: with 1/30 s blocks and 5 fps sets, every sample must reach exactly one
// set, in order (taking the nearest block only, as for video, kept 1 block in 6).
TEST(StreamMatcher, EveryAudioBlockReachesASetInOrderJoined) {
  StreamMatcher m;
  m.add_stream("camera0/colour", true);
  m.add_stream("kinect0/audio", false);
  const int block_samples = 533, blocks = 60;  // 2 s of 16 kHz audio, 4 channels
  float next_sample = 0;
  for (int b = 0; b < blocks; ++b) {
    Frame audio = frame("kinect0", StreamKind::audio, b / 30.0);
    audio.audio_rate_hz = 16000;
    audio.audio = cv::Mat(block_samples, 4, CV_32FC1);
    for (int i = 0; i < block_samples; ++i) audio.audio.row(i).setTo(next_sample++);
    m.push(std::move(audio), 0.0);
  }
  for (int k = 0; k < 10; ++k) m.push(frame("camera0", StreamKind::colour, 0.2 * k), 0.0);
  auto sets = m.pop_ready(0.0);
  for (auto& set : m.flush()) sets.push_back(std::move(set));
  ASSERT_EQ(sets.size(), 10u);
  float expected = 0;
  for (const auto& set : sets) {
    const Frame* audio = set.find("kinect0", StreamKind::audio);
    ASSERT_NE(audio, nullptr) << "set at " << set.timestamp_s;
    ASSERT_EQ(audio->audio.cols, 4);
    EXPECT_LE(audio->capture_time_s, set.timestamp_s + 0.020);
    for (int i = 0; i < audio->audio.rows; ++i) ASSERT_EQ(audio->audio.at<float>(i, 3), expected++);
  }
  // The blocks after the last set's time (t = 1.8 s + tolerance) wait for a later set.
  EXPECT_EQ(int(expected), block_samples * (int(1.82 * 30) + 1));
  EXPECT_EQ(m.unmatched(), 0u);
}

TEST(StreamMatcher, WaitsForALaterFrameThenGivesUpAfterMaxWait) {
  MatcherOptions options;
  options.max_wait_s = 0.1;
  StreamMatcher m = two_streams(options);
  m.push(frame("camera0", StreamKind::colour, 1.0), 10.0);
  m.push(frame("kinect0", StreamKind::skeleton, 0.99), 10.0);
  EXPECT_TRUE(m.pop_ready(10.05).empty());  // 1.01 might still come and be nearer
  const auto sets = m.pop_ready(10.11);     // waited max_wait_s: go with what there is
  ASSERT_EQ(sets.size(), 1u);
  ASSERT_NE(sets[0].find("kinect0", StreamKind::skeleton), nullptr);
}

TEST(StreamMatcher, AStreamThatIsDownIsNotWaitedFor) {
  StreamMatcher m = two_streams();
  m.set_alive("kinect0/skeleton", false);
  m.push(frame("camera0", StreamKind::colour, 1.0), 10.0);
  const auto sets = m.pop_ready(10.0);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].find("kinect0", StreamKind::skeleton), nullptr);
}

TEST(StreamMatcher, FlatOutASlowStreamIsWaitedForWhileItDelivers) {
  MatcherOptions options;
  options.max_wait_s = 2.0;
  options.wait_while_streaming = true;
  StreamMatcher m = two_streams(options);
  // The lead is read far ahead (all 60 frames at once); the skeleton trails, one frame per 0.1 s
  // of wall time: 6 s behind by the end, well past max_wait_s after the lead frames arrived.
  for (int k = 0; k < 60; ++k) m.push(frame("camera0", StreamKind::colour, k / 30.0), 0.0);
  int sets_with_skeleton = 0, sets = 0;
  for (int k = 0; k < 60; ++k) {
    const double now = 0.1 * (k + 1);
    m.push(frame("kinect0", StreamKind::skeleton, k / 30.0), now);
    for (const auto& set : m.pop_ready(now)) {
      ++sets;
      sets_with_skeleton += set.find("kinect0", StreamKind::skeleton) != nullptr;
    }
  }
  m.set_alive("kinect0/skeleton", false);  // the source ended
  for (const auto& set : m.pop_ready(6.1)) {
    ++sets;
    sets_with_skeleton += set.find("kinect0", StreamKind::skeleton) != nullptr;
  }
  EXPECT_EQ(sets, 60);
  EXPECT_EQ(sets_with_skeleton, 60);
}

TEST(StreamMatcher, FlatOutAStreamThatFellSilentIsGivenUpMaxWaitAfterItsLastFrame) {
  MatcherOptions options;
  options.max_wait_s = 2.0;
  options.wait_while_streaming = true;
  StreamMatcher m = two_streams(options);
  m.push(frame("kinect0", StreamKind::skeleton, 0.0), 0.0);  // its last frame (e.g. a shorter stream)
  m.push(frame("camera0", StreamKind::colour, 0.0), 0.0);
  m.push(frame("camera0", StreamKind::colour, 1.0), 5.0);
  EXPECT_EQ(m.pop_ready(5.0).size(), 1u);  // t = 0 is complete; t = 1 waits (lead just arrived)
  EXPECT_TRUE(m.pop_ready(6.5).empty());
  const auto sets = m.pop_ready(7.01);  // 2 s after the lead frame, 7 s after the stream's last
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].find("kinect0", StreamKind::skeleton), nullptr);
}

TEST(StreamMatcher, TheNextStreamLeadsWhenTheLeadDropsOut) {
  StreamMatcher m(MatcherOptions{});
  m.add_stream("camera0/colour", true);
  m.add_stream("camera1/colour", true);
  EXPECT_EQ(m.lead(), "camera0/colour");
  m.set_alive("camera0/colour", false);
  EXPECT_EQ(m.lead(), "camera1/colour");
}

TEST(StreamMatcher, RejectsBadOptionsNamingThem) {
  MatcherOptions options;
  options.max_wait_s = -1;
  try {
    StreamMatcher m(options);
    FAIL() << "negative max_wait_s accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("match_max_wait_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rigsense::rig
