// Face front end speed (issue 4): SDM landmark fitting per face, and face detection on 640x480
// and 1280x960 frames.
//  - SDM fit (the committed model: 5 stages x 68 points) vs OpenCV's cv::HOGDescriptor computing
//    the same number of local descriptors (stages x 68 = 5 x 68, 32x32 px windows: 3x3 blocks of 2x2 cells x
//    9 bins, the classic Dalal-Triggs layout) on the same reference-frame canvas. OpenCV's trained landmark
//    models (FacemarkLBF / Kazemi) need a model download, so the peer is the feature cost SDM's regression is
//    built on: a ratio near 1 says fitting costs about its HOG features.
//  - rigsense::face::FaceDetector (level weights, equalised grey) vs a raw cv::CascadeClassifier
//    detectMultiScale with the same cascade and settings (the score costs the difference).
// OpenCV runs single-threaded (cv::setNumThreads(1)): times are one core's.
// The frames hold an FG-NET photo (a real face) when the data is present, else noise.
//   build-face/bench/bench_face_frontend --benchmark_min_time=0.2 --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "data_path.hpp"
#include "ratios.hpp"
#include "rigsense/face/face_detector.hpp"
#include "rigsense/face/landmark_detector.hpp"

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
       {"BM_FaceDetector/1280", "BM_RawCascade/1280", 0,
        "FaceDetector (with scores) vs raw cascade, 1280x960"}});
}
