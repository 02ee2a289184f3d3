// The face front end against dlib (issue 28), the peer users of this field know: Debian's
// libdlib-dev (the HOG frontal face detector, Dalal-Triggs HOG + a linear SVM over a pyramid) and
// libdlib-data (shape_predictor_68_face_landmarks.dat: the iBUG 300-W 68-point ensemble of
// regression trees, Kazemi and Sullivan 2014; research use only). dlib is optional: without it
// this program says so and does nothing (scripts/setup does not install it; `apt-get install
// libdlib-dev libdlib-data`, then reconfigure).
//  - Speed, one core, the same frames: dlib's HOG detector vs FaceDetector (alt2) and
//    NeuralFaceDetector (BlazeFace short range) on the bench's 640x480 frame (an FG-NET photograph
//    on a grey canvas); dlib's shape predictor vs the SDM fit in the same face.
//  - Accuracy, the same photographs (--fgnet_table, default on; 0 skips it): on FG-NET's 790
//    photographs the faces each detector finds (a box holding both true pupils), and on the 174 of
//    subjects 051-066 (unseen by the SDM model and the pupil refiner) the eye centres: dlib's as
//    the mean of its six eye-contour points (HOG face, then the shape predictor) against
//    rigsense's chain (FaceExtractor in photo mode: faces, SDM, IDO + pupil refiner), e = the
//    worse eye's error / true pupil distance, a photograph without a face a failure; and dlib's eye
//    corners as the start of rigsense's IDO + pupil refiner.
//   build/bench/bench_face_dlib --benchmark_min_time=0.2 --benchmark_repetitions=3 [--fgnet_table=0]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "data_path.hpp"
#include "fgnet_eyes.hpp"
#include "ratios.hpp"

#if RIGSENSE_HAVE_DLIB
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rigsense/face/eye_centre.hpp"
#include "rigsense/face/eye_region.hpp"
#include "rigsense/face/face_detector.hpp"
#include "rigsense/face/face_extractor.hpp"
#include "rigsense/face/landmark_detector.hpp"
#include "rigsense/face/neural_face_detector.hpp"
#include "rigsense/face/pupil_refiner.hpp"

namespace {
using namespace rigsense::face;
constexpr const char* kShapePredictor = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

/// The bench frame: FG-NET 060A05 on a 640x480 grey canvas (face about 40 % of the height).
const cv::Mat& frame() {
  static const cv::Mat grey = [] {
    cv::Mat canvas(480, 640, CV_8UC1, cv::Scalar(110));
    const auto path = rigsense::testing::data_path("landmarks/fgnet/images/060A05.jpg");
    if (!path) return canvas;
    cv::Mat photo = cv::imread(path->string(), cv::IMREAD_GRAYSCALE);
    const double s = 0.95 * std::min(double(canvas.rows) / photo.rows, double(canvas.cols) / photo.cols);
    cv::resize(photo, photo, cv::Size(), s, s, cv::INTER_AREA);
    photo.copyTo(canvas(
        cv::Rect((canvas.cols - photo.cols) / 2, (canvas.rows - photo.rows) / 2, photo.cols, photo.rows)));
    return canvas;
  }();
  return grey;
}

dlib::frontal_face_detector& dlib_detector() {
  static dlib::frontal_face_detector d = dlib::get_frontal_face_detector();
  return d;
}

const dlib::shape_predictor& dlib_shapes() {
  static const dlib::shape_predictor sp = [] {
    dlib::shape_predictor p;
    dlib::deserialize(kShapePredictor) >> p;
    return p;
  }();
  return sp;
}

void BM_DlibHogDetector(benchmark::State& state) {
  const dlib::cv_image<unsigned char> image(frame());
  if (dlib_detector()(image).empty()) state.SkipWithError("dlib found no face in the bench frame");
  for (auto _ : state) benchmark::DoNotOptimize(dlib_detector()(image));
}
BENCHMARK(BM_DlibHogDetector)->Unit(benchmark::kMillisecond);

void BM_FaceDetectorAlt2(benchmark::State& state) {
  FaceDetector detector;
  for (auto _ : state) benchmark::DoNotOptimize(detector.detect(frame()));
}
BENCHMARK(BM_FaceDetectorAlt2)->Unit(benchmark::kMillisecond);

void BM_NeuralFaceDetectorShort(benchmark::State& state) {
  NeuralFaceDetectorOptions options;
  options.threads = 0;
  try {
    NeuralFaceDetector detector(options);
    for (auto _ : state) benchmark::DoNotOptimize(detector.detect(frame()));
  } catch (const rigsense::FileError& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_NeuralFaceDetectorShort)->Unit(benchmark::kMillisecond);

void BM_DlibShapePredictor(benchmark::State& state) {
  const dlib::cv_image<unsigned char> image(frame());
  const auto faces = dlib_detector()(image);
  if (faces.empty()) return state.SkipWithError("no face");
  for (auto _ : state) benchmark::DoNotOptimize(dlib_shapes()(image, faces[0]));
}
BENCHMARK(BM_DlibShapePredictor)->Unit(benchmark::kMicrosecond);

void BM_SdmFit(benchmark::State& state) {
  FaceDetector detector;
  const auto faces = detector.detect(frame());
  if (faces.empty()) return state.SkipWithError("no face");
  const SdmLandmarkDetector sdm = SdmLandmarkDetector::load(default_landmark_model_path());
  for (auto _ : state) benchmark::DoNotOptimize(sdm.fit(frame(), faces[0].box));
}
BENCHMARK(BM_SdmFit)->Unit(benchmark::kMicrosecond);

bool holds(const cv::Rect2d& box, const cv::Point2d& p) {
  return p.x >= box.x && p.x <= box.x + box.width && p.y >= box.y && p.y <= box.y + box.height;
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void fgnet_table() {
  const auto csv = rigsense::testing::data_path("landmarks/fgnet/eyes.csv");
  if (!csv) {
    std::printf("FG-NET absent (RIGSENSE_DATA): no accuracy table\n");
    return;
  }
  const auto dir = csv->parent_path() / "images";
  const auto rows = rigsense::testing::read_fgnet_eyes(csv->string());
  // Detection on all photographs: dlib HOG (no upsampling, its default call), the largest first.
  int found = 0, first_right = 0, other = 0;
  std::vector<double> ms;
  // Eyes on 051-066: dlib's six-point means against the chain with each photo detector.
  FaceExtractorOptions cascades, neural;
  cascades.mode = neural.mode = ExtractionMode::photos;
  neural.photo_detector = PhotoFaceDetector::neural;
  FaceExtractor chain_cascades(cascades), chain_neural(neural);
  std::vector<double> e_dlib, e_dlib_ido, e_cascades, e_neural, ms_dlib_chain;
  const PupilRefiner refiner = PupilRefiner::load(default_pupil_refiner_path());
  auto eye_error = [](const cv::Point2d& a, const cv::Point2d& b, const rigsense::testing::FgnetEyes& r) {
    const double iod = cv::norm(r.pupil_b - r.pupil_a);
    return std::max(cv::norm(a - r.pupil_a), cv::norm(b - r.pupil_b)) / iod;
  };
  for (const rigsense::testing::FgnetEyes& r : rows) {
    const cv::Mat grey = cv::imread((dir / r.image).string(), cv::IMREAD_GRAYSCALE);
    const dlib::cv_image<unsigned char> image(grey);
    const auto start = std::chrono::steady_clock::now();
    std::vector<dlib::rectangle> faces = dlib_detector()(image);
    ms.push_back(ms_since(start));
    std::stable_sort(faces.begin(), faces.end(),
                     [](const dlib::rectangle& a, const dlib::rectangle& b) { return a.area() > b.area(); });
    bool any = false;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const dlib::rectangle& f = faces[i];
      const cv::Rect2d box(f.left(), f.top(), f.width(), f.height());
      const bool right = holds(box, r.pupil_a) && holds(box, r.pupil_b);
      any |= right;
      if (i == 0) first_right += right;
      other += !right;
    }
    found += any;
    if (std::stoi(r.image.substr(0, 3)) < 51) continue;
    double e = INFINITY;
    if (!faces.empty()) {
      const auto t = std::chrono::steady_clock::now();
      const dlib::full_object_detection shape = dlib_shapes()(image, faces[0]);
      ms_dlib_chain.push_back(ms_since(t) + ms.back());
      cv::Point2d eye[2];
      for (int side = 0; side < 2; ++side) {
        for (int k = 0; k < 6; ++k) {
          const auto p = shape.part(unsigned(36 + 6 * side + k));
          eye[side] += cv::Point2d(p.x(), p.y()) / 6.0;
        }
      }
      if (eye[0].x > eye[1].x) std::swap(eye[0], eye[1]);  // a: the image's left eye
      e = eye_error(eye[0], eye[1], r);
      // dlib's eye corners as the coarse landmarks of the IDO + refiner (iBUG: 36 / 39 the
      // image-left eye's outer / inner corner, 45 / 42 the other's).
      auto at = [&](int i) { return cv::Point2d(shape.part(unsigned(i)).x(), shape.part(unsigned(i)).y()); };
      const std::pair<cv::Point2d, cv::Point2d> corners[2] = {{at(36), at(39)}, {at(45), at(42)}};
      cv::Point2d centre[2];
      bool ok = true;
      for (int side = 0; side < 2 && ok; ++side) {
        try {
          const auto c =
              locate_eye_centre(grey, eye_region_from_corners(corners[side].first, corners[side].second));
          ok = c.success;
          if (ok) centre[side] = refiner.refine(grey, corners[side].first, corners[side].second, c.centre_px);
        } catch (const rigsense::InvalidArgument&) {
          ok = false;
        }
      }
      e_dlib_ido.push_back(ok ? eye_error(centre[0], centre[1], r) : INFINITY);
    } else {
      e_dlib_ido.push_back(INFINITY);
    }
    e_dlib.push_back(e);
    for (auto [extractor, errors] :
         {std::pair{&chain_cascades, &e_cascades}, std::pair{&chain_neural, &e_neural}}) {
      const auto faces_found = extractor->process(grey);
      const ExtractedFace& f = faces_found.front();
      errors->push_back(f.success && f.eyes[0].success && f.eyes[1].success
                            ? eye_error(f.eyes[0].centre_px, f.eyes[1].centre_px, r)
                            : INFINITY);
    }
  }
  const int n = int(rows.size());
  std::printf(
      "\nFG-NET, %d photographs: dlib HOG found %d (%.1f %%), first face right %d (%.1f %%), other boxes "
      "%d, %.1f ms a photograph (median, one core)\n",
      n, found, 100.0 * found / n, first_right, 100.0 * first_right / n, other, median(ms));
  auto share = [](const std::vector<double>& e, double t) {
    return 100.0 * double(std::count_if(e.begin(), e.end(), [&](double v) { return v <= t; })) /
           double(e.size());
  };
  std::printf("FG-NET 051-066, %zu photographs, eye centres, e <= 0.05 / 0.10 / 0.25:\n", e_dlib.size());
  std::printf(
      "  dlib HOG + shape predictor, mean of the six eye points  %5.1f / %5.1f / %5.1f %%  (%.1f ms a "
      "photo)\n",
      share(e_dlib, 0.05), share(e_dlib, 0.10), share(e_dlib, 0.25), median(ms_dlib_chain));
  std::printf("  dlib HOG + shape predictor's eye corners, IDO + refiner %5.1f / %5.1f / %5.1f %%\n",
              share(e_dlib_ido, 0.05), share(e_dlib_ido, 0.10), share(e_dlib_ido, 0.25));
  std::printf("  rigsense, cascades + SDM + IDO + refiner                %5.1f / %5.1f / %5.1f %%\n",
              share(e_cascades, 0.05), share(e_cascades, 0.10), share(e_cascades, 0.25));
  std::printf("  rigsense, BlazeFace + SDM + IDO + refiner               %5.1f / %5.1f / %5.1f %%\n\n",
              share(e_neural, 0.05), share(e_neural, 0.10), share(e_neural, 0.25));
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  bool table = true;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--fgnet_table=", 14) == 0) {
      table = std::atoi(argv[i] + 14) != 0;
    } else {
      args.push_back(argv[i]);
    }
  }
  if (table) fgnet_table();
  int count = int(args.size());
  return rigsense::bench::run_with_ratios(
      count, args.data(),
      {{"BM_NeuralFaceDetectorShort", "BM_DlibHogDetector", 0, "BlazeFace short range vs dlib HOG, 640x480"},
       {"BM_FaceDetectorAlt2", "BM_DlibHogDetector", 0, "alt2 cascade vs dlib HOG, 640x480"},
       {"BM_SdmFit", "BM_DlibShapePredictor", 0, "SDM fit vs dlib's 68-point shape predictor, one face"}});
}

#else

int main() {
  std::printf(
      "bench_face_dlib: built without dlib (apt-get install libdlib-dev libdlib-data, then reconfigure)\n");
  return 0;
}

#endif
