// Direction-of-arrival speed on the Kinect array: one 512-sample 4-channel frame (goal <= 0.1 ms)
// and a 0.5 s block (goal <= 1 ms from Python; the C++ time is the floor of that), against the
// naive whole-sample GCC-PHAT (6 pairs, peak lag only, least squares on sin(theta)) in the same
// binary. Ratios: ours / naive.
#include <benchmark/benchmark.h>

#include <cmath>

#include "ratios.hpp"
#include "rigsense/audio/doa.hpp"
#include "rigsense/audio/gcc_phat.hpp"
#include "rigsense/audio/room_simulator.hpp"

namespace {
using namespace rigsense::audio;

const AudioClip& recording() {
  static const AudioClip clip = [] {
    std::vector<float> dry(16000);
    unsigned state = 7;
    for (size_t i = 0; i < dry.size(); ++i) {
      state = state * 1664525u + 1013904223u;
      const double envelope = (i / 2000) % 2 == 0 ? 1.0 : 0.1;
      dry[i] = float(envelope * (double(state >> 8) / double(1u << 24) - 0.5));
    }
    RoomOptions room;
    room.rt60_s = 0.3;
    room.seed = 3;
    return simulate_room(dry, MicArray::kinect_v1(), 10.0, 1.5, room);
  }();
  return clip;
}

// One frame: window + 4 FFTs + PHAT cross-spectra + coarse grid + Newton refinement.
void BM_SrpPhatFrame(benchmark::State& state) {
  SrpPhat srp(MicArray::kinect_v1());
  const float* data = recording().samples.data() + 4000 * 4;
  for (auto _ : state) {
    srp.clear();
    srp.add_frame(data, 4);
    benchmark::DoNotOptimize(srp.locate());
  }
}
BENCHMARK(BM_SrpPhatFrame);

// The parts of a frame: spectra + cross-spectra only, and the search only.
void BM_SrpPhatAddFrame(benchmark::State& state) {
  SrpPhat srp(MicArray::kinect_v1());
  const float* data = recording().samples.data() + 4000 * 4;
  for (auto _ : state) {
    srp.add_frame(data, 4);
    if (srp.frames() > 1000) srp.clear();
  }
}
BENCHMARK(BM_SrpPhatAddFrame);

void BM_SrpPhatLocate(benchmark::State& state) {
  SrpPhat srp(MicArray::kinect_v1());
  srp.add_block(recording().samples.data() + 4000 * 4, 8000);
  for (auto _ : state) benchmark::DoNotOptimize(srp.locate());
}
BENCHMARK(BM_SrpPhatLocate);

// A 0.5 s block: 59 frames (hop 128) accumulated, one search, gating and checks included.
void BM_SrpPhatBlock(benchmark::State& state) {
  const MicArray array = MicArray::kinect_v1();
  SrpPhat srp(array);
  const DoaOptions options;
  const float* data = recording().samples.data() + 4000 * 4;
  for (auto _ : state) benchmark::DoNotOptimize(estimate_doa(srp, data, 8000, 4, 16000, options));
}
BENCHMARK(BM_SrpPhatBlock);

// The naive peer: whole-sample GCC-PHAT per pair on `count` samples, least squares on sin(theta).
double naive_gcc_azimuth(const float* interleaved, int count) {
  const MicArray array = MicArray::kinect_v1();
  std::vector<std::vector<float>> channels(4, std::vector<float>(size_t(count)));
  for (int i = 0; i < count; ++i)
    for (int c = 0; c < 4; ++c) channels[size_t(c)][size_t(i)] = interleaved[size_t(i) * 4 + size_t(c)];
  double num = 0, den = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const double dx = array.positions_m[size_t(i)].x() - array.positions_m[size_t(j)].x();
      const GccPhatResult r = whole_sample_gcc_phat(channels[size_t(i)].data(), channels[size_t(j)].data(),
                                                    count, 16000, std::abs(dx) / 343.0 + 1e-4);
      const double a = -dx / 343.0;  // tau_ij = -(x_i - x_j) sin(theta) / c
      num += a * r.delay_s;
      den += a * a;
    }
  return std::asin(std::clamp(num / den, -1.0, 1.0));
}

void BM_NaiveGccFrame(benchmark::State& state) {
  const float* data = recording().samples.data() + 4000 * 4;
  for (auto _ : state) benchmark::DoNotOptimize(naive_gcc_azimuth(data, 512));
}
BENCHMARK(BM_NaiveGccFrame);

void BM_NaiveGccBlock(benchmark::State& state) {
  const float* data = recording().samples.data() + 4000 * 4;
  for (auto _ : state) benchmark::DoNotOptimize(naive_gcc_azimuth(data, 8000));
}
BENCHMARK(BM_NaiveGccBlock);

// Sub-sample GCC-PHAT per pair (4x zero padding + parabola), the pair kernel on its own.
void BM_SubsampleGccPair(benchmark::State& state) {
  std::vector<float> a(512), b(512);
  const float* data = recording().samples.data() + 4000 * 4;
  for (int i = 0; i < 512; ++i) a[size_t(i)] = data[i * 4], b[size_t(i)] = data[i * 4 + 3];
  for (auto _ : state) benchmark::DoNotOptimize(gcc_phat(a.data(), b.data(), 512, 16000));
}
BENCHMARK(BM_SubsampleGccPair);

}  // namespace

int main(int argc, char** argv) {
  return rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_SrpPhatFrame", "BM_NaiveGccFrame", 0, "sub-sample SRP-PHAT vs whole-sample GCC, one 512x4 frame"},
       {"BM_SrpPhatBlock", "BM_NaiveGccBlock", 0, "0.5 s block"}});
}
