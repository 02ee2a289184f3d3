// rigsense-extract's speed (issue 28): face::FaceExtractor in video mode (FaceTracker: detection
// every 10th frame, KLT + SDM tracking between; head pose; IDO + refiner on both eyes; gaze) on a
// video with one face, each frame decoded from the file as the tool does, at 640x480 (goal: >= 30
// frames/s on the 2-core machine) and 1280x960. The peer is decoding alone (what reading the video
// costs before any face work). Photo mode (CheckedFaceDetector + SDM fit on every frame) beside it.
// The video: an FG-NET photograph (a real face; noise without the data) on a textured background,
// moving 2 px per frame back and forth, written to a temporary MJPG file.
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
#include <string>

#include "data_path.hpp"
#include "ratios.hpp"
#include "rigsense/face/face_extractor.hpp"

namespace {
using namespace rigsense::face;
namespace fs = std::filesystem;

constexpr int kFrames = 90;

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
  const std::string path = (fs::temp_directory_path() / ("bench_face_extract_" + std::to_string(getpid()) +
                                                         "_" + std::to_string(width) + ".avi"))
                               .string();
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(width, height));
  if (!writer.isOpened()) throw std::runtime_error(path + ": cannot write the benchmark's video");
  for (int i = 0; i < kFrames; ++i) {
    cv::Mat frame = background.clone();
    const int shift = int(std::lround(2.0 * (i < kFrames / 2 ? i : kFrames - i))) * width / 640;
    const int x = (width - photo.cols) / 3 + shift, y = (height - photo.rows) / 2;
    photo.copyTo(frame(cv::Rect(x, y, photo.cols, photo.rows)));
    writer.write(frame);
  }
  writer.release();
  return files[width] = path;
}

/// The next frame of the video, rewinding at its end (the rewind is not timed).
bool next_frame(benchmark::State& state, cv::VideoCapture& capture, cv::Mat& frame, int width) {
  if (capture.read(frame)) return true;
  state.PauseTiming();
  capture.open(video(width));
  const bool ok = capture.read(frame);
  state.ResumeTiming();
  return ok;
}

void BM_Decode(benchmark::State& state) {
  const int width = int(state.range(0));
  cv::VideoCapture capture(video(width));
  cv::Mat frame;
  for (auto _ : state) {
    if (!next_frame(state, capture, frame, width)) {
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
    if (!next_frame(state, capture, frame, width)) {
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

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const int status = rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_ExtractVideo/640", "BM_Decode/640", 0, "extract (decode + face chain) vs decode alone, 640x480"},
       {"BM_ExtractVideo/1280", "BM_Decode/1280", 0,
        "extract (decode + face chain) vs decode alone, 1280x960"},
       {"BM_ExtractPhotos/640", "BM_ExtractVideo/640", 0,
        "photo mode (detect every frame) vs video mode, 640x480"}});
  std::error_code error;
  for (const int width : {640, 1280}) {
    fs::remove(fs::temp_directory_path() /
                   ("bench_face_extract_" + std::to_string(getpid()) + "_" + std::to_string(width) + ".avi"),
               error);
  }
  return status;
}
