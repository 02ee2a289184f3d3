// LBP recognition speed (issue 7), peers in the same run:
//  - u2 8x8 histogram of a 128x128 face vs scikit-image's local_binary_pattern(..., 'nri_uniform')
//    plus per-cell np.bincount, timed by /usr/bin/python3 from inside this binary (manual time);
//  - predicting one face (descriptor + classifier) vs OpenCV's LBPHFaceRecognizer on a 360-face
//    gallery (AT&T/ORL folds 1-9 when ../shared/data is present, else synthetic faces).
#include <opencv2/face.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include "data_path.hpp"
#include "ratios.hpp"
#include "rigsense/face/face_recognizer.hpp"
#include "rigsense/face/lbp_histogram.hpp"

namespace {
using namespace rigsense::face;

cv::Mat random_face(int rows, int cols, unsigned seed) {
  // Smooth random texture (blurred noise) so LBP codes look like a face's, not like white noise.
  cv::Mat noise(rows, cols, CV_8U), face;
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, face, cv::Size(5, 5), 1.2);
  cv::normalize(face, face, 0, 255, cv::NORM_MINMAX);
  return face;
}

struct Gallery {
  std::vector<cv::Mat> images;
  std::vector<int> labels;
  cv::Mat probe;
  bool real = false;
};

const Gallery& gallery() {
  static const Gallery g = [] {
    Gallery out;
    const auto root = rigsense::testing::data_path("faces/att_faces");
    for (int s = 1; s <= 40; ++s) {
      for (int k = 1; k <= 9; ++k) {
        cv::Mat image;
        if (root)
          image = cv::imread((*root / ("s" + std::to_string(s)) / (std::to_string(k) + ".pgm")).string(),
                             cv::IMREAD_GRAYSCALE);
        if (image.empty()) image = random_face(112, 92, unsigned(s * 100 + k));
        out.images.push_back(image);
        out.labels.push_back(s);
      }
    }
    if (root) out.probe = cv::imread((*root / "s7" / "10.pgm").string(), cv::IMREAD_GRAYSCALE);
    out.real = !out.probe.empty();
    if (out.probe.empty()) out.probe = random_face(112, 92, 7);
    return out;
  }();
  return g;
}

void BM_LbpU2Histogram128_ours(benchmark::State& state) {
  const cv::Mat face = random_face(128, 128, 1);
  const LbpHistogramOptions options;  // u2, P = 8, R = 1, 8x8 cells, l1
  std::vector<float> histogram(size_t(options.length()));
  for (auto _ : state) {
    lbp_histogram(cv::Mat_<uint8_t>(face), options, histogram.data());
    benchmark::DoNotOptimize(histogram.data());
  }
}
BENCHMARK(BM_LbpU2Histogram128_ours);

/// Median CPU seconds per call of scikit-image nri_uniform + histogramming (time.process_time in
/// the child), or < 0 without python / scikit-image.
double scikit_image_seconds() {
  static const double seconds = [] {
    const char* script =
        "/usr/bin/python3 -c \""
        "import numpy as np, timeit\n"
        "from skimage.feature import local_binary_pattern as lbp\n"
        "img = np.random.default_rng(1).integers(0, 256, (128, 128)).astype(np.uint8)\n"
        "def f():\n"
        "    c = lbp(img, 8, 1, 'nri_uniform').astype(np.intp)\n"
        "    return np.concatenate([np.bincount(c[a*16:(a+1)*16, b*16:(b+1)*16].ravel(), minlength=59) / "
        "256.0"
        " for a in range(8) for b in range(8)])\n"
        "import time\n"
        "t = timeit.repeat(f, number=20, repeat=7, timer=time.process_time)\n"
        "print(sorted(t)[3] / 20)\n"
        "\" 2>/dev/null";
    FILE* pipe = popen(script, "r");
    if (!pipe) return -1.0;
    double value = -1;
    if (std::fscanf(pipe, "%lf", &value) != 1) value = -1;
    pclose(pipe);
    return value;
  }();
  return seconds;
}

void BM_LbpU2Histogram128_skimage(benchmark::State& state) {
  const double seconds = scikit_image_seconds();
  if (seconds <= 0) {
    state.SkipWithError("/usr/bin/python3 with scikit-image not available");
    return;
  }
  for (auto _ : state) state.SetIterationTime(seconds);
}
BENCHMARK(BM_LbpU2Histogram128_skimage)->UseManualTime()->Iterations(1);

void BM_PredictOneFace_ours_svm(benchmark::State& state) {
  FaceRecognizerOptions options = identity_recognizer_options();
  options.input = FaceInput::cropped;
  options.resize_cropped = false;
  static FaceRecognizer recognizer(options);
  if (!recognizer.trained()) recognizer.train(gallery().images, gallery().labels);
  for (auto _ : state) benchmark::DoNotOptimize(recognizer.predict(gallery().probe).label);
  state.SetLabel(gallery().real ? "AT&T 360-face gallery" : "synthetic 360-face gallery");
}
BENCHMARK(BM_PredictOneFace_ours_svm);

void BM_PredictOneFace_ours_knn(benchmark::State& state) {
  FaceRecognizerOptions options = identity_recognizer_options();
  options.input = FaceInput::cropped;
  options.resize_cropped = false;
  options.classifier = ClassifierKind::knn;
  static FaceRecognizer recognizer(options);
  if (!recognizer.trained()) recognizer.train(gallery().images, gallery().labels);
  for (auto _ : state) benchmark::DoNotOptimize(recognizer.predict(gallery().probe).label);
}
BENCHMARK(BM_PredictOneFace_ours_knn);

void BM_PredictOneFace_opencv_lbph(benchmark::State& state) {
  static cv::Ptr<cv::face::LBPHFaceRecognizer> lbph;
  if (!lbph) {
    lbph = cv::face::LBPHFaceRecognizer::create(1, 8, 8, 8);
    lbph->train(gallery().images, gallery().labels);
  }
  for (auto _ : state) benchmark::DoNotOptimize(lbph->predict(gallery().probe));
}
BENCHMARK(BM_PredictOneFace_opencv_lbph);

}  // namespace

/// CPU seconds per call of ours, measured like the child measures scikit-image (process CPU
/// time, median of 7 repeats of 200 calls), so the ratio compares like with like.
double ours_histogram_cpu_seconds() {
  const cv::Mat face = random_face(128, 128, 1);
  const LbpHistogramOptions options;
  std::vector<float> histogram(size_t(options.length()));
  std::vector<double> repeats;
  for (int repeat = 0; repeat < 7; ++repeat) {
    const std::clock_t start = std::clock();
    for (int i = 0; i < 200; ++i) lbp_histogram(cv::Mat_<uint8_t>(face), options, histogram.data());
    repeats.push_back(double(std::clock() - start) / CLOCKS_PER_SEC / 200);
  }
  std::sort(repeats.begin(), repeats.end());
  return repeats[3];
}

int main(int argc, char** argv) {
  // The scikit-image peer runs in a child process, whose CPU time Google Benchmark does not see:
  // its ratio is printed here from process CPU times measured the same way on both sides.
  const int status =
      rigsense::bench::run_with_ratios(argc, argv,
                                       {{"BM_PredictOneFace_ours_svm", "BM_PredictOneFace_opencv_lbph", 0.1,
                                         "one face, 360-face gallery (issue 7: >= 10x faster)"},
                                        {"BM_PredictOneFace_ours_knn", "BM_PredictOneFace_opencv_lbph", 0,
                                         "kNN chi2 on u2, for information"}});
  const double peer = scikit_image_seconds();
  if (status == 0 && peer > 0) {
    const double ours = ours_histogram_cpu_seconds();
    const double value = ours / peer;
    std::printf(
        "%-52s / %-38s %9.3f  <= 0.10 %s u2 8x8 histogram 128x128, ours %.1f us, scikit-image %.1f us (issue "
        "7: >= 10x faster)\n",
        "lbp_histogram u2 8x8 (process CPU)", "skimage nri_uniform + bincount", value,
        value <= 0.1 ? "met" : "NOT MET", ours * 1e6, peer * 1e6);
  }
  return status;
}
