// Eye centres on one eye region of a face with a 120 px inter-ocular distance (corner distance
// L = 49 px, FG-NET's median L / IOD = 0.41; region 0.7 L x 0.45 L, radii 0.28..0.38 of its width):
// the improved IDO (direct and FFT convolution, and the automatic choice) against the classic
// Daugman IDO at the same radius range and centre grid, and Timm-Barth's gradients.
// Goals (issue 5): improved IDO <= 0.5 ms per region, >= 10x faster than Daugman (ratio <= 0.1).
// The learned pupil refiner's two stages on the same eye, against the IDO that feeds it: what the
// refinement adds per eye (its model is trained on synthetic eyes at start-up; the weights' values
// do not change the cost).
//   build-eyes/bench/bench_face_eyes --benchmark_min_time=0.05 --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "ratios.hpp"
#include "rigsense/face/daugman.hpp"
#include "rigsense/face/detail/eye_synthetic.hpp"
#include "rigsense/face/eye_region.hpp"
#include "rigsense/face/ido.hpp"
#include "rigsense/face/pupil_refiner.hpp"
#include "rigsense/face/timm_barth.hpp"

namespace {
using namespace rigsense::face;

struct EyeFixture {
  cv::Mat gray;
  cv::Rect region;
  cv::Point2d outer, inner;
  explicit EyeFixture(int scale) {  // scale 1: the 120 px inter-ocular face of the goal
    detail::SyntheticEye eye;
    eye.image_size = {120 * scale, 90 * scale};
    eye.opening_centre_px = {60.0 * scale, 45.0 * scale};
    eye.corner_distance_px = 49 * scale;
    eye.opening_height_px = 20 * scale;
    eye.iris_radius_px = 11 * scale;
    eye.iris_centre_px = {63.5 * scale, 42.0 * scale};
    gray = eye.render();
    outer = eye.outer_corner_px(), inner = eye.inner_corner_px();
    region = eye_region_from_corners(outer, inner);
  }
};
const EyeFixture& fixture(int scale = 1) {
  static const EyeFixture one(1), three(3);
  return scale == 1 ? one : three;
}

// A 360 px inter-ocular face (the rig's 1280x960 cameras up close): where FFT may win.
void BM_ImprovedIdoLarge(benchmark::State& state, ConvolutionMode mode) {
  ImprovedIdoOptions options;
  options.convolution = mode;
  ImprovedIdo ido(options);
  for (auto _ : state) benchmark::DoNotOptimize(ido.locate(fixture(3).gray, fixture(3).region));
}
BENCHMARK_CAPTURE(BM_ImprovedIdoLarge, direct, ConvolutionMode::direct);
BENCHMARK_CAPTURE(BM_ImprovedIdoLarge, fft, ConvolutionMode::fft);
BENCHMARK_CAPTURE(BM_ImprovedIdoLarge, automatic, ConvolutionMode::automatic);

void BM_ImprovedIdo(benchmark::State& state, ConvolutionMode mode) {
  ImprovedIdoOptions options;
  options.convolution = mode;
  ImprovedIdo ido(options);  // one per thread: kernels and spectra cached across calls
  for (auto _ : state) benchmark::DoNotOptimize(ido.locate(fixture().gray, fixture().region));
}
BENCHMARK_CAPTURE(BM_ImprovedIdo, direct, ConvolutionMode::direct);
BENCHMARK_CAPTURE(BM_ImprovedIdo, fft, ConvolutionMode::fft);
BENCHMARK_CAPTURE(BM_ImprovedIdo, automatic, ConvolutionMode::automatic);

void BM_ImprovedIdoOneShot(benchmark::State& state) {  // no cache: kernels rebuilt every call
  for (auto _ : state) benchmark::DoNotOptimize(improved_ido(fixture().gray, fixture().region));
}
BENCHMARK(BM_ImprovedIdoOneShot);

const PupilRefiner& synthetic_refiner() {
  static const PupilRefiner refiner = [] {
    std::vector<PupilTrainingEye> eyes;
    for (int i = 0; i < 40; ++i) {
      detail::SyntheticEye eye;
      eye.iris_centre_px = eye.opening_centre_px + cv::Point2d(i % 9 - 4, i % 5 - 2);
      eye.seed = uint64_t(i + 1);
      eyes.push_back({eye.render(), eye.outer_corner_px(), eye.inner_corner_px(),
                      eye.iris_centre_px + cv::Point2d(2, 0), eye.iris_centre_px});
    }
    PupilRefinerTrainingOptions options;
    options.starts_per_eye = 2;
    return PupilRefiner::train(eyes, options);
  }();
  return refiner;
}

void BM_PupilRefiner(benchmark::State& state) {
  const PupilRefiner& refiner = synthetic_refiner();
  ImprovedIdo ido;
  const EyeFixture& f = fixture();
  const cv::Point2d start = ido.locate(f.gray, f.region).centre_px;
  for (auto _ : state) benchmark::DoNotOptimize(refiner.refine(f.gray, f.outer, f.inner, start));
}
BENCHMARK(BM_PupilRefiner);

void BM_Daugman(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(daugman_ido(fixture().gray, fixture().region));
}
BENCHMARK(BM_Daugman);

void BM_TimmBarth(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(timm_barth_centre(fixture().gray, fixture().region));
}
BENCHMARK(BM_TimmBarth);

}  // namespace

int main(int argc, char** argv) {
  return rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_ImprovedIdo/direct", "BM_Daugman", 0.1,
        "improved IDO (direct) vs classic IDO, same radii and centres"},
       {"BM_ImprovedIdo/fft", "BM_Daugman", 0.1, "improved IDO (FFT) vs classic IDO"},
       {"BM_ImprovedIdo/automatic", "BM_Daugman", 0.1, "improved IDO (automatic choice) vs classic IDO"},
       {"BM_ImprovedIdo/fft", "BM_ImprovedIdo/direct", 0, "FFT / direct at this size (which is faster)"},
       {"BM_ImprovedIdo/automatic", "BM_ImprovedIdo/direct", 0, "the automatic choice / direct"},
       {"BM_ImprovedIdoLarge/fft", "BM_ImprovedIdoLarge/direct", 0, "FFT / direct, 360 px inter-ocular face"},
       {"BM_ImprovedIdoLarge/automatic", "BM_ImprovedIdoLarge/direct", 0,
        "the automatic choice / direct, 360 px face"},
       {"BM_ImprovedIdo/automatic", "BM_TimmBarth", 0, "improved IDO vs Timm-Barth gradients"},
       {"BM_PupilRefiner", "BM_ImprovedIdo/automatic", 0,
        "the learned pupil refiner (2 stages) / the IDO it refines"}});
}
