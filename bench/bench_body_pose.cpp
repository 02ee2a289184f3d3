// 2-D body keypoints + lifting for one 640 x 480 frame with one person, on one core (issue 26 goal:
// <= 33 ms). Ours: PoseEstimator (BlazePose by OpenCV dnn) detect() (detector + landmarks, every
// frame) and track() (landmarks on the previous frame's ROI: what a video runs between detections),
// lite and full, each followed by lift_keypoints on a registered depth image. Peer in the same
// binary: OpenCV's HOG people detector (cv::HOGDescriptor::getDefaultPeopleDetector, boxes only)
// on the same frame. The frame: Human3.6M S1 (../shared/data/people/h36m), cropped to 4:3 and
// resized to 640 x 480; the depth a plane at 3 m with the person's silhouette box at 2.5 m.
#include <cstdio>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "data_path.hpp"
#include "ratios.hpp"
#include "rigsense/body/lift_keypoints.hpp"
#include "rigsense/body/pose_estimator.hpp"

using namespace rigsense::body;

namespace {
struct Frame {
  cv::Mat bgr, depth;
  Eigen::Matrix3d K;
};

const Frame* frame() {
  static const Frame f = [] {
    Frame out;
    const auto path = rigsense::testing::data_path(
        "people/h36m/S1/S1_Directions_1.54138969/S1_Directions_1.54138969_000001.jpg");
    if (!path) return out;
    const cv::Mat photo = cv::imread(path->string());
    const int h = photo.cols * 3 / 4;
    cv::resize(photo(cv::Rect(0, (photo.rows - h) / 2, photo.cols, h)), out.bgr, cv::Size(640, 480), 0, 0,
               cv::INTER_AREA);
    out.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(3.0f));
    out.depth(cv::Rect(240, 120, 180, 320)).setTo(cv::Scalar(2.5f));
    out.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
    return out;
  }();
  return f.bgr.empty() ? nullptr : &f;
}

PoseEstimator* estimator(PoseModelVariant variant) {
  static std::unique_ptr<PoseEstimator> lite, full;
  auto& slot = variant == PoseModelVariant::lite ? lite : full;
  if (!slot) {
    try {
      PoseEstimatorOptions o;
      o.variant = variant;
      slot = std::make_unique<PoseEstimator>(o);
    } catch (const std::exception&) {
      return nullptr;
    }
  }
  return slot.get();
}

void BM_Pose(benchmark::State& state, PoseModelVariant variant, bool tracking) {
  const Frame* f = frame();
  PoseEstimator* e = estimator(variant);
  if (!f || !e) {
    state.SkipWithError("data (people/h36m) or pose models (scripts/fetch-pose-model) absent");
    return;
  }
  e->reset_tracking();
  if (tracking && e->track(f->bgr).size() != 1) state.SkipWithError("not one person in the frame");
  for (auto _ : state) {
    const std::vector<DetectedPerson> people = tracking ? e->track(f->bgr) : e->detect(f->bgr);
    if (people.size() != 1) {
      state.SkipWithError("not one person in the frame");
      break;
    }
    benchmark::DoNotOptimize(lift_keypoints(people[0].keypoints, f->depth, f->K));
  }
}

void BM_Lift(benchmark::State& state) {
  const Frame* f = frame();
  PoseEstimator* e = estimator(PoseModelVariant::lite);
  if (!f || !e) {
    state.SkipWithError("data or pose models absent");
    return;
  }
  const auto people = e->detect(f->bgr);
  if (people.empty()) {
    state.SkipWithError("nobody in the frame");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(lift_keypoints(people[0].keypoints, f->depth, f->K));
}

void BM_OpenCvHogPeople(benchmark::State& state) {
  const Frame* f = frame();
  if (!f) {
    state.SkipWithError("data absent");
    return;
  }
  cv::HOGDescriptor hog;
  hog.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
  std::vector<cv::Rect> found;
  for (auto _ : state) {
    hog.detectMultiScale(f->bgr, found);
    benchmark::DoNotOptimize(found.data());
  }
}
}  // namespace

BENCHMARK_CAPTURE(BM_Pose, lite_track, PoseModelVariant::lite, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Pose, full_track, PoseModelVariant::full, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Pose, lite_detect, PoseModelVariant::lite, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Pose, full_detect, PoseModelVariant::full, false)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Lift)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvHogPeople)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core: the goal's measure (PoseEstimatorOptions::threads = 1 too)
  return rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_Pose/full_track", "BM_OpenCvHogPeople", 0,
        "full landmarks on last ROI + lift vs HOG people boxes"},
       {"BM_Pose/lite_track", "BM_OpenCvHogPeople", 0,
        "lite landmarks on last ROI + lift vs HOG people boxes"},
       {"BM_Pose/full_detect", "BM_OpenCvHogPeople", 0,
        "detector + full landmarks + lift vs HOG people boxes"},
       {"BM_Pose/lite_detect", "BM_Pose/full_detect", 0, "lite vs full, detector every frame"},
       {"BM_Pose/lite_track", "BM_Pose/full_track", 0, "lite vs full, tracking"},
       {"BM_Lift", "BM_Pose/full_track", 0, "lifting's share of a tracked frame"}});
}
