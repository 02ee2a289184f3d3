// Face front end speed (issue 4): SDM landmark fitting per face, and face detection on 640x480
// and 1280x960 frames.
//  - SDM fit (the committed model: 5 stages x 68 points) vs OpenCV's cv::HOGDescriptor computing
//    the same number of local descriptors (stages x 68 = 5 x 68, 32x32 px windows: 3x3 blocks of 2x2 cells x
//    9 bins, the classic Dalal-Triggs layout) on the same reference-frame canvas. OpenCV's trained landmark
//    models (FacemarkLBF / Kazemi) need a model download, so the peer is the feature cost SDM's regression is
//    built on: a ratio near 1 says fitting costs about its HOG features.
//  - rigsense::face::FaceDetector (level weights, equalised grey) vs a raw cv::CascadeClassifier
//    detectMultiScale with the same cascade and settings (the score costs the difference).
//  - the two stages of FaceTracker on three 640x480 cameras (one frame set per iteration, three
//    FG-NET photos moving 2 px / 0.4 deg per frame): tracking (KLT forward-backward + one SDM
//    refine) vs detection (cascade + SDM fit + the KLT pyramid) on the same frames. Goal: the
//    tracking stage under 10 ms per frame set.
//  - detection at 1280x960 with max_detection_width_px = 640 vs the raw cascade at full size.
//  - CheckedFaceDetector (alt2 cross-checked by the LBP frontal cascade) vs FaceDetector (alt2).
//  - NeuralFaceDetector (BlazeFace short and full range, OpenCV dnn) vs FaceDetector (alt2), the
//    same frames (skipped when scripts/fetch-pose-model has not built the models).
//  - head_pose_multi_view on three cameras vs the three single-view head poses it starts from.
// OpenCV runs single-threaded (cv::setNumThreads(1)): times are one core's.
// The frames hold an FG-NET photo (a real face) when the data is present, else noise.
//   build-face/bench/bench_face_frontend --benchmark_min_time=0.2 --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "data_path.hpp"
#include "ratios.hpp"
#include "rigsense/face/checked_face_detector.hpp"
#include "rigsense/face/face_detector.hpp"
#include "rigsense/face/face_tracker.hpp"
#include "rigsense/face/head_pose_multi_view.hpp"
#include "rigsense/face/landmark_detector.hpp"
#include "rigsense/face/neural_face_detector.hpp"

namespace {
using namespace rigsense::face;

/// A grey frame of the given size with a face filling ~40 % of its height, and that face's box.
struct Frame {
  cv::Mat grey;
  cv::Rect box;
  Frame(int width, int height) {
    grey = cv::Mat(height, width, CV_8UC1, cv::Scalar(110));
    cv::Mat photo;
    if (const auto images = rigsense::testing::data_path("landmarks/fgnet/images/060A05.jpg")) {
      photo = cv::imread(images->string(), cv::IMREAD_GRAYSCALE);
    }
    if (photo.empty()) {
      photo = cv::Mat(500, 400, CV_8UC1);
      cv::randu(photo, 0, 255);
      cv::GaussianBlur(photo, photo, cv::Size(5, 5), 1.5);
    }
    const double scale = 0.8 * height / photo.rows;
    cv::resize(photo, photo, cv::Size(), scale, scale, cv::INTER_AREA);
    photo.copyTo(grey(cv::Rect((width - photo.cols) / 2, (height - photo.rows) / 2, photo.cols, photo.rows)));
    FaceDetector detector;
    const auto faces = detector.detect(grey);
    box = faces.empty()
              ? cv::Rect(width / 2 - height / 5, height / 2 - height / 5, 2 * height / 5, 2 * height / 5)
              : faces.front().box;
  }
};
const Frame& frame(int width) {
  static const Frame vga(640, 480), big(1280, 960);
  return width == 640 ? vga : big;
}

const SdmLandmarkDetector& sdm() {
  static const SdmLandmarkDetector detector = SdmLandmarkDetector::load(default_landmark_model_path());
  return detector;
}

void BM_SdmFit(benchmark::State& state) {
  const Frame& f = frame(640);
  for (auto _ : state) benchmark::DoNotOptimize(sdm().fit(f.grey, f.box));
}
BENCHMARK(BM_SdmFit)->Unit(benchmark::kMillisecond);

// The peer: as many cv::HOGDescriptor windows as SDM computes descriptors, on a canvas of the
// model's reference-frame size.
void BM_OpenCvHogSameDescriptors(benchmark::State& state) {
  const Frame& f = frame(640);
  const SdmModel& model = sdm().model();
  const cv::Rect canvas_box(f.box.x + f.box.width / 2 - model.canvas_px / 2,
                            f.box.y + f.box.height / 2 - model.canvas_px / 2, model.canvas_px,
                            model.canvas_px);
  const cv::Mat canvas = f.grey(canvas_box & cv::Rect(0, 0, f.grey.cols, f.grey.rows)).clone();
  cv::HOGDescriptor hog(cv::Size(32, 32), cv::Size(16, 16), cv::Size(8, 8), cv::Size(8, 8), 9);
  std::vector<cv::Point> locations;
  for (int i = 0; i < fgnet::num_points; ++i) {
    const int x = int(model.mean_shape_ref(i, 0)) - 16, y = int(model.mean_shape_ref(i, 1)) - 16;
    locations.emplace_back(std::clamp(x, 0, canvas.cols - 32), std::clamp(y, 0, canvas.rows - 32));
  }
  std::vector<float> descriptors;
  for (auto _ : state) {
    for (size_t stage = 0; stage < model.stages.size(); ++stage) {
      hog.compute(canvas, descriptors, cv::Size(8, 8), cv::Size(0, 0), locations);
      benchmark::DoNotOptimize(descriptors.data());
    }
  }
}
BENCHMARK(BM_OpenCvHogSameDescriptors)->Unit(benchmark::kMillisecond);

void BM_FaceDetector(benchmark::State& state) {
  const Frame& f = frame(int(state.range(0)));
  FaceDetector detector;
  for (auto _ : state) benchmark::DoNotOptimize(detector.detect(f.grey));
}
BENCHMARK(BM_FaceDetector)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond);

// alt2 cross-checked by the LBP frontal cascade (both run on every image) vs alt2 alone above.
void BM_CheckedFaceDetector(benchmark::State& state) {
  const Frame& f = frame(int(state.range(0)));
  CheckedFaceDetector detector;
  for (auto _ : state) benchmark::DoNotOptimize(detector.detect(f.grey));
}
BENCHMARK(BM_CheckedFaceDetector)->Arg(640)->Unit(benchmark::kMillisecond);

// BlazeFace on the same frames (range(1): 0 short range, 1 full range); the detector sees the
// frame letterboxed into 128 (192) pixels, so its cost hardly depends on the frame's size.
void BM_NeuralFaceDetector(benchmark::State& state) {
  const Frame& f = frame(int(state.range(0)));
  NeuralFaceDetectorOptions options;
  options.model = state.range(1) == 0 ? NeuralFaceModel::short_range : NeuralFaceModel::full_range;
  options.threads = 0;  // main() set one thread
  try {
    NeuralFaceDetector detector(options);
    if (detector.detect(f.grey).empty()) state.SkipWithError("no face detected");
    for (auto _ : state) benchmark::DoNotOptimize(detector.detect(f.grey));
  } catch (const rigsense::FileError& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_NeuralFaceDetector)
    ->Args({640, 0})
    ->Args({640, 1})
    ->Args({1280, 1})
    ->Unit(benchmark::kMillisecond);

// Head pose from three cameras around the head (the model projected with 1 px noise):
// head_pose_multi_view (three single-view poses, then the joint fit) vs the three single-view
// head_pose calls it starts from.
std::vector<HeadPoseView> three_views() {
  const FaceModel3D model = FaceModel3D::fgnet_generic();
  const Eigen::Vector3d head_m(0.0, 0.0, 2.0);
  const Eigen::Matrix3d world_from_head = rotation_from_euler(0.2, -0.1, 0.05);
  rigsense::geometry::Intrinsics<double> K;
  K.fx = K.fy = 600, K.cx = 320, K.cy = 240;
  cv::RNG rng(5);
  std::vector<HeadPoseView> views;
  for (const double azimuth_rad : {-0.7, 0.0, 0.7}) {
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(azimuth_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const rigsense::geometry::RigidTransform<double> world_from_camera(
        turn, head_m + turn * Eigen::Vector3d(0, 0, -1));
    Landmarks pixels(model.size(), 2);
    for (int i = 0; i < model.size(); ++i) {
      const Eigen::Vector3d x = world_from_camera.inverse() *
                                (world_from_head * model.points_in_head_m.row(i).transpose() + head_m);
      pixels(i, 0) = K.fx * x.x() / x.z() + K.cx + rng.gaussian(1.0);
      pixels(i, 1) = K.fy * x.y() / x.z() + K.cy + rng.gaussian(1.0);
    }
    views.push_back({pixels, K, world_from_camera});
  }
  return views;
}

void BM_HeadPoseMultiView3(benchmark::State& state) {
  const auto views = three_views();
  for (auto _ : state) benchmark::DoNotOptimize(head_pose_multi_view(views));
}
BENCHMARK(BM_HeadPoseMultiView3)->Unit(benchmark::kMicrosecond);

void BM_HeadPoseSingle3(benchmark::State& state) {
  const auto views = three_views();
  for (auto _ : state) {
    for (const auto& v : views) benchmark::DoNotOptimize(head_pose(v.landmarks, v.intrinsics));
  }
}
BENCHMARK(BM_HeadPoseSingle3)->Unit(benchmark::kMicrosecond);

void BM_RawCascade(benchmark::State& state) {
  const Frame& f = frame(int(state.range(0)));
  const FaceDetectorOptions options;
  cv::CascadeClassifier cascade(find_cascade(options.cascade));
  cv::Mat equalised;
  std::vector<cv::Rect> boxes;
  for (auto _ : state) {
    cv::equalizeHist(f.grey, equalised);
    cascade.detectMultiScale(equalised, boxes, options.scale_factor, options.min_neighbors, 0,
                             cv::Size(options.min_size_px, options.min_size_px));
    benchmark::DoNotOptimize(boxes.data());
  }
}
BENCHMARK(BM_RawCascade)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond);

// Detection then landmarks: the detection stage of the front end, one 640x480 camera.
void BM_DetectAndFit(benchmark::State& state) {
  const Frame& f = frame(640);
  FaceDetector detector;
  for (auto _ : state) {
    const auto faces = detector.detect(f.grey);
    if (!faces.empty()) benchmark::DoNotOptimize(sdm().fit(f.grey, faces.front().box));
  }
}
BENCHMARK(BM_DetectAndFit)->Unit(benchmark::kMillisecond);

// --- the detection and tracking stages (FaceTracker) -------------------------------------------

/// Two 640x480 frames of one camera: an FG-NET photo, then the same moved by (2, 1) px and
/// turned 0.4 deg (the tracker alternates between them: every update follows a real motion).
struct CameraFrames {
  cv::Mat frames[2];
  explicit CameraFrames(const char* photo_name) {
    cv::Mat canvas(480, 640, CV_8UC1, cv::Scalar(110)), photo;
    if (const auto path = rigsense::testing::data_path(std::string("landmarks/fgnet/images/") + photo_name)) {
      photo = cv::imread(path->string(), cv::IMREAD_GRAYSCALE);
    }
    if (photo.empty()) {
      photo = cv::Mat(500, 400, CV_8UC1);
      cv::randu(photo, 0, 255);
      cv::GaussianBlur(photo, photo, cv::Size(5, 5), 1.5);
    }
    const double scale = 0.8 * 480 / photo.rows;
    cv::resize(photo, photo, cv::Size(), scale, scale, cv::INTER_AREA);
    photo.copyTo(canvas(cv::Rect((640 - photo.cols) / 2, (480 - photo.rows) / 2, photo.cols, photo.rows)));
    frames[0] = canvas;
    cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(320, 240), 0.4, 1.0);
    M.at<double>(0, 2) += 2.0;
    M.at<double>(1, 2) += 1.0;
    cv::warpAffine(canvas, frames[1], M, canvas.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                   cv::Scalar(110));
  }
};
const std::vector<CameraFrames>& three_cameras() {
  static const std::vector<CameraFrames> cameras = {CameraFrames("060A05.jpg"), CameraFrames("055A06.jpg"),
                                                    CameraFrames("062A18.jpg")};
  return cameras;
}

/// One FaceTracker per camera; detect_every 1 (the detection stage) or never (tracking).
void run_stage(benchmark::State& state, FaceTrackerStage wanted) {
  const auto& cameras = three_cameras();
  FaceTrackerOptions options;
  options.detect_every = wanted == FaceTrackerStage::detection ? 1 : 1 << 30;
  options.min_confidence = 0;  // the benchmark times the stage, not the fall-back
  auto model = std::make_shared<const SdmLandmarkDetector>(sdm());
  std::vector<FaceTracker> trackers;
  for (size_t c = 0; c < cameras.size(); ++c) {
    trackers.emplace_back(options, model);
    if (!trackers.back().update(cameras[c].frames[0]).has_face()) {
      state.SkipWithError("no face detected in a benchmark frame");
      return;
    }
  }
  size_t frame = 1;
  double stage_ms = 0;
  for (auto _ : state) {
    for (size_t c = 0; c < cameras.size(); ++c) {
      const FaceTrackerResult r = trackers[c].update(cameras[c].frames[frame]);
      if (r.stage != wanted) {
        state.SkipWithError("the tracker ran another stage than the one timed");
        return;
      }
      stage_ms += r.time_ms;
    }
    frame = 1 - frame;
  }
  state.counters["stage_ms_per_set"] = benchmark::Counter(stage_ms / double(state.iterations()));
}

void BM_TrackingStage3x640(benchmark::State& state) { run_stage(state, FaceTrackerStage::tracking); }
BENCHMARK(BM_TrackingStage3x640)->Unit(benchmark::kMillisecond);

void BM_DetectionStage3x640(benchmark::State& state) { run_stage(state, FaceTrackerStage::detection); }
BENCHMARK(BM_DetectionStage3x640)->Unit(benchmark::kMillisecond);

// FaceDetector with the cascade on a 640-wide copy, on the 1280x960 frame; range(1) is
// min_size_px in cascade pixels (30, the default: faces of 60 px and up in the 1280x960 frame;
// 15: down to the cascade's 20 px window, 40 px faces, the cost of keeping 30 input pixels).
void BM_FaceDetectorMaxWidth640(benchmark::State& state) {
  const Frame& f = frame(int(state.range(0)));
  FaceDetectorOptions options;
  options.max_detection_width_px = 640;
  options.min_size_px = int(state.range(1));
  FaceDetector detector(options);
  if (detector.detect(f.grey).empty()) state.SkipWithError("no face detected");
  for (auto _ : state) benchmark::DoNotOptimize(detector.detect(f.grey));
}
BENCHMARK(BM_FaceDetectorMaxWidth640)->Args({1280, 30})->Args({1280, 15})->Unit(benchmark::kMillisecond);

// The whole detection stage at 1280x960 as FaceTracker runs it (downscaled cascade + SDM fit).
void BM_DetectionStage1280(benchmark::State& state) {
  const Frame& f = frame(1280);
  FaceTrackerOptions options;
  options.detect_every = 1;
  FaceTracker tracker(options, std::make_shared<const SdmLandmarkDetector>(sdm()));
  for (auto _ : state) {
    if (tracker.update(f.grey).stage != FaceTrackerStage::detection) {
      state.SkipWithError("no face detected");
      return;
    }
  }
}
BENCHMARK(BM_DetectionStage1280)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // One core: OpenCV's parallel_for would otherwise spread the cascade over threads that the
  // CPU time of the benchmark thread does not count.
  cv::setNumThreads(1);
  return rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_SdmFit", "BM_OpenCvHogSameDescriptors", 0,
        "SDM fit vs cv::HOGDescriptor on as many 32x32 windows (stages x 68)"},
       {"BM_FaceDetector/640", "BM_RawCascade/640", 0, "FaceDetector (with scores) vs raw cascade, 640x480"},
       {"BM_CheckedFaceDetector/640", "BM_FaceDetector/640", 0,
        "CheckedFaceDetector (alt2 + LBP cross-check) vs FaceDetector (alt2), 640x480"},
       {"BM_NeuralFaceDetector/640/0", "BM_FaceDetector/640", 0,
        "NeuralFaceDetector (BlazeFace short range) vs FaceDetector (alt2), 640x480"},
       {"BM_NeuralFaceDetector/640/1", "BM_FaceDetector/640", 0,
        "NeuralFaceDetector (BlazeFace full range) vs FaceDetector (alt2), 640x480"},
       {"BM_NeuralFaceDetector/1280/1", "BM_FaceDetector/1280", 0,
        "NeuralFaceDetector (BlazeFace full range) vs FaceDetector (alt2), 1280x960"},
       {"BM_HeadPoseMultiView3", "BM_HeadPoseSingle3", 0,
        "head_pose_multi_view on three cameras vs the three single-view head poses it starts from"},
       {"BM_FaceDetector/1280", "BM_RawCascade/1280", 0,
        "FaceDetector (with scores) vs raw cascade, 1280x960"},
       {"BM_TrackingStage3x640", "BM_DetectionStage3x640", 0,
        "tracking vs detection stage, three 640x480 cameras (goal: tracking < 10 ms)"},
       {"BM_FaceDetectorMaxWidth640/1280/30", "BM_RawCascade/1280", 0,
        "FaceDetector, cascade at 640 wide vs raw cascade at 1280x960"},
       {"BM_DetectionStage1280", "BM_RawCascade/1280", 0,
        "detection stage (640-wide cascade + SDM fit) vs raw cascade, 1280x960 (goal: < 60 ms)"}});
}
