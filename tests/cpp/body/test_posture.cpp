// Floor fitting against a known plane, the hysteresis, and UTKinect sitDown/standUp labels.
#include <gtest/gtest.h>

#include <random>

#include "data_path.hpp"
#include "rigsense/body/posture.hpp"
#include "rigsense/body/skeleton_io.hpp"
#include "utkinect_labels.hpp"

using namespace rigsense::body;

TEST(Floor, FitRecoversATiltedPlaneFromNoisyFeet) {
  // Floor: normal tilted 8 deg about x, 1.1 m below the origin (a Kinect looking down).
  const Eigen::Vector3d normal =
      Eigen::AngleAxisd(8 * M_PI / 180, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitY();
  const double offset = -1.1;
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0, 0.01);
  std::uniform_real_distribution<double> spread(-1.5, 1.5), lifted(0, 1);
  std::vector<Skeleton> frames;
  const Eigen::Vector3d e1 = Eigen::Vector3d::UnitX(), e2 = normal.cross(e1);
  for (int i = 0; i < 300; ++i) {
    Skeleton s(JointSet::kinect_v1, i / 15.0);
    for (Joint foot : {Joint::foot_left, Joint::foot_right}) {
      // 20 % of the feet are in the air (walking): 5-15 cm above the floor.
      const double height = lifted(random) < 0.2 ? 0.05 + 0.1 * lifted(random) : noise(random);
      const Eigen::Vector3d p =
          offset * normal + spread(random) * e1 + (2.5 + spread(random)) * e2 + height * normal;
      s.set(joint_index(JointSet::kinect_v1, foot), p);
    }
    frames.push_back(s);
  }
  const FloorFit fit = fit_floor(frames);
  ASSERT_TRUE(fit.success);
  EXPECT_LT(std::acos(std::min(1.0, fit.plane.normal.dot(normal))) * 180 / M_PI, 1.0);
  EXPECT_NEAR(fit.plane.offset_m, offset, 0.02);
  EXPECT_LT(fit.rms_m, 0.02);
  EXPECT_FALSE(fit_floor({}).success);
}

TEST(Posture, HysteresisKeepsThePostureInsideTheBand) {
  // Upper body only: the absolute head height decides (mid 1.40 m, band +-0.025 m).
  PostureOptions options;
  options.floor = FloorPlane::at_height(0.0);
  PostureClassifier classifier(options);
  auto frame = [](double t, double head_height) {
    Skeleton s(JointSet::upper_body, t);
    s.set(1, Eigen::Vector3d(0, head_height, 2));
    return s;
  };
  EXPECT_EQ(classifier.push(frame(0, 1.40)), Posture::unknown);
  EXPECT_EQ(classifier.push(frame(1, 1.70)), Posture::standing);
  EXPECT_EQ(classifier.push(frame(2, 1.39)), Posture::standing);  // inside the band
  EXPECT_EQ(classifier.push(frame(3, 1.10)), Posture::sitting);
  EXPECT_EQ(classifier.push(frame(4, 1.41)), Posture::sitting);
  EXPECT_EQ(classifier.push(frame(3.5, 1.80)), Posture::sitting);  // clock backwards: skipped
  EXPECT_EQ(classifier.out_of_order_frames(), 1);
  Skeleton no_head(JointSet::upper_body, 6);
  EXPECT_EQ(classifier.push(no_head), Posture::unknown);
  EXPECT_EQ(classifier.posture(), Posture::sitting);
}

TEST(Posture, UtkinectSittingAfterSitDownAndStandingAfterStandUp) {
  RIGSENSE_REQUIRE_DATA(root, "skeleton/UTKinect-Action3D");
  const auto segments = utk::read_segments(root / "segments.csv");
  double correct = 0, labelled = 0;
  for (auto [subject, episode] : {std::pair{1, 1}, {4, 2}, {7, 1}, {10, 2}}) {
    const SkeletonSequence sequence = load_utkinect((root / utk::episode_file(subject, episode)).string());
    const PostureResult result = classify_postures(sequence.frames);
    ASSERT_TRUE(result.floor.has_value());
    double sit_end = 0, stand_start = 0, stand_end = 0, next_start = 0;
    for (const auto& s : segments) {
      if (s.subject != subject || s.episode != episode) continue;
      if (s.action == "sitDown") sit_end = s.end_frame;
      if (s.action == "standUp") stand_start = s.start_frame, stand_end = s.end_frame;
      if (s.action == "pickUp") next_start = s.start_frame;
    }
    for (std::size_t i = 0; i < sequence.frames.size(); ++i) {
      const double f = double(sequence.frame_numbers[i]);
      if (f >= sit_end && f <= stand_start) labelled += 1, correct += result.postures[i] == Posture::sitting;
      if (f >= stand_end && f < next_start) labelled += 1, correct += result.postures[i] == Posture::standing;
    }
  }
  ASSERT_GT(labelled, 50);
  EXPECT_GE(correct / labelled, 0.95) << correct << " of " << labelled;
}
