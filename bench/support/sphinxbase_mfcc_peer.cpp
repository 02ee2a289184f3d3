#include "sphinxbase_mfcc_peer.hpp"

#include <sphinxbase/ckd_alloc.h>
#include <sphinxbase/cmd_ln.h>
#include <sphinxbase/fe.h>

#include <stdexcept>

namespace rigsense::bench {

struct SphinxbaseMfcc::State {
  cmd_ln_t* config = nullptr;
  fe_t* fe = nullptr;
  mfcc_t** cepstra = nullptr;
  int capacity = 0;
};

SphinxbaseMfcc::SphinxbaseMfcc() : state_(std::make_unique<State>()) {
  state_->config = cmd_ln_init(nullptr, fe_get_args(), TRUE, "-samprate", "16000", "-frate", "100", "-wlen",
                               "0.025", "-nfft", "512", "-nfilt", "26", "-ncep", "13", "-lowerf", "0",
                               "-upperf", "8000", "-alpha", "0.97", "-dither", "no", "-remove_noise", "no",
                               "-remove_silence", "no", "-transform", "dct", nullptr);
  if (state_->config) state_->fe = fe_init_auto_r(state_->config);
  if (!state_->fe) throw std::runtime_error("sphinxbase fe_init_auto_r failed");
  state_->capacity = 1000;
  state_->cepstra = (mfcc_t**)ckd_calloc_2d(state_->capacity, 13, sizeof(mfcc_t));
}

SphinxbaseMfcc::~SphinxbaseMfcc() {
  if (state_->cepstra) ckd_free_2d(state_->cepstra);
  if (state_->fe) fe_free(state_->fe);
  if (state_->config) cmd_ln_free_r(state_->config);
}

int SphinxbaseMfcc::process(const std::int16_t* pcm, std::size_t count, float* first) {
  fe_start_utt(state_->fe);
  const int16* p = reinterpret_cast<const int16*>(pcm);
  size_t left = count;
  int32 frames = state_->capacity;
  fe_process_frames(state_->fe, &p, &left, state_->cepstra, &frames, nullptr);
  int32 last = 0;
  fe_end_utt(state_->fe, state_->cepstra[frames], &last);
  *first = float(state_->cepstra[0][0]);
  return int(frames + last);
}

}  // namespace rigsense::bench
