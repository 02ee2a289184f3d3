#pragma once
// Mel-frequency cepstral coefficients (Davis & Mermelstein 1980; the HTK conventions of Young et
// al., The HTK Book, §5.4), the features of the speaker recogniser (speaker_recognizer.hpp).
//
//   y[n] = x[n] - a x[n-1]                                    pre-emphasis (a = 0.97)
//   frame t: y[t h + i] w[i], i < N_w, w = Hamming 0.54 - 0.46 cos(2 pi i / (N_w - 1))
//   P_t(k) = |DFT_K(frame)(k)|^2 / K, k = 0..K/2               power spectrum (zero-padded to K)
//   E_t(m) = sum_k H_m(f_k) P_t(k), f_k = k f_s / K             M triangular filters, centres equally
//            spaced on mel(f) = 2595 log10(1 + f / 700) between low_hz and high_hz
//   c_t(n) = sqrt(2 / M) s_n sum_m ln(max(E_t(m), 1e-10)) cos(pi n (m + 1/2) / M), n < C,
//            s_0 = 1/sqrt(2), s_n = 1 otherwise                 orthonormal DCT-II
//
// The filters are evaluated at each bin's exact frequency (no rounding of the filter edges to
// bins, unlike some implementations), so the features do not depend on how bins fall.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "rigsense/audio/detail/row_dft_plan.hpp"
#include "rigsense/core/errors.hpp"

namespace rigsense::audio {

struct MfccOptions {
  double sample_rate_hz = 16000;
  double frame_s = 0.025;
  double hop_s = 0.010;
  int fft_size = 512;
  int mel_bands = 26;
  int coefficients = 13;  ///< c_0 .. c_{C-1}
  double low_hz = 0;
  double high_hz = 0;  ///< 0: the Nyquist frequency
  double pre_emphasis = 0.97;

  int frame_samples() const { return int(std::lround(frame_s * sample_rate_hz)); }
  int hop_samples() const { return int(std::lround(hop_s * sample_rate_hz)); }
  double top_hz() const { return high_hz > 0 ? high_hz : sample_rate_hz / 2; }

  void check(const char* argument = "mfcc options") const {
    require(sample_rate_hz > 0 && std::isfinite(sample_rate_hz), argument, "sample_rate_hz must be positive");
    require(frame_samples() >= 16 && hop_samples() >= 1, argument,
            "frame_s and hop_s must give >= 16 and >= 1 samples, got ", frame_samples(), " and ",
            hop_samples());
    require(fft_size % 2 == 0, argument, "fft_size must be even, got ", fft_size);
    require(fft_size >= frame_samples(), argument, "fft_size (", fft_size, ") must hold a frame of ",
            frame_samples(), " samples");
    require(mel_bands >= 2 && coefficients >= 1 && coefficients <= mel_bands, argument,
            "need mel_bands >= 2 and 1 <= coefficients <= mel_bands, got ", mel_bands, " and ", coefficients);
    require(low_hz >= 0 && top_hz() > low_hz && top_hz() <= sample_rate_hz / 2, argument,
            "need 0 <= low_hz < high_hz <= sample_rate_hz / 2");
    require(pre_emphasis >= 0 && pre_emphasis < 1, argument, "pre_emphasis must be in [0, 1)");
  }
};

inline double hz_to_mel(double hz) { return 2595.0 * std::log10(1.0 + hz / 700.0); }
inline double mel_to_hz(double mel) { return 700.0 * (std::pow(10.0, mel / 2595.0) - 1.0); }

/// The M x (K/2 + 1) filter bank H_m(f_k).
inline cv::Mat mel_filter_bank(const MfccOptions& o) {
  o.check();
  const int bins = o.fft_size / 2 + 1;
  std::vector<double> edge_hz(std::size_t(o.mel_bands) + 2);
  const double lo = hz_to_mel(o.low_hz), hi = hz_to_mel(o.top_hz());
  for (std::size_t i = 0; i < edge_hz.size(); ++i)
    edge_hz[i] = mel_to_hz(lo + (hi - lo) * double(i) / double(o.mel_bands + 1));
  cv::Mat bank(o.mel_bands, bins, CV_64F, cv::Scalar(0));
  for (int m = 0; m < o.mel_bands; ++m) {
    const double left = edge_hz[std::size_t(m)], centre = edge_hz[std::size_t(m) + 1],
                 right = edge_hz[std::size_t(m) + 2];
    for (int k = 0; k < bins; ++k) {
      const double f = double(k) * o.sample_rate_hz / double(o.fft_size);
      double w = 0;
      if (f > left && f <= centre) w = (f - left) / (centre - left);
      if (f > centre && f < right) w = (right - f) / (right - centre);
      bank.at<double>(m, k) = w;
    }
  }
  return bank;
}

/// The frames x coefficients CV_64F MFCCs of `samples` (mono, options.sample_rate_hz); no frame
/// when there are fewer samples than one frame. `frame_energy_db`, when given, gets each frame's
/// energy 10 log10(sum of its windowed, pre-emphasised squares + 1e-12).
template <typename Sample>
cv::Mat mfcc(const Sample* samples, std::size_t count, const MfccOptions& o,
             std::vector<double>* frame_energy_db = nullptr) {
  o.check();
  const int frame = o.frame_samples(), hop = o.hop_samples();
  const int frames =
      count < std::size_t(frame) ? 0 : 1 + int((count - std::size_t(frame)) / std::size_t(hop));
  const cv::Mat bank = mel_filter_bank(o);
  const int bins = bank.cols;
  std::vector<double> window(static_cast<std::size_t>(frame));
  std::vector<double> dct(static_cast<std::size_t>(o.coefficients * o.mel_bands));
  for (int i = 0; i < frame; ++i) window[std::size_t(i)] = 0.54 - 0.46 * std::cos(2 * M_PI * i / (frame - 1));
  for (int n = 0; n < o.coefficients; ++n) {
    for (int m = 0; m < o.mel_bands; ++m) {
      dct[std::size_t(n * o.mel_bands + m)] = std::sqrt(2.0 / o.mel_bands) *
                                              (n == 0 ? 1 / std::sqrt(2.0) : 1.0) *
                                              std::cos(M_PI * n * (m + 0.5) / o.mel_bands);
    }
  }
  cv::Mat out(frames, o.coefficients, CV_64F);
  if (frame_energy_db) frame_energy_db->assign(std::size_t(frames), 0.0);
  // Each triangle spans a few bins: only those are summed.
  std::vector<std::pair<int, int>> span(static_cast<std::size_t>(o.mel_bands), {bins, 0});
  for (int m = 0; m < o.mel_bands; ++m) {
    for (int k = 0; k < bins; ++k) {
      if (bank.at<double>(m, k) == 0) continue;
      span[std::size_t(m)].first = std::min(span[std::size_t(m)].first, k);
      span[std::size_t(m)].second = k + 1;
    }
  }
  cv::Mat buffer(1, o.fft_size, CV_64F), spectrum(1, o.fft_size, CV_64F);
  const detail::RowDftPlan dft(1, o.fft_size, CV_64F);  // planned once per call, not per frame
  std::vector<double> power(static_cast<std::size_t>(bins));
  std::vector<double> log_mel(static_cast<std::size_t>(o.mel_bands));
  for (int t = 0; t < frames; ++t) {
    double* b = buffer.ptr<double>();
    double energy = 0;
    const std::size_t start = std::size_t(t) * std::size_t(hop);
    for (int i = 0; i < o.fft_size; ++i) {
      if (i >= frame) {
        b[i] = 0;
        continue;
      }
      const std::size_t s = start + std::size_t(i);
      const double previous = s > 0 ? double(samples[s - 1]) : 0.0;
      b[i] = (double(samples[s]) - o.pre_emphasis * previous) * window[std::size_t(i)];
      energy += b[i] * b[i];
    }
    if (frame_energy_db) (*frame_energy_db)[std::size_t(t)] = 10 * std::log10(energy + 1e-12);
    // Real input: OpenCV's packed (CCS) output Re0, Re1, Im1, ..., Re(K/2) for an even K.
    dft.apply(buffer, spectrum);
    const double* x = spectrum.ptr<double>();
    const int K = o.fft_size;
    power[0] = x[0] * x[0] / K;
    for (int k = 1; k < bins; ++k) {
      const double re = x[2 * k - 1], im = (2 * k < K) ? x[2 * k] : 0.0;
      power[std::size_t(k)] = (re * re + im * im) / K;
    }
    for (int m = 0; m < o.mel_bands; ++m) {
      const double* h = bank.ptr<double>(m);
      double e = 0;
      for (int k = span[std::size_t(m)].first; k < span[std::size_t(m)].second; ++k)
        e += h[k] * power[std::size_t(k)];
      log_mel[std::size_t(m)] = std::log(std::max(e, 1e-10));
    }
    double* c = out.ptr<double>(t);
    for (int n = 0; n < o.coefficients; ++n) {
      double sum = 0;
      for (int m = 0; m < o.mel_bands; ++m)
        sum += dct[std::size_t(n * o.mel_bands + m)] * log_mel[std::size_t(m)];
      c[n] = sum;
    }
  }
  return out;
}

}  // namespace rigsense::audio
