// UTKinect loader (deduplication, bad files) and the trajectory log (round trip, cut-off line).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "data_path.hpp"
#include "rigsense/body/skeleton_io.hpp"
#include "scratch_dir.hpp"

using namespace rigsense::body;
namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  return rigsense::testing::process_scratch_dir("rigsense_body_io") / name;
}
void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}
}  // namespace

TEST(Utkinect, RealEpisodeDeduplicatesRepeatedFrameNumbers) {
  RIGSENSE_REQUIRE_DATA(path, "skeleton/UTKinect-Action3D/joints/joints_s01_e01.txt");
  const SkeletonSequence sequence = load_utkinect(path.string());
  // Independent count: lines and distinct consecutive first fields, read with iostreams.
  std::ifstream in(path);
  std::string line;
  long rows = 0, distinct = 0;
  std::string previous;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string frame;
    if (!(fields >> frame)) continue;
    ++rows;
    if (frame != previous) ++distinct;
    previous = frame;
  }
  EXPECT_EQ(long(sequence.frames.size()), distinct);
  EXPECT_EQ(long(sequence.frames.size()) + sequence.duplicate_rows_dropped, rows);
  EXPECT_GT(sequence.duplicate_rows_dropped, 0);
  EXPECT_EQ(sequence.frames.front().timestamp_s, double(sequence.frame_numbers.front()) / 30.0);
  for (std::size_t i = 1; i < sequence.frames.size(); ++i) {
    ASSERT_GT(sequence.frame_numbers[i], sequence.frame_numbers[i - 1]);
  }
  // README: ShoulderLeft x < ShoulderRight x for a person facing the sensor; y up (head above hips).
  const Skeleton& s = sequence.frames.front();
  EXPECT_LT(s.position(Joint::shoulder_left).x(), s.position(Joint::shoulder_right).x());
  EXPECT_GT(s.position(Joint::head).y(), s.position(Joint::spine_base).y());
}

TEST(Utkinect, BadFilesRaiseFileErrorsNamingTheFileAndLine) {
  EXPECT_THROW(load_utkinect("/nonexistent/joints.txt"), rigsense::FileError);
  const fs::path empty = scratch("empty.txt");
  write_text(empty, "");
  EXPECT_THROW(load_utkinect(empty.string()), rigsense::FileError);
  const fs::path short_row = scratch("short.txt");
  write_text(short_row, "10 1 2 3\n");
  try {
    load_utkinect(short_row.string());
    FAIL();
  } catch (const rigsense::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("short.txt:1"), std::string::npos) << e.what();
  }
}

TEST(Utkinect, BackwardsFrameNumbersAndNanJointsAreSkippedAndCounted) {
  std::string text;
  for (int frame : {10, 14, 12, 14, 18}) {
    text += std::to_string(frame);
    for (int k = 0; k < 60; ++k) text += k == 9 && frame == 18 ? " nan" : " 0.5";
    text += "\n";
  }
  const fs::path path = scratch("backwards.txt");
  write_text(path, text);
  const SkeletonSequence s = load_utkinect(path.string());
  ASSERT_EQ(s.frames.size(), 3u);             // 10, 14, 18
  EXPECT_EQ(s.out_of_order_rows_dropped, 1);  // 12
  EXPECT_EQ(s.duplicate_rows_dropped, 1);     // the second 14
  EXPECT_EQ(s.non_finite_joints, 1);
  EXPECT_FALSE(s.frames.back().usable(3));
}

Skeleton sample(double t, int id) {
  Skeleton s(JointSet::kinect_v2, t, id);
  for (int j = 0; j < s.size(); ++j) {
    if (j % 7 == 3) continue;  // some joints not tracked
    s.set(j, Eigen::Vector3d(0.1 * j + t, -0.25 * j, 2.0 + 1e-3 * j),
          j % 5 == 0 ? TrackingState::inferred : TrackingState::tracked);
  }
  return s;
}

TEST(TrajectoryLog, RoundTripsEveryTrackedJoint) {
  const fs::path path = scratch("log.csv");
  {
    TrajectoryLogWriter writer(path.string(), JointSet::kinect_v2);
    for (int i = 0; i < 5; ++i) EXPECT_TRUE(writer.write(sample(1700000000.0 + 0.0333 * i, 3)));
    EXPECT_FALSE(writer.write(sample(1699999999.0, 3)));  // clock went backwards: skipped
    EXPECT_EQ(writer.out_of_order_dropped(), 1);
    EXPECT_EQ(writer.lines_written(), 5);
  }
  const SkeletonSequence read = read_trajectory_log(path.string());
  EXPECT_EQ(read.joint_set, JointSet::kinect_v2);
  ASSERT_EQ(read.frames.size(), 5u);
  EXPECT_FALSE(read.truncated_last_line);
  for (int i = 0; i < 5; ++i) {
    const Skeleton expected = sample(1700000000.0 + 0.0333 * i, 3);
    const Skeleton& got = read.frames[std::size_t(i)];
    EXPECT_NEAR(got.timestamp_s, expected.timestamp_s, 1e-6);
    EXPECT_EQ(got.body_id, 3);
    for (int j = 0; j < got.size(); ++j) {
      ASSERT_EQ(got.usable(j), expected.usable(j));
      EXPECT_EQ(got.states[j], expected.states[j]);
      if (got.usable(j)) {
        EXPECT_LT((got.position(j) - expected.position(j)).norm(), 1e-6);
      }
    }
  }
}

TEST(TrajectoryLog, EveryLineIsOnDiskAsSoonAsItIsWritten) {
  const fs::path path = scratch("live.csv");
  TrajectoryLogWriter writer(path.string(), JointSet::upper_body);
  Skeleton s(JointSet::upper_body, 5.0);
  s.set(1, Eigen::Vector3d(1, 2, 3));
  writer.write(s);
  // Read while the writer is still open (a crash now would keep this line).
  const SkeletonSequence read = read_trajectory_log(path.string());
  ASSERT_EQ(read.frames.size(), 1u);
  EXPECT_TRUE(read.frames[0].usable(1));
}

TEST(TrajectoryLog, ACutOffLastLineIsDroppedAndFlagged) {
  const fs::path path = scratch("cut.csv");
  {
    TrajectoryLogWriter writer(path.string(), JointSet::kinect_v1);
    Skeleton s(JointSet::kinect_v1, 1.0);
    s.set(0, Eigen::Vector3d(1, 2, 3));
    writer.write(s);
    s.timestamp_s = 2.0;
    writer.write(s);
  }
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t cut : {std::size_t(1), std::size_t(7), std::size_t(30)}) {
    write_text(path, text.substr(0, text.size() - cut));
    const SkeletonSequence read = read_trajectory_log(path.string());
    EXPECT_EQ(read.frames.size(), 1u) << "cut " << cut;
    EXPECT_TRUE(read.truncated_last_line) << "cut " << cut;
  }
  // A malformed line in the middle is an error naming the line.
  const std::string header = trajectory_log_header(JointSet::kinect_v1);
  write_text(path, header + "\n1.0,0,bad\n" + text.substr(text.find('\n') + 1));
  try {
    read_trajectory_log(path.string());
    FAIL();
  } catch (const rigsense::FileError& e) {
    EXPECT_NE(std::string(e.what()).find(":2:"), std::string::npos) << e.what();
  }
  write_text(path, "");
  EXPECT_THROW(read_trajectory_log(path.string()), rigsense::FileError);
  write_text(path, "time,a,b\n");
  EXPECT_THROW(read_trajectory_log(path.string()), rigsense::FileError);
}
