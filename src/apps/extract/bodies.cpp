// rigsense-extract --body (bodies.hpp).
#include "bodies.hpp"

#include <chrono>

namespace rigsense::extract {
namespace {

double box_iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double overlap = (a & b).area();
  const double either = a.area() + b.area() - overlap;
  return either > 0 ? overlap / either : 0.0;
}

}  // namespace

body::PoseEstimatorOptions body_estimator_options() {
  body::PoseEstimatorOptions options;
  options.threads = 0;  // the face chain keeps OpenCV's threads (the estimator's default sets 1)
  // BlazePose's detector scores all but the main person low: look again, as the runner's body_pose
  // module does. With one pass a video of two people lost the second at the first re-detection.
  options.detection_passes = 2;
  return options;
}

BodyExtractor::BodyExtractor(bool photos, const body::PoseEstimatorOptions& options)
    : estimator_(options), photos_(photos) {}

std::vector<BodyRow> BodyExtractor::process(const cv::Mat& image) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<BodyRow> rows;
  const bool usable =
      !image.empty() && image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3);
  std::vector<body::DetectedPerson> people;
  if (!usable) {
    estimator_.reset_tracking();
    last_.clear();
  } else {
    people = photos_ ? estimator_.detect(image) : estimator_.track(image);
  }
  std::vector<bool> taken(last_.size(), false);
  std::vector<std::pair<int, cv::Rect2d>> now;
  for (std::size_t p = 0; p < people.size(); ++p) {
    BodyRow row;
    row.person = std::move(people[p]);
    if (photos_) {
      row.person_id = int(p);
    } else {
      int best = -1;
      double best_iou = same_person_min_iou;
      for (std::size_t q = 0; q < last_.size(); ++q) {
        const double iou = box_iou(row.person.box, last_[q].second);
        if (!taken[q] && iou >= best_iou) best = int(q), best_iou = iou;
      }
      if (best >= 0) taken[std::size_t(best)] = true;
      row.person_id = best >= 0 ? last_[std::size_t(best)].first : next_id_++;
      now.emplace_back(row.person_id, row.person.box);
    }
    rows.push_back(std::move(row));
  }
  if (!photos_ && usable) last_ = std::move(now);
  if (rows.empty()) rows.emplace_back();
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  for (auto& row : rows) row.time_ms = ms / double(rows.size());
  return rows;
}

}  // namespace rigsense::extract
