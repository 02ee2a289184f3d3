#pragma once
// rigsense-extract --body: body::PoseEstimator (BlazePose, docs/body-pose.md) on every frame, with
// person ids, as the rows of <name>.bodies.csv (columns.hpp's BodyRow).
#include <opencv2/core.hpp>

#include <utility>
#include <vector>

#include "columns.hpp"
#include "rigsense/body/pose_estimator.hpp"

namespace rigsense::extract {

/// The estimator's options for the command: its defaults but two detection passes (the runner's
/// body_pose module's), OpenCV's thread count left as it is.
body::PoseEstimatorOptions body_estimator_options();

class BodyExtractor {
 public:
  /// Loads the pose models; FileError naming the file (and scripts/fetch-pose-model) otherwise.
  /// Photos: PoseEstimator::detect on every image, ids the people's rank (0 the best). Video:
  /// PoseEstimator::track; a person keeps the id of the previous frame's person whose box overlaps
  /// theirs most, with IoU >= same_person_min_iou (greedy, best person first), else the next id.
  explicit BodyExtractor(bool photos, const body::PoseEstimatorOptions& options = body_estimator_options());

  /// The people of one BGR (or grey) frame, best first; one row with person_id -1 when there is
  /// nobody or the frame is empty (a broken frame, which also forgets the tracked people).
  std::vector<BodyRow> process(const cv::Mat& image);

  double same_person_min_iou = 0.3;

 private:
  body::PoseEstimator estimator_;
  bool photos_;
  std::vector<std::pair<int, cv::Rect2d>> last_;  // video: the previous frame's ids and boxes
  int next_id_ = 0;
};

}  // namespace rigsense::extract
