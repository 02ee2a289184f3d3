#pragma once
// The peer of bench_audio_speaker: sphinxbase's MFCC front end (the one pocketsphinx runs), in
// its own translation unit because sphinxbase's int64 typedef clashes with OpenCV's.
#include <cstddef>
#include <cstdint>
#include <memory>

namespace rigsense::bench {

class SphinxbaseMfcc {
 public:
  /// 16 kHz, 25 ms frames every 10 ms, 512-point FFT, 26 filters 0-8000 Hz, 13 cepstra, alpha
  /// 0.97; no dither, noise or silence removal. Throws std::runtime_error when it cannot start.
  SphinxbaseMfcc();
  ~SphinxbaseMfcc();
  /// The cepstra of one utterance; returns the number of frames (the first coefficient of the
  /// first frame in `first`, so the work cannot be optimised away).
  int process(const std::int16_t* pcm, std::size_t count, float* first);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace rigsense::bench
