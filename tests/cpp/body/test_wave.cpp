// Hand waving: synthetic strokes with known truth, then UTKinect waveHands segments.
#include <gtest/gtest.h>

#include <cmath>

#include "data_path.hpp"
#include "rigsense/body/skeleton_io.hpp"
#include "rigsense/body/wave.hpp"
#include "utkinect_labels.hpp"

using namespace rigsense::body;

namespace {
/// A standing person facing a Kinect; the right hand follows `hand_offset(t)` from its shoulder.
template <typename Offset>
std::vector<Skeleton> person(double seconds, double fps, Offset right_hand_offset) {
  std::vector<Skeleton> frames;
  for (int i = 0; i < int(seconds * fps); ++i) {
    const double t = i / fps;
    Skeleton s(JointSet::kinect_v1, t);
    auto put = [&](Joint j, Eigen::Vector3d p) { s.set(joint_index(JointSet::kinect_v1, j), p); };
    put(Joint::spine_shoulder, {0, 1.4, 2.5});
    put(Joint::head, {0, 1.65, 2.5});
    put(Joint::shoulder_left, {-0.2, 1.4, 2.5});
    put(Joint::shoulder_right, {0.2, 1.4, 2.5});
    put(Joint::hand_left, {-0.25, 0.8, 2.5});
    put(Joint::hand_right, Eigen::Vector3d(0.2, 1.4, 2.5) + right_hand_offset(t));
    frames.push_back(s);
  }
  return frames;
}
double fraction(const std::vector<std::uint8_t>& v, std::size_t from = 0) {
  double n = 0;
  for (std::size_t i = from; i < v.size(); ++i) n += v[i];
  return n / double(v.size() - from);
}
}  // namespace

TEST(Wave, RaisedSideToSideHandIsWaving) {
  // 1 Hz, +-0.25 m side to side, 0.3 m above the shoulder: legs of 0.5 s, 0.5 m.
  const auto frames =
      person(6, 15, [](double t) { return Eigen::Vector3d(0.25 * std::sin(2 * M_PI * t), 0.3, 0); });
  const WaveResult result = detect_waving(frames);
  EXPECT_GT(fraction(result.waving), 0.85);
  EXPECT_GE(result.waves, 1);
  WaveDetector live;
  std::vector<std::uint8_t> streamed;
  for (const Skeleton& s : frames) streamed.push_back(live.push(s));
  EXPECT_GT(fraction(streamed, 45), 0.9) << "after the first 3 s the streaming detector says waving";
}

TEST(Wave, LoweredHandsOneStrokeAndSlowSwaysAreNot) {
  // Clapping height: below the shoulder.
  const auto clap =
      person(6, 15, [](double t) { return Eigen::Vector3d(0.25 * std::sin(2 * M_PI * t), -0.35, 0.2); });
  EXPECT_EQ(fraction(detect_waving(clap).waving), 0.0);
  // One raise and down again (a throw): at most two legs.
  const auto raise =
      person(6, 15, [](double t) { return Eigen::Vector3d(0, t > 2 && t < 3 ? 0.4 : -0.5, 0); });
  EXPECT_EQ(fraction(detect_waving(raise).waving), 0.0);
  // Raised but a leg takes 2.5 s: too slow to be a wave.
  const auto slow =
      person(15, 15, [](double t) { return Eigen::Vector3d(0.25 * std::sin(2 * M_PI * t / 5), 0.3, 0); });
  EXPECT_EQ(fraction(detect_waving(slow).waving), 0.0);
}

TEST(Wave, BadInputIsSkippedAndCountedOrRejected) {
  auto frames =
      person(6, 15, [](double t) { return Eigen::Vector3d(0.25 * std::sin(2 * M_PI * t), 0.3, 0); });
  frames[10].positions_m.row(11).setConstant(std::nan(""));  // NaN right hand
  frames[20].timestamp_s = 0.1;                              // clock going backwards
  const WaveResult result = detect_waving(frames);
  EXPECT_EQ(result.out_of_order_frames, 1);
  EXPECT_EQ(result.frames_without_hands, 0);  // the left hand is still there
  EXPECT_GT(fraction(result.waving), 0.8);
  WaveOptions bad;
  bad.max_leg_s = -1;
  EXPECT_THROW(detect_waving(frames, bad), rigsense::InvalidArgument);
}

TEST(Wave, UtkinectWaveHandsSegmentsAreDetectedAndOthersAreNot) {
  RIGSENSE_REQUIRE_DATA(root, "skeleton/UTKinect-Action3D");
  const auto segments = utk::read_segments(root / "segments.csv");
  int tp = 0, fp = 0, fn = 0;
  // A subset (4 of 20 episodes) keeps the default run short; scripts/eval-body runs all 20.
  for (auto [subject, episode] : {std::pair{1, 1}, {3, 2}, {6, 1}, {9, 2}}) {
    const SkeletonSequence sequence = load_utkinect((root / utk::episode_file(subject, episode)).string());
    // The contract's clock: frame index / 15 fps (UTKinect's nominal skeleton rate).
    std::vector<Skeleton> frames = sequence.frames;
    for (std::size_t i = 0; i < frames.size(); ++i) frames[i].timestamp_s = double(i) / 15.0;
    const WaveResult result = detect_waving(frames);
    for (const auto& segment : segments) {
      if (segment.subject != subject || segment.episode != episode || std::isnan(segment.start_frame))
        continue;
      double flagged = 0, n = 0;
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const double f = double(sequence.frame_numbers[i]);
        if (f >= segment.start_frame && f <= segment.end_frame) n += 1, flagged += result.waving[i];
      }
      if (n == 0) continue;
      const bool detected = flagged / n >= 0.5, truth = segment.action == "waveHands";
      tp += detected && truth, fp += detected && !truth, fn += !detected && truth;
    }
  }
  const double precision = tp / std::max(1.0, double(tp + fp)), recall = tp / std::max(1.0, double(tp + fn));
  const double f1 = 2 * precision * recall / std::max(1e-12, precision + recall);
  EXPECT_GE(f1, 0.9) << "precision " << precision << " recall " << recall;
}
