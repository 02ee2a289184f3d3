#pragma once
// Wald's sequential probability ratio test for RANSAC hypothesis verification: Matas and Chum,
// "Randomized RANSAC with Sequential Probability Ratio Test", ICCV 2005, and Chum and Matas,
// "Optimal Randomized RANSAC", IEEE PAMI 30(8), 2008. A hypothesis is "good" when its
// pairs are consistent (inliers) with probability epsilon, "bad" with probability delta. The
// pairs are checked one after another with the likelihood ratio
//   lambda_j = prod_{i <= j} (x_i ? delta / epsilon : (1 - delta) / (1 - epsilon)),
// and the hypothesis is rejected as soon as lambda_j > A. A good hypothesis is rejected with
// probability at most 1 / A (Wald), which the stopping rule accounts for. The optimal A solves
//   A = t_M C / m_S + 1 + ln A,   C = (1 - delta) ln((1 - delta) / (1 - epsilon)) + delta ln(delta / epsilon)
// (PAMI 2008, by fixed-point iteration), t_M the time of one hypothesis (sample + minimal
// solver) in units of one pair's verification and m_S the hypotheses per sample.
#include <algorithm>
#include <cmath>

namespace rigsense::geometry::detail {

class SprtTest {
 public:
  /// `model_time` t_M and `models_per_sample` m_S as above.
  SprtTest(double model_time, double models_per_sample)
      : model_time_(model_time), models_per_sample_(models_per_sample) {}

  /// Sets epsilon (the best hypothesis' inlier ratio so far) and delta; the test is switched
  /// off (never rejects) unless epsilon clearly exceeds delta.
  void update(double epsilon, double delta) {
    delta = std::clamp(delta, 1e-4, 0.5);
    epsilon = std::min(epsilon, 0.999);
    active_ = epsilon > 2 * delta;
    if (!active_) return;
    log_consistent_ = std::log(delta / epsilon);
    log_inconsistent_ = std::log((1 - delta) / (1 - epsilon));
    const double C = (1 - delta) * log_inconsistent_ + delta * log_consistent_;
    const double base = model_time_ * C / models_per_sample_ + 1;
    double A = base;
    for (int i = 0; i < 10; ++i) A = base + std::log(A);
    log_threshold_ = std::log(A);
    threshold_ = A;
  }

  bool active() const { return active_; }
  /// ln lambda after `consistent` of `checked` pairs were inliers.
  double log_ratio(int consistent, int checked) const {
    return consistent * log_consistent_ + (checked - consistent) * log_inconsistent_;
  }
  bool rejects(int consistent, int checked) const {
    return active_ && log_ratio(consistent, checked) > log_threshold_;
  }
  /// The probability that a good hypothesis passes, 1 - 1/A (1 while inactive).
  double pass_probability() const { return active_ ? 1 - 1 / threshold_ : 1; }

 private:
  double model_time_, models_per_sample_;
  bool active_ = false;
  double log_consistent_ = 0, log_inconsistent_ = 0, log_threshold_ = 0, threshold_ = 1;
};

}  // namespace rigsense::geometry::detail
