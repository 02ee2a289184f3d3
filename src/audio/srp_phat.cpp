// SrpPhat (include/rigsense/audio/srp_phat.hpp has the equations): compiled once here.
#include "rigsense/audio/srp_phat.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rigsense::audio {

SrpPhat::SrpPhat(const MicArray& array, const SrpPhatOptions& options) : array_(array), options_(options) {
  array_.check();
  options_.check();
  const int n = options_.frame_length;
  const double fs = array_.sample_rate_hz;
  first_bin_ = std::max(1, int(std::ceil(options_.min_frequency_hz * n / fs)));
  last_bin_ = std::min(n / 2 - 1, int(std::floor(options_.max_frequency_hz * n / fs)));
  require(last_bin_ >= first_bin_, "srp_options", "the frequency band [", options_.min_frequency_hz, ", ",
          options_.max_frequency_hz, "] Hz holds no FFT bin at ", fs, " Hz");
  bins_ = last_bin_ - first_bin_ + 1;
  window_.resize(n);
  for (int i = 0; i < n; ++i) window_[i] = float(0.5 - 0.5 * std::cos(2 * M_PI * i / n));  // periodic Hann
  const int m = array_.channels();
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j) pairs_.push_back({i, j, array_.positions_m[i] - array_.positions_m[j]});
  for (size_t p = 0; p < pairs_.size(); ++p)
    if (pairs_[p].baseline_m.norm() > pairs_[widest_pair_].baseline_m.norm()) widest_pair_ = p;
  // Coherence of a spherically isotropic diffuse field between the pair's microphones:
  // sin(k d) / (k d), k = 2 pi f / c (the noise model of the coherent-to-diffuse ratio).
  diffuse_coherence_.resize(pairs_.size() * size_t(bins_));
  for (size_t p = 0; p < pairs_.size(); ++p)
    for (int b = 0; b < bins_; ++b) {
      const double kd = 2 * M_PI * (first_bin_ + b) * fs / n / options_.speed_of_sound_m_per_s *
                        pairs_[p].baseline_m.norm();
      diffuse_coherence_[p * size_t(bins_) + size_t(b)] = kd > 1e-12 ? std::sin(kd) / kd : 1.0;
    }
  frame_ = cv::Mat(m, n, CV_32F);
  spectra_ = cv::Mat(m, n, CV_32F);
  frame_dft_ = detail::RowDftPlan(m, n);
  unit_re_.assign(size_t(m) * bins_, 0.f);
  unit_im_.assign(size_t(m) * bins_, 0.f);
  magnitude_.assign(size_t(m) * bins_, 0.f);
  onset_mask_.assign(bins_, 0.f);
  power_.assign(bins_, 0.f);
  recent_power_.assign(bins_, 0.f);
  for (auto* sums : {&onset_re_, &onset_im_, &all_re_, &all_im_}) sums->assign(pairs_.size() * bins_, 0.0);
  // Coarse grid and the lag (in half samples) of each pair at each grid azimuth.
  const double step = options_.coarse_step_deg;
  for (double a = options_.azimuth_min_deg; a <= options_.azimuth_max_deg + 1e-9; a += step)
    grid_rad_.push_back(a * M_PI / 180.0);
  coarse_size_ = n;  // whole-sample lags: enough to find the lobe, Newton does the rest
  grid_lag_.resize(grid_rad_.size() * pairs_.size());
  for (size_t g = 0; g < grid_rad_.size(); ++g)
    for (size_t p = 0; p < pairs_.size(); ++p)
      grid_lag_[g * pairs_.size() + p] = tau_s(p, grid_rad_[g]) * fs * (coarse_size_ / double(n));
}

void SrpPhat::add_frame(const float* interleaved, size_t stride) {
  const int m = array_.channels(), n = options_.frame_length;
  for (int c = 0; c < m; ++c) {
    float* row = frame_.ptr<float>(c);
    for (int i = 0; i < n; ++i) row[i] = interleaved[size_t(i) * stride + size_t(c)] * window_[i];
  }
  frame_dft_.apply(frame_, spectra_);  // CCS rows: Re0, Re1, Im1, Re2, Im2, ...
  std::fill(power_.begin(), power_.end(), 0.f);
  for (int c = 0; c < m; ++c) {
    const float* ccs = spectra_.ptr<float>(c);
    float* re = &unit_re_[size_t(c) * bins_];
    float* im = &unit_im_[size_t(c) * bins_];
    float* magnitude = &magnitude_[size_t(c) * bins_];
    for (int b = 0; b < bins_; ++b) {
      const int k = first_bin_ + b;
      const float x = ccs[2 * k - 1], y = ccs[2 * k];
      const float magnitude2 = x * x + y * y;
      power_[b] += magnitude2;
      const float inverse = magnitude2 > 1e-30f ? 1.f / std::sqrt(magnitude2) : 0.f;
      re[b] = x * inverse;
      im[b] = y * inverse;
      magnitude[b] = magnitude2 * inverse;
    }
  }
  const bool use_onsets = options_.onset_ratio > 0;
  std::fill(onset_mask_.begin(), onset_mask_.end(), 0.f);
  int onsets = 0;
  if (use_onsets) {
    const float ratio = float(options_.onset_ratio), memory = float(options_.onset_memory);
    for (int b = 0; b < bins_; ++b) {
      // The first frame has no past: it seeds the average and counts as no onset.
      const bool onset = frames_seen_ > 0 && power_[b] > ratio * recent_power_[b] && power_[b] > 0;
      onset_mask_[b] = onset ? 1.f : 0.f;
      onsets += onset;
      recent_power_[b] = frames_seen_ > 0 ? memory * recent_power_[b] + (1 - memory) * power_[b] : power_[b];
    }
  }
  // The noise-aware weighting needs every frame of the block: keep power and G per frame.
  const bool keep = options_.noise_floor_percentile > 0 && block_valid_;
  if (keep && block_frames_ >= kMaxBufferedFrames) {
    block_valid_ = false;  // too long to buffer: the plain onset weighting
    release_block();
    block_power_ = {}, block_re_ = {}, block_im_ = {}, block_magnitude_ = {};
  } else if (keep) {
    // The buffers only grow (by doubling) and are reused from block to block: no allocation
    // or zero-filling per block once they have reached a block's length.
    const size_t stride = unit_re_.size();  // X / |X| of every channel
    if (size_t(block_frames_ + 1) * stride > block_re_.size()) {
      const size_t frames = std::max<size_t>(64, 2 * size_t(block_frames_));
      block_power_.resize(frames * bins_);
      block_re_.resize(frames * stride);
      block_im_.resize(frames * stride);
      if (coherence_weighted()) block_magnitude_.resize(frames * stride);
    }
    std::copy(power_.begin(), power_.end(), block_power_.begin() + long(size_t(block_frames_) * bins_));
    std::copy(unit_re_.begin(), unit_re_.end(), block_re_.begin() + long(size_t(block_frames_) * stride));
    std::copy(unit_im_.begin(), unit_im_.end(), block_im_.begin() + long(size_t(block_frames_) * stride));
    if (coherence_weighted())
      std::copy(magnitude_.begin(), magnitude_.end(),
                block_magnitude_.begin() + long(size_t(block_frames_) * stride));
    ++block_frames_;
  }
  // G_ij = u_i conj(u_j) with u = X / |X| (PHAT), summed over frames: all bins and onset bins.
  for (size_t p = 0; p < pairs_.size(); ++p) {
    const float* ar = &unit_re_[size_t(pairs_[p].i) * bins_];
    const float* ai = &unit_im_[size_t(pairs_[p].i) * bins_];
    const float* br = &unit_re_[size_t(pairs_[p].j) * bins_];
    const float* bi = &unit_im_[size_t(pairs_[p].j) * bins_];
    double* all_re = &all_re_[p * bins_];
    double* all_im = &all_im_[p * bins_];
    double* onset_re = &onset_re_[p * bins_];
    double* onset_im = &onset_im_[p * bins_];
    for (int b = 0; b < bins_; ++b) {
      const float gr = ar[b] * br[b] + ai[b] * bi[b], gi = ai[b] * br[b] - ar[b] * bi[b];
      all_re[b] += gr;
      all_im[b] += gi;
      const float w = onset_mask_[b];
      onset_re[b] += w * gr;
      onset_im[b] += w * gi;
    }
  }
  onset_count_ += onsets;
  frames_weight_ += 1.0;
  ++frames_;
  ++frames_seen_;
}

void SrpPhat::add_block(const float* interleaved, size_t frames) {
  const size_t n = size_t(options_.frame_length), hop = size_t(options_.hop_length);
  for (size_t start = 0; start + n <= frames; start += hop)
    add_frame(interleaved + start * size_t(array_.channels()), size_t(array_.channels()));
}

void SrpPhat::decay(double factor) {
  require(factor >= 0 && factor <= 1, "factor", "must be in [0, 1], got ", factor);
  for (auto* sums : {&onset_re_, &onset_im_, &all_re_, &all_im_})
    for (double& v : *sums) v *= factor;
  onset_count_ *= factor;
  frames_weight_ *= factor;
  if (factor < 1) {  // faded frames: the block is no longer a block (streaming keeps the plain path)
    block_valid_ = false;
    release_block();
  }
}

void SrpPhat::clear() {
  for (auto* sums : {&onset_re_, &onset_im_, &all_re_, &all_im_}) std::fill(sums->begin(), sums->end(), 0.0);
  frames_ = 0;
  frames_weight_ = 0;
  onset_count_ = 0;
  block_valid_ = true;
  release_block();
}

void SrpPhat::reset() {
  clear();
  frames_seen_ = 0;
  std::fill(recent_power_.begin(), recent_power_.end(), 0.f);
}

SrpPeak SrpPhat::locate() {
  SrpPeak peak;
  peak.frames = frames_;
  if (frames_ == 0) return peak;
  peak.direct_path_weighted = options_.onset_ratio > 0 && onset_count_ >= options_.min_onset_bins;
  const Sums all{all_re_.data(), all_im_.data()};
  Sums sums = peak.direct_path_weighted ? Sums{onset_re_.data(), onset_im_.data()} : all;
  double ideal = double(pairs_.size()) * (peak.direct_path_weighted ? onset_count_ : frames_weight_ * bins_);
  peak.noise_weighted = options_.noise_floor_percentile > 0 && block_valid_ && block_frames_ == frames_ &&
                        frames_ >= kMinBufferedFrames && block_snr_db() < options_.noise_limited_snr_db;
  if (peak.noise_weighted) {
    const auto [weight, onsets_used] = noise_weighted_sums();
    if (weight > 0) {
      peak.direct_path_weighted = onsets_used;
      sums = Sums{noisy_re_.data(), noisy_im_.data()};
      ideal = double(pairs_.size()) * weight;
    } else {
      peak.noise_weighted = false;
    }
  }
  const std::vector<double> coarse = coarse_responses({sums}).front();

  // Refine the best local maxima of the grid on the exact P; keep the highest. A second
  // maximum is refined only when the grid puts it close to the first (a near tie).
  std::vector<size_t> maxima;
  for (size_t g = 0; g < coarse.size(); ++g) {
    const bool left_ok = g == 0 || coarse[g] >= coarse[g - 1];
    const bool right_ok = g + 1 == coarse.size() || coarse[g] > coarse[g + 1];
    if (left_ok && right_ok) maxima.push_back(g);
  }
  std::sort(maxima.begin(), maxima.end(), [&](size_t a, size_t b) { return coarse[a] > coarse[b]; });
  double best_value = -std::numeric_limits<double>::infinity(), best_azimuth = grid_rad_[0];
  for (size_t rank = 0; rank < maxima.size() && rank < size_t(options_.refined_peaks); ++rank) {
    const size_t g = maxima[rank];
    if (rank > 0 && coarse[g] < 0.8 * coarse[maxima[0]]) break;
    const auto [azimuth, value] = refine(sums, coarse, g);
    if (value > best_value) best_value = value, best_azimuth = azimuth;
  }
  peak.success = true;
  peak.azimuth_rad = best_azimuth;
  peak.coherence = std::clamp(best_value / ideal, 0.0, 1.0);
  // The confidence always reads the unweighted response: the onset bins are chosen for being
  // coherent, so their coherence barely moves with the room; all bins tell how clean it is.
  const double all_ideal = double(pairs_.size()) * frames_weight_ * bins_;
  const double at_peak = peak.direct_path_weighted ? response(all, best_azimuth).value : best_value;
  peak.confidence = std::clamp(at_peak / all_ideal, 0.0, 1.0);
  return peak;
}

double SrpPhat::steered_response(double azimuth_rad) const {
  return response(Sums{all_re_.data(), all_im_.data()}, azimuth_rad).value;
}

void SrpPhat::release_block() {
  block_frames_ = 0;  // the buffers keep their size (reused)
}

double SrpPhat::block_snr_db() {
  const int frames = block_frames_;
  const size_t bins = size_t(bins_);
  noise_.resize(bins);
  column_.resize(size_t(frames));
  column_snr_.resize(bins);
  // Percentile with linear interpolation between order statistics (numpy's default).
  const double position = options_.noise_floor_percentile / 100.0 * (frames - 1);
  const size_t lo = size_t(std::floor(position));
  const double fraction = position - double(lo);
  for (size_t b = 0; b < bins; ++b) {
    for (int t = 0; t < frames; ++t) column_[size_t(t)] = block_power_[size_t(t) * bins + b];
    std::nth_element(column_.begin(), column_.begin() + long(lo), column_.end());
    const float low = column_[lo];
    const float high =
        lo + 1 < size_t(frames) ? *std::min_element(column_.begin() + long(lo) + 1, column_.end()) : low;
    noise_[b] = float(low + fraction * (high - low));
  }
  for (size_t b = 0; b < bins; ++b) {
    double mean = 0;
    for (int t = 0; t < frames; ++t) mean += block_power_[size_t(t) * bins + b];
    mean /= frames;
    column_snr_[b] = noise_[b] > 0 ? mean / noise_[b] : std::numeric_limits<double>::infinity();
  }
  // Median over the bins (the mean of the two middle ones for an even count, like numpy).
  const size_t middle = bins / 2;
  std::nth_element(column_snr_.begin(), column_snr_.begin() + long(middle), column_snr_.end());
  double median = column_snr_[middle];
  if (bins % 2 == 0)
    median = 0.5 * (median + *std::max_element(column_snr_.begin(), column_snr_.begin() + long(middle)));
  return 10 * std::log10(median);
}

std::pair<double, bool> SrpPhat::noise_weighted_sums() {
  const int frames = block_frames_;
  const size_t bins = size_t(bins_);
  // Onsets of the noise-subtracted power and the spectral-subtraction gain.
  weights_.assign(size_t(frames) * bins, 0.f);
  recent_signal_.assign(bins, 0.f);
  const float ratio = float(options_.noisy_onset_ratio), memory = float(options_.onset_memory);
  const bool use_onsets = options_.onset_ratio > 0;
  int onsets = 0;
  for (int t = 0; t < frames; ++t) {
    const float* power = &block_power_[size_t(t) * bins];
    float* w = &weights_[size_t(t) * bins];
    for (size_t b = 0; b < bins; ++b) {
      const float signal = std::max(0.f, power[b] - noise_[b]);
      const bool onset =
          use_onsets && t > 0 && signal > 0 && signal > ratio * std::max(recent_signal_[b], noise_[b]);
      onsets += onset;
      w[b] = onset ? 1.f : 0.f;
      recent_signal_[b] = t > 0 ? memory * recent_signal_[b] + (1 - memory) * signal : signal;
    }
  }
  const bool use_mask = use_onsets && onsets >= options_.min_onset_bins;
  double weight = 0;
  for (int t = 0; t < frames; ++t) {
    const float* power = &block_power_[size_t(t) * bins];
    float* w = &weights_[size_t(t) * bins];
    for (size_t b = 0; b < bins; ++b) {
      const float gain = power[b] > noise_[b] ? 1.f - noise_[b] / power[b] : 0.f;
      w[b] = (use_mask ? w[b] : 1.f) * gain;
      weight += w[b];
    }
  }
  noisy_re_.assign(pairs_.size() * bins, 0.0);
  noisy_im_.assign(pairs_.size() * bins, 0.0);
  // w G_ij summed over frames, G_ij = u_i conj(u_j) from the kept X / |X|, bins with w > 0 only
  // (the onset mask keeps a few percent of them). With the coherence weighting (onset mask only),
  // each pair's w is multiplied by CDR / (1 + CDR) of its smoothed coherence (coherent_weight()).
  const bool coherent = coherence_weighted() && use_mask;
  const size_t stride = unit_re_.size(), channels = size_t(array_.channels());
  if (coherent) {
    cross_re_.assign(pairs_.size() * bins, 0.f);
    cross_im_.assign(pairs_.size() * bins, 0.f);
    auto_power_.assign(channels * bins, 0.f);
  }
  const double memory_c = options_.coherence_memory;
  double pair_weight = 0;  // sum over pairs of the weights actually used
  active_.resize(bins);
  for (int t = 0; t < frames; ++t) {
    const float* w = &weights_[size_t(t) * bins];
    const float* ur = &block_re_[size_t(t) * stride];
    const float* ui = &block_im_[size_t(t) * stride];
    if (coherent) {  // S <- m S + (1 - m) X_i X_j* (the first frame seeds it), every bin
      const float* magnitude = &block_magnitude_[size_t(t) * stride];
      const float keep = t > 0 ? float(memory_c) : 0.f, add = 1 - keep;
      smooth_auto(channels * bins, keep, add, magnitude, auto_power_.data());
      for (size_t p = 0; p < pairs_.size(); ++p) {
        const size_t i = size_t(pairs_[p].i) * bins, j = size_t(pairs_[p].j) * bins;
        smooth_cross(bins, keep, add, ur + i, ui + i, magnitude + i, ur + j, ui + j, magnitude + j,
                     &cross_re_[p * bins], &cross_im_[p * bins]);
      }
    }
    size_t count = 0;
    for (size_t b = 0; b < bins; ++b)
      if (w[b] > 0) active_[count++] = int(b);
    if (count == 0) continue;
    for (size_t p = 0; p < pairs_.size(); ++p) {
      const float *ar = ur + size_t(pairs_[p].i) * bins, *ai = ui + size_t(pairs_[p].i) * bins;
      const float *br = ur + size_t(pairs_[p].j) * bins, *bi = ui + size_t(pairs_[p].j) * bins;
      double* sr = &noisy_re_[p * bins];
      double* si = &noisy_im_[p * bins];
      if (!coherent) {
        for (size_t k = 0; k < count; ++k) {
          const int b = active_[k];
          sr[b] += double(w[b] * (ar[b] * br[b] + ai[b] * bi[b]));
          si[b] += double(w[b] * (ai[b] * br[b] - ar[b] * bi[b]));
        }
        continue;
      }
      for (size_t k = 0; k < count; ++k) {
        const int b = active_[k];
        const double wb = w[b] * coherent_weight(p, size_t(b));
        sr[b] += wb * double(ar[b] * br[b] + ai[b] * bi[b]);
        si[b] += wb * double(ai[b] * br[b] - ar[b] * bi[b]);
        pair_weight += wb;
      }
    }
  }
  if (coherent) weight = pair_weight / double(pairs_.size());
  return {weight, use_mask};
}

void SrpPhat::smooth_auto(size_t n, float keep, float add, const float* __restrict magnitude,
                          float* __restrict power) {
  for (size_t i = 0; i < n; ++i) power[i] = keep * power[i] + add * magnitude[i] * magnitude[i];
}

void SrpPhat::smooth_cross(size_t n, float keep, float add, const float* __restrict ar,
                           const float* __restrict ai, const float* __restrict ma, const float* __restrict br,
                           const float* __restrict bi, const float* __restrict mb, float* __restrict cr,
                           float* __restrict ci) {
  for (size_t b = 0; b < n; ++b) {
    const float scale = add * ma[b] * mb[b];
    cr[b] = keep * cr[b] + scale * (ar[b] * br[b] + ai[b] * bi[b]);
    ci[b] = keep * ci[b] + scale * (ai[b] * br[b] - ar[b] * bi[b]);
  }
}

double SrpPhat::coherent_weight(size_t p, size_t b) const {
  const size_t bins = size_t(bins_);
  const double power = double(auto_power_[size_t(pairs_[p].i) * bins + b]) *
                       double(auto_power_[size_t(pairs_[p].j) * bins + b]);
  if (!(power > 0)) return 0.0;
  const double inverse = 1 / std::sqrt(power);
  double re = cross_re_[p * bins + b] * inverse, im = cross_im_[p * bins + b] * inverse;
  double magnitude2 = re * re + im * im;
  constexpr double kLimit = 1 - 1e-10;
  if (magnitude2 > kLimit * kLimit) {
    const double shrink = kLimit / std::sqrt(magnitude2);
    re *= shrink, im *= shrink, magnitude2 = kLimit * kLimit;
  }
  const double n = diffuse_coherence_[p * bins + b];
  const double root =
      std::sqrt(std::max(0.0, n * n * re * re - n * n * magnitude2 + n * n - 2 * n * re + magnitude2));
  const double cdr = std::max(0.0, (n * re - magnitude2 - root) / (magnitude2 - 1));
  return cdr / (1 + cdr);
}

SrpPhat::Delay SrpPhat::delay(size_t p, double azimuth_rad) const {
  const double c = options_.speed_of_sound_m_per_s, sin_a = std::sin(azimuth_rad),
               cos_a = std::cos(azimuth_rad);
  const Eigen::Vector3d u(sin_a, 0, cos_a), du(cos_a, 0, -sin_a);
  if (options_.source_distance_m <= 0) {
    const Eigen::Vector3d& d = pairs_[p].baseline_m;
    const double tau = -d.dot(u) / c;
    return {tau, -d.dot(du) / c, -tau};
  }
  const double r = options_.source_distance_m;
  const Eigen::Vector3d source = r * u, ds = r * du, dds = -source;
  Delay out{0, 0, 0};
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d v = source - array_.positions_m[size_t(side == 0 ? pairs_[p].i : pairs_[p].j)];
    const double d = v.norm(), vs = v.dot(ds);
    const double sign = side == 0 ? 1.0 : -1.0;
    out.tau += sign * d / c;
    out.first += sign * vs / d / c;
    out.second += sign * ((ds.dot(ds) + v.dot(dds)) / d - vs * vs / (d * d * d)) / c;
  }
  return out;
}

std::vector<std::vector<double>> SrpPhat::coarse_responses(std::initializer_list<Sums> sets) {
  const int rows = int(sets.size() * pairs_.size());
  coarse_ccs_ = cv::Mat::zeros(rows, coarse_size_, CV_32F);
  int row = 0;
  for (const Sums& sums : sets) {
    for (size_t p = 0; p < pairs_.size(); ++p, ++row) {
      float* ccs = coarse_ccs_.ptr<float>(row);
      for (int b = 0; b < bins_; ++b) {
        const int k = first_bin_ + b;
        ccs[2 * k - 1] = float(sums.re[p * bins_ + b]);
        ccs[2 * k] = float(sums.im[p * bins_ + b]);
      }
    }
  }
  cv::dft(coarse_ccs_, coarse_corr_, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_ROWS);
  std::vector<std::vector<double>> out;
  for (size_t set = 0; set < sets.size(); ++set) {
    std::vector<double> coarse(grid_rad_.size(), 0.0);
    for (size_t g = 0; g < grid_rad_.size(); ++g) {
      double sum = 0;
      for (size_t p = 0; p < pairs_.size(); ++p) {
        const double lag = grid_lag_[g * pairs_.size() + p];
        const double floor_lag = std::floor(lag), t = lag - floor_lag;
        const int i0 = ((int(floor_lag) % coarse_size_) + coarse_size_) % coarse_size_;
        const int i1 = (i0 + 1) % coarse_size_;
        const float* r = coarse_corr_.ptr<float>(int(set * pairs_.size() + p));
        sum += (1 - t) * r[i0] + t * r[i1];
      }
      coarse[g] = 0.5 * sum;
    }
    out.push_back(std::move(coarse));
  }
  return out;
}

SrpPhat::Response SrpPhat::response(const Sums& sums, double azimuth_rad) const {
  const double fs = array_.sample_rate_hz, n = options_.frame_length;
  const double omega_step = 2 * M_PI * fs / n;
  Response out{0, 0, 0};
  for (size_t p = 0; p < pairs_.size(); ++p) {
    const auto [tau, tau1, tau2] = delay(p, azimuth_rad);
    double pr = std::cos(omega_step * first_bin_ * tau), pi = std::sin(omega_step * first_bin_ * tau);
    const double rr = std::cos(omega_step * tau), ri = std::sin(omega_step * tau);
    double s0 = 0, s1 = 0, s2 = 0;  // Re S0, Im S1, Re S2
    const double* gr = sums.re + p * bins_;
    const double* gi = sums.im + p * bins_;
    for (int b = 0; b < bins_; ++b) {
      const double omega = omega_step * (first_bin_ + b);
      const double tr = gr[b] * pr - gi[b] * pi, ti = gr[b] * pi + gi[b] * pr;
      s0 += tr;
      s1 += omega * ti;
      s2 += omega * omega * tr;
      const double next_r = pr * rr - pi * ri;
      pi = pr * ri + pi * rr;
      pr = next_r;
    }
    out.value += s0;
    out.first += -tau1 * s1;
    out.second += -(tau2 * s1 + tau1 * tau1 * s2);
  }
  return out;
}

std::pair<double, double> SrpPhat::refine(const Sums& sums, const std::vector<double>& coarse,
                                          size_t g) const {
  const double step = options_.coarse_step_deg * M_PI / 180.0;
  const double range_lo = options_.azimuth_min_deg * M_PI / 180.0,
               range_hi = options_.azimuth_max_deg * M_PI / 180.0;
  const double lo = std::max(range_lo, grid_rad_[g] - 4 * step);
  const double hi = std::min(range_hi, grid_rad_[g] + 4 * step);
  double azimuth = grid_rad_[g];
  if (g > 0 && g + 1 < coarse.size()) {
    const double curvature = coarse[g - 1] - 2 * coarse[g] + coarse[g + 1];
    if (curvature < 0)
      azimuth += step * std::clamp(0.5 * (coarse[g - 1] - coarse[g + 1]) / curvature, -0.5, 0.5);
  }
  Response r = response(sums, azimuth);
  bool converged = false;
  for (int iteration = 0; iteration < 12 && !converged; ++iteration) {
    if (!(r.second < 0)) break;  // not concave here: leave it to the bracketed search
    const double delta = std::clamp(-r.first / r.second, -step, step);
    const double next = std::clamp(azimuth + delta, lo, hi);
    const Response trial = response(sums, next);
    if (trial.value < r.value - 1e-9 * std::abs(r.value)) break;  // overshoot: bracketed search
    converged = std::abs(next - azimuth) < 2e-6;                  // 1e-4 deg
    azimuth = next;
    r = trial;
  }
  const bool interior = azimuth > lo + 1e-9 && azimuth < hi - 1e-9;
  if (converged && r.second < 0 && (interior || azimuth <= range_lo + 1e-9 || azimuth >= range_hi - 1e-9))
    return {azimuth, r.value};
  // Bracket: grid azimuths whose widest-pair lag is within one sample of g's.
  const size_t stride = pairs_.size(), widest = widest_pair_;
  const double lag_g = grid_lag_[g * stride + widest];
  size_t first = g, last = g;
  while (first > 0 && std::abs(grid_lag_[(first - 1) * stride + widest] - lag_g) <= 1.0) --first;
  while (last + 1 < grid_rad_.size() && std::abs(grid_lag_[(last + 1) * stride + widest] - lag_g) <= 1.0)
    ++last;
  double a = first > 0 ? grid_rad_[first - 1] : grid_rad_[first];
  double b = last + 1 < grid_rad_.size() ? grid_rad_[last + 1] : grid_rad_[last];
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - ratio * (b - a), x2 = a + ratio * (b - a);
  double f1 = response(sums, x1).value, f2 = response(sums, x2).value;
  while (b - a > 2e-5) {  // about 1e-3 deg
    if (f1 < f2) {
      a = x1, x1 = x2, f1 = f2, x2 = a + ratio * (b - a), f2 = response(sums, x2).value;
    } else {
      b = x2, x2 = x1, f2 = f1, x1 = b - ratio * (b - a), f1 = response(sums, x1).value;
    }
  }
  const double best = 0.5 * (a + b);
  const double value = response(sums, best).value;
  return value >= r.value ? std::pair{best, value} : std::pair{azimuth, r.value};
}

}  // namespace rigsense::audio
