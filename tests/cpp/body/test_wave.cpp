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
/// The same person with a right forearm: the elbow at `elbow` from the shoulder (the person faces
/// -z, so the body frame's depth is -z here), the hand at `hand(t)` from the elbow; the left hand
/// mirrors the right one when `mirrored` (x negated), else hangs.
template <typename Hand>
std::vector<Skeleton> forearm(double seconds, double fps, Eigen::Vector3d elbow, Hand hand,
                              bool mirrored = false) {
  std::vector<Skeleton> frames;
  for (int i = 0; i < int(seconds * fps); ++i) {
    const double t = i / fps;
    Skeleton s(JointSet::kinect_v1, t);
    auto put = [&](Joint j, Eigen::Vector3d p) { s.set(joint_index(JointSet::kinect_v1, j), p); };
    const Eigen::Vector3d shoulder_r(0.2, 1.4, 2.5), shoulder_l(-0.2, 1.4, 2.5);
    const Eigen::Vector3d mirror(-1, 1, 1);
    put(Joint::spine_shoulder, {0, 1.4, 2.5});
    put(Joint::head, {0, 1.65, 2.5});
    put(Joint::shoulder_left, shoulder_l);
    put(Joint::shoulder_right, shoulder_r);
    put(Joint::elbow_right, shoulder_r + elbow);
    put(Joint::hand_right, shoulder_r + elbow + hand(t));
    put(Joint::elbow_left, mirrored ? Eigen::Vector3d(shoulder_l + elbow.cwiseProduct(mirror))
                                    : Eigen::Vector3d(-0.22, 1.1, 2.5));
    put(Joint::hand_left, mirrored ? Eigen::Vector3d(shoulder_l + (elbow + hand(t)).cwiseProduct(mirror))
                                   : Eigen::Vector3d(-0.25, 0.8, 2.5));
    frames.push_back(s);
  }
  return frames;
}
/// A forearm of 0.25 m swinging +-`swing_rad` about the vertical at `hz`, in the frontal plane.
auto frontal_swing(double hz, double swing_rad) {
  return [=](double t) {
    const double angle = swing_rad * std::sin(2 * M_PI * hz * t);
    return Eigen::Vector3d(0.25 * std::sin(angle), 0.25 * std::cos(angle), 0);
  };
}
bool any_streamed(const std::vector<Skeleton>& frames, const WaveOptions& options = {}) {
  WaveDetector live(options);
  bool any = false;
  for (const Skeleton& s : frames) any = live.push(s) || any;
  return any;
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

TEST(Wave, TwoHertzFrontalForearmSwingIsAWaveForTheNewRuleOnly) {
  // Elbow out at shoulder height, forearm up, +-35 degrees at 2 Hz: the hand moves 0.29 m sideways,
  // 0.05 m up and down, and never rises 0.15 m above the shoulder's 0.30 m reversal threshold.
  const auto frames = forearm(5, 30, {0.2, 0.0, 0}, frontal_swing(2.0, 35 * M_PI / 180));
  EXPECT_GT(fraction(detect_waving(frames).waving), 0.8);
  EXPECT_TRUE(any_streamed(frames));
  EXPECT_EQ(fraction(detect_waving(frames, WaveOptions::zigzag_only()).waving), 0.0)
      << "the original detector needs 0.30 m reversals";
}

TEST(Wave, SagittalHammeringIsNot) {
  // The forearm swings between up and forward (depth, -z for a person facing the sensor) at 2 Hz.
  const auto frames = forearm(5, 30, {0.05, 0.0, -0.1}, [](double t) {
    const double angle = (M_PI / 2) * 0.5 * (1 - std::cos(2 * M_PI * 2.0 * t));
    return Eigen::Vector3d(0.02, 0.25 * std::cos(angle), -0.25 * std::sin(angle));
  });
  EXPECT_EQ(fraction(detect_waving(frames).waving), 0.0);
  EXPECT_FALSE(any_streamed(frames));
  WaveOptions vertical;
  vertical.vertical_strokes = true;
  vertical.amplitude_m = 0.2;
  vertical.max_depth_ratio = 0.5;
  EXPECT_EQ(fraction(detect_waving(frames, vertical).waving), 0.0) << "the depth gate on vertical strokes";
  vertical.max_depth_ratio = std::numeric_limits<double>::infinity();
  EXPECT_GT(fraction(detect_waving(frames, vertical).waving), 0.5)
      << "without it hammering looks like a wave";
}

TEST(Wave, OverheadClappingIsNotButAMirroredTwoHandedWaveIs) {
  // Both hands above the head opening to 0.5 m apart and meeting in the middle at 2 Hz.
  const auto clap = forearm(
      5, 30, {-0.1, 0.3, -0.1},
      [](double t) { return Eigen::Vector3d(-0.08 + 0.12 * (1 - std::cos(2 * M_PI * 2.0 * t)), 0.2, 0); },
      true);
  // The hands come within 0.04 m of each other where they turn.
  EXPECT_EQ(fraction(detect_waving(clap).waving), 0.0);
  EXPECT_FALSE(any_streamed(clap));
  WaveOptions no_clap_test;
  no_clap_test.clap_distance_m = 0;
  EXPECT_GT(fraction(detect_waving(clap, no_clap_test).waving), 0.5) << "the clap test is what rejects it";
  const auto wave = forearm(5, 30, {0.2, 0.0, 0}, frontal_swing(2.0, 35 * M_PI / 180), true);
  EXPECT_GT(fraction(detect_waving(wave).waving), 0.8);
}

TEST(Wave, FrequencyOutsideTheBandAndTooFewCyclesAreNot) {
  // 5 Hz (legs of 0.1 s < min_leg_s 0.15 s): a tremor or a joint's jitter, not a wave.
  EXPECT_EQ(
      fraction(detect_waving(forearm(4, 30, {0.2, 0.0, 0}, frontal_swing(5.0, 35 * M_PI / 180))).waving),
      0.0);
  // 0.25 Hz (legs of 2 s > max_leg_s 1.5 s).
  EXPECT_EQ(
      fraction(detect_waving(forearm(16, 30, {0.2, 0.0, 0}, frontal_swing(0.25, 35 * M_PI / 180))).waving),
      0.0);
  // One cycle at 2 Hz (two legs after the first turn) then still: fewer than min_legs strokes.
  const auto once = forearm(4, 30, {0.2, 0.0, 0},
                            [](double t) { return frontal_swing(2.0, 35 * M_PI / 180)(t < 1.0 ? t : 0.0); });
  EXPECT_EQ(fraction(detect_waving(once).waving), 0.0);
  EXPECT_FALSE(any_streamed(once));
}

TEST(Wave, DrawingACircleInFrontIsNot) {
  // A 0.15 m circle at 1 Hz in the frontal plane, in front of the shoulder: as much up and down as
  // sideways.
  const auto circle = forearm(5, 30, {0.0, -0.1, -0.25}, [](double t) {
    return Eigen::Vector3d(0.15 * std::cos(2 * M_PI * t), 0.15 + 0.15 * std::sin(2 * M_PI * t), -0.1);
  });
  EXPECT_EQ(fraction(detect_waving(circle).waving), 0.0);
}

TEST(Wave, BadNewOptionsThrowNamingTheField) {
  auto message = [](auto change) {
    WaveOptions o;
    change(o);
    try {
      o.check();
    } catch (const rigsense::InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_EQ(message([](WaveOptions& o) { o.min_leg_s = 2.0; }).rfind("min_leg_s:", 0), 0u);
  EXPECT_EQ(message([](WaveOptions& o) { o.forearm_amplitude_m = -0.1; }).rfind("forearm_amplitude_m:", 0),
            0u);
  EXPECT_EQ(message([](WaveOptions& o) { o.elbow_margin_m = std::nan(""); }).rfind("elbow_margin_m:", 0), 0u);
  EXPECT_EQ(message([](WaveOptions& o) { o.max_cross_ratio = 0; }).rfind("max_cross_ratio:", 0), 0u);
  EXPECT_EQ(message([](WaveOptions& o) { o.max_depth_ratio = std::nan(""); }).rfind("max_depth_ratio:", 0),
            0u);
  EXPECT_EQ(message([](WaveOptions& o) { o.clap_distance_m = -1; }).rfind("clap_distance_m:", 0), 0u);
  EXPECT_THROW(WaveDetector{[] {
                 WaveOptions o;
                 o.min_leg_s = -1;
                 return o;
               }()},
               rigsense::InvalidArgument);
}
