#pragma once
// The run's latency distribution in constant memory. The runner kept every
// frame set's latency in a vector for the whole-run median and p95: flat out that grew by about
// 2 MB a minute (the soak, scripts/soak-runner). Log-spaced bins, 1 % wide, from 1 us to 1000 s:
// a quantile is exact to within that width.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace rigsense::rig {

class LatencyHistogram {
 public:
  void add(double ms) {
    if (!std::isfinite(ms)) return;
    ++bins_[bin_of(ms)];
    ++count_;
  }
  std::int64_t count() const { return count_; }
  /// The q-quantile (0..1) as the geometric centre of its bin; NaN when empty.
  double quantile(double q) const {
    if (count_ == 0) return std::numeric_limits<double>::quiet_NaN();
    const auto rank = std::int64_t(std::clamp(q, 0.0, 1.0) * double(count_ - 1));
    std::int64_t seen = 0;
    for (std::size_t b = 0; b < kBins; ++b) {
      seen += bins_[b];
      if (seen > rank) return kMinMs * std::pow(kRatio, double(b) + 0.5);
    }
    return kMinMs * std::pow(kRatio, double(kBins));
  }

 private:
  static constexpr double kMinMs = 1e-3, kRatio = 1.01;
  static constexpr std::size_t kBins = 2084;  // 1e-3 * 1.01^2084 ~ 1e6 ms
  static std::size_t bin_of(double ms) {
    if (ms <= kMinMs) return 0;
    const double b = std::log(ms / kMinMs) / std::log(kRatio);
    return std::size_t(std::min(b, double(kBins - 1)));
  }
  std::array<std::int64_t, kBins> bins_{};
  std::int64_t count_ = 0;
};

}  // namespace rigsense::rig
