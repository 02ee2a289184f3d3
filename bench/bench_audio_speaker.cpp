// Speaker identification speed: MFCCs of 1 s of 16 kHz audio (ours, mfcc.hpp) against the MFCC
// front end of sphinxbase (fe_process_frames, the one pocketsphinx runs; same frame, hop, FFT
// size, filters and coefficients; no noise removal, no silence removal, no dither) in the same
// binary, and one 2 s utterance recognised against 8 enrolled speakers (16 components each).
// Ratio: ours / sphinxbase.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "ratios.hpp"
#include "rigsense/audio/mfcc.hpp"
#include "rigsense/audio/speaker_recognizer.hpp"
#include "synthetic_voice.hpp"

#if RIGSENSE_HAVE_POCKETSPHINX
#include "sphinxbase_mfcc_peer.hpp"
#endif

namespace {
using namespace rigsense::audio;

std::vector<float> voice(double seconds, double pitch_hz, double f1_hz, double f2_hz, unsigned seed) {
  return rigsense::testing::synthetic_speech({pitch_hz, {f1_hz, f2_hz}}, seconds, seed, 16000, 0.0);
}

void BM_MfccOneSecond(benchmark::State& state) {
  const auto x = voice(1.0, 150, 600, 1500, 1);
  const MfccOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(mfcc(x.data(), x.size(), options));
}
BENCHMARK(BM_MfccOneSecond)->Unit(benchmark::kMicrosecond);

#if RIGSENSE_HAVE_POCKETSPHINX
void BM_SphinxbaseMfccOneSecond(benchmark::State& state) {
  const auto x = voice(1.0, 150, 600, 1500, 1);
  std::vector<std::int16_t> pcm(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) pcm[i] = std::int16_t(std::lround(x[i] * 32767));
  rigsense::bench::SphinxbaseMfcc peer;
  float first = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(peer.process(pcm.data(), pcm.size(), &first));
    benchmark::DoNotOptimize(first);
  }
}
BENCHMARK(BM_SphinxbaseMfccOneSecond)->Unit(benchmark::kMicrosecond);
#endif

void BM_RecognizeTwoSecondsAmongEightSpeakers(benchmark::State& state) {
  std::vector<std::vector<float>> utterances;
  std::vector<int> labels;
  for (int s = 0; s < 8; ++s) {
    for (unsigned k = 0; k < 2; ++k) {
      utterances.push_back(voice(2.0, 100 + 20 * s, 400 + 60 * s, 2200 - 100 * s, unsigned(10 * s) + k));
      labels.push_back(s);
    }
  }
  SpeakerRecognizer recognizer;
  recognizer.train(utterances, labels, 16000);
  const auto test = voice(2.0, 140, 520, 2000, 99);
  for (auto _ : state) benchmark::DoNotOptimize(recognizer.recognize(test.data(), test.size(), 16000));
}
BENCHMARK(BM_RecognizeTwoSecondsAmongEightSpeakers)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_MfccOneSecond", "BM_SphinxbaseMfccOneSecond", 0, "MFCCs of 1 s, ours vs sphinxbase"}});
}
