// Sound side: the +-5 deg band, the sign convention, and the tracker's hysteresis.
#include <gtest/gtest.h>

#include <cmath>

#include "rigsense/audio/sound_side.hpp"

namespace rigsense::audio {
namespace {

TEST(SoundSide, BandAndSignConvention) {
  EXPECT_EQ(classify_sound_side(-11), SoundSide::left);  // the seed's Figure 3.18(a)
  EXPECT_EQ(classify_sound_side(-5), SoundSide::middle);
  EXPECT_EQ(classify_sound_side(0), SoundSide::middle);
  EXPECT_EQ(classify_sound_side(5), SoundSide::middle);
  EXPECT_EQ(classify_sound_side(5.01), SoundSide::right);
  EXPECT_EQ(classify_sound_side(7, 10), SoundSide::middle);
  EXPECT_EQ(classify_sound_side(20, 5, /*positive_azimuth_is_right=*/false), SoundSide::left);
  EXPECT_THROW(classify_sound_side(std::nan("")), InvalidArgument);
  EXPECT_THROW(classify_sound_side(1, -1), InvalidArgument);
}

TEST(SoundSide, TrackerHysteresisStopsFlickerAtTheBoundary) {
  SoundSideTracker tracker(SoundSideOptions{5.0, 1.0, true});
  EXPECT_EQ(tracker.update(0), SoundSide::middle);
  EXPECT_EQ(tracker.update(5.5), SoundSide::middle);  // past 5 but not past 5 + 1
  EXPECT_EQ(tracker.update(6.5), SoundSide::right);
  EXPECT_EQ(tracker.update(4.5), SoundSide::right);  // back inside 5 but not inside 5 - 1
  EXPECT_EQ(tracker.update(3.5), SoundSide::middle);
  EXPECT_EQ(tracker.update(-30), SoundSide::left);
  EXPECT_EQ(tracker.update(8), SoundSide::right);  // straight across
  EXPECT_THROW(SoundSideTracker(SoundSideOptions{5.0, 6.0, true}), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::audio
