#pragma once
// Skeleton files: the UTKinect-Action3D text format (read) and the project's trajectory log CSV
// (written incrementally, read back tolerating a cut-off last line).
//
// UTKinect: one row per skeleton, "frame_no x1 y1 z1 ... x20 y20 z20" (Kinect SDK v1 order,
// metres). Some rows repeat the previous frame_no with other coordinates (the dataset page: the SDK
// recorded several skeletons of the same person); the first row of each frame number is kept and
// the others are counted. Rows whose frame number goes backwards are skipped and counted.
//
// Trajectory log (docs/body.md): a header line, then one line per skeleton:
//   timestamp_s,body_id,<Joint>_x,<Joint>_y,<Joint>_z,<Joint>_state,...   (every joint of the set)
// timestamp_s is seconds in the caller's clock (the runner writes UTC Unix time, see docs/body.md),
// written with microsecond resolution; coordinates are metres in the world frame; joints that are
// not tracked have empty x/y/z and state 0. Every line is flushed when written, so a crash loses at
// most the line being written.
#include <cstdint>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "rigsense/body/skeleton.hpp"

namespace rigsense::body {

/// A time-ordered list of one body's skeletons, with what the reader dropped and why.
struct SkeletonSequence {
  JointSet joint_set = JointSet::kinect_v1;
  std::vector<Skeleton> frames;
  std::vector<std::int64_t> frame_numbers;  ///< UTKinect frame_no per frame (empty for the log)
  int duplicate_rows_dropped = 0;           ///< rows repeating the previous frame number
  int out_of_order_rows_dropped = 0;        ///< rows whose frame number / timestamp went backwards
  int non_finite_joints = 0;                ///< joints read as NaN/inf (kept not tracked)
  bool truncated_last_line = false;         ///< the log's last line was cut off and dropped
};

struct UtkinectOptions {
  double frame_rate_hz = 30.0;  ///< frame_no counts frames of this rate: timestamp_s = frame_no / rate
  void check() const {
    require(std::isfinite(frame_rate_hz) && frame_rate_hz > 0, "frame_rate_hz", "must be > 0, got ",
            frame_rate_hz);
  }
};

/// Reads a UTKinect-Action3D joints file; throws FileError naming the file (and line) when it
/// cannot be opened, is empty, or a row does not have 61 numbers.
SkeletonSequence load_utkinect(const std::string& path, const UtkinectOptions& options = {});

/// Writes the trajectory log line by line (flushed after each). Throws FileError when the file
/// cannot be created or written.
class TrajectoryLogWriter {
 public:
  TrajectoryLogWriter(const std::string& path, JointSet joint_set);
  /// Appends one skeleton (it must be of the writer's joint set); returns false and counts it when
  /// its timestamp goes backwards (the line is not written).
  bool write(const Skeleton& skeleton);
  int lines_written() const { return lines_written_; }
  int out_of_order_dropped() const { return out_of_order_dropped_; }
  const std::string& path() const { return path_; }
  JointSet joint_set() const { return joint_set_; }

 private:
  std::string path_;
  JointSet joint_set_;
  std::ofstream out_;
  double last_timestamp_s_ = -std::numeric_limits<double>::infinity();
  int lines_written_ = 0;
  int out_of_order_dropped_ = 0;
};

/// The header line of a log of this joint set (without the newline).
std::string trajectory_log_header(JointSet joint_set);

/// Reads a trajectory log. The joint set comes from the header. A last line without its newline or
/// with fewer fields (a crash while writing) is dropped and flagged; a malformed line elsewhere
/// throws FileError naming the file and the line; timestamps going backwards are skipped and counted.
SkeletonSequence read_trajectory_log(const std::string& path);

}  // namespace rigsense::body
