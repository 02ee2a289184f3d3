// rigsense-extract's speed (issue 28): face::FaceExtractor in video mode (FaceTracker: detection
// every 10th frame, KLT + SDM tracking between; head pose; IDO + refiner on both eyes; gaze) on a
// video with one face, each frame decoded from the file as the tool does, at 640x480 (goal: >= 30
// frames/s on the 2-core machine) and 1280x960. The peer is decoding alone (what reading the video
// costs before any face work). Photo mode (CheckedFaceDetector + SDM fit on every frame) beside it.
// The video: an FG-NET photograph (a real face; noise without the data) on a textured background,
// moving 2 px per frame back and forth, written to a temporary MJPG file.
// --body (BM_ExtractVideoBody): the same face chain plus body::PoseEstimator::track (BlazePose full,
// what rigsense-extract --body runs on each video frame) on a 640x480 video of a real photograph of
// a person (../shared/data/people/coco/000000000785.jpg, a skier, 640x425 scaled to 500x332 on a
// grey ground, moving 2 px a frame); BM_ExtractVideoPeople is the face chain alone on it (the
// peer: without --body), BM_BodyTrack the estimator alone.
// OpenCV runs single-threaded (cv::setNumThreads(1)): times are one core's.
//   build/bench/bench_face_extract --benchmark_min_time=2 --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "data_path.hpp"
#include "ratios.hpp"
#include "rigsense/body/pose_estimator.hpp"
#include "rigsense/face/face_extractor.hpp"

namespace {
using namespace rigsense::face;
namespace fs = std::filesystem;

constexpr int kFrames = 90;

/// `photo` moved 2 px a frame (scaled with the width) back and forth on `background`, as an MJPG file.
std::string write_video(const cv::Mat& photo, const cv::Mat& background, const std::string& name) {
  const int width = background.cols;
  const std::string path =
      (fs::temp_directory_path() / ("bench_face_extract_" + std::to_string(getpid()) + "_" + name + ".avi"))
          .string();
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, background.size());
  if (!writer.isOpened()) throw std::runtime_error(path + ": cannot write the benchmark's video");
  for (int i = 0; i < kFrames; ++i) {
    cv::Mat frame = background.clone();
    const int shift = int(std::lround(2.0 * (i < kFrames / 2 ? i : kFrames - i))) * width / 640;
    const int x = (width - photo.cols) / 3 + shift, y = (background.rows - photo.rows) / 2;
    photo.copyTo(frame(cv::Rect(x, y, photo.cols, photo.rows)));
    writer.write(frame);
  }
  writer.release();
  return path;
}

/// The video file of one size (written once per process).
const std::string& video(int width) {
  static std::map<int, std::string> files;
  auto it = files.find(width);
  if (it != files.end()) return it->second;
  const int height = width * 3 / 4;
  cv::Mat photo;
  if (const auto image = rigsense::testing::data_path("landmarks/fgnet/images/051A00.jpg")) {
    photo = cv::imread(image->string(), cv::IMREAD_COLOR);
  }
  if (photo.empty()) {
    photo = cv::Mat(500, 400, CV_8UC3);
    cv::randu(photo, 0, 255);
    cv::GaussianBlur(photo, photo, cv::Size(5, 5), 1.5);
  }
  const double scale = 0.45 * height / photo.rows;
  cv::resize(photo, photo, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat background(height, width, CV_8UC3);
  cv::randu(background, 0, 255);
  cv::GaussianBlur(background, background, cv::Size(0, 0), width / 40.0);
  return files[width] = write_video(photo, background, std::to_string(width));
}

/// The people video (640x480), or "" when the photograph is absent.
const std::string& people_video() {
  static const std::string path = [] {
    const auto image = rigsense::testing::data_path("people/coco/000000000785.jpg");
    cv::Mat photo = image ? cv::imread(image->string(), cv::IMREAD_COLOR) : cv::Mat();
    if (photo.empty()) return std::string();
    cv::resize(photo, photo, cv::Size(500, photo.rows * 500 / photo.cols), 0, 0, cv::INTER_AREA);
    return write_video(photo, cv::Mat(480, 640, CV_8UC3, cv::Scalar(110, 110, 110)), "people");
  }();
  return path;
}

/// The next frame of the video, rewinding at its end (the rewind is not timed).
bool next_frame(benchmark::State& state, cv::VideoCapture& capture, cv::Mat& frame, const std::string& file) {
  if (capture.read(frame)) return true;
  state.PauseTiming();
  capture.open(file);
  const bool ok = capture.read(frame);
  state.ResumeTiming();
  return ok;
}

void BM_Decode(benchmark::State& state) {
  const int width = int(state.range(0));
  cv::VideoCapture capture(video(width));
  cv::Mat frame;
  for (auto _ : state) {
    if (!next_frame(state, capture, frame, video(width))) {
      state.SkipWithError("cannot read the video");
      break;
    }
    benchmark::DoNotOptimize(frame.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Decode)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond);

void run_extract(benchmark::State& state, ExtractionMode mode) {
  const int width = int(state.range(0));
  FaceExtractorOptions options;
  options.mode = mode;
  FaceExtractor extractor(options);
  cv::VideoCapture capture(video(width));
  cv::Mat frame;
  long long with_face = 0;
  for (auto _ : state) {
    if (!next_frame(state, capture, frame, video(width))) {
      state.SkipWithError("cannot read the video");
      break;
    }
    const auto faces = extractor.process(frame);
    with_face += faces.front().success;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["with_face"] = double(with_face) / double(std::max<long long>(1, state.iterations()));
}

void BM_ExtractVideo(benchmark::State& state) { run_extract(state, ExtractionMode::video); }
BENCHMARK(BM_ExtractVideo)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond);

void BM_ExtractPhotos(benchmark::State& state) { run_extract(state, ExtractionMode::photos); }
BENCHMARK(BM_ExtractPhotos)->Arg(640)->Unit(benchmark::kMillisecond);

/// The people video: the face chain (when `faces`) and PoseEstimator::track (when `bodies`) on each frame.
void run_people(benchmark::State& state, bool faces, bool bodies) {
  const std::string& file = people_video();
  if (file.empty()) {
    state.SkipWithError("real data absent: people/coco/000000000785.jpg");
    return;
  }
  std::optional<FaceExtractor> extractor;
  if (faces) extractor.emplace();
  std::optional<rigsense::body::PoseEstimator> estimator;
  if (bodies) {
    rigsense::body::PoseEstimatorOptions options;
    options.threads = 0;           // as rigsense-extract (src/apps/extract/bodies.cpp); main() set one thread
    options.detection_passes = 2;  // as rigsense-extract
    try {
      estimator.emplace(options);
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());  // the pose models are not fetched (scripts/fetch-pose-model)
      return;
    }
  }
  cv::VideoCapture capture(file);
  cv::Mat frame;
  long long with_face = 0, people = 0;
  for (auto _ : state) {
    if (!next_frame(state, capture, frame, file)) {
      state.SkipWithError("cannot read the video");
      break;
    }
    if (extractor) with_face += extractor->process(frame).front().success;
    if (estimator) people += (long long)estimator->track(frame).size();
  }
  const double n = double(std::max<long long>(1, state.iterations()));
  state.counters["frames_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  if (faces) state.counters["with_face"] = double(with_face) / n;
  if (bodies) state.counters["people"] = double(people) / n;
}

void BM_ExtractVideoBody(benchmark::State& state) { run_people(state, true, true); }
BENCHMARK(BM_ExtractVideoBody)->Arg(640)->Unit(benchmark::kMillisecond);

void BM_ExtractVideoPeople(benchmark::State& state) { run_people(state, true, false); }  // without --body
BENCHMARK(BM_ExtractVideoPeople)->Arg(640)->Unit(benchmark::kMillisecond);

void BM_BodyTrack(benchmark::State& state) { run_people(state, false, true); }
BENCHMARK(BM_BodyTrack)->Arg(640)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const int status = rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_ExtractVideo/640", "BM_Decode/640", 0, "extract (decode + face chain) vs decode alone, 640x480"},
       {"BM_ExtractVideo/1280", "BM_Decode/1280", 0,
        "extract (decode + face chain) vs decode alone, 1280x960"},
       {"BM_ExtractPhotos/640", "BM_ExtractVideo/640", 0,
        "photo mode (detect every frame) vs video mode, 640x480"},
       {"BM_ExtractVideoBody/640", "BM_ExtractVideoPeople/640", 0,
        "--body (face chain + PoseEstimator::track) vs the face chain alone, people video 640x480"}});
  std::error_code error;
  for (const std::string name : {"640", "1280", "people"}) {
    fs::remove(
        fs::temp_directory_path() / ("bench_face_extract_" + std::to_string(getpid()) + "_" + name + ".avi"),
        error);
  }
  return status;
}
