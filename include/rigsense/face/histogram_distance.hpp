#pragma once
// Histogram comparisons for LBP descriptors (Ahonen, Hadid, Pietikäinen 2004, eqs 2-4):
//   chi-square                  chi2(S, M) = sum_i (S_i - M_i)^2 / (S_i + M_i)   (terms with S_i + M_i = 0
//   are 0) histogram intersection      D(S, M)   = sum_i min(S_i, M_i)                  (a similarity)
//   intersection distance       1 - D(S, M) / min(sum S, sum M)                  (0 for identical shapes)
// OpenCV's HISTCMP_CHISQR_ALT (used by its LBPH recogniser) is 2 chi2; FLANN's ChiSquareDistance is chi2.
// Weighted chi-square (Ahonen's w_j per cell) is chi2 of histograms whose cells were multiplied
// by w_j (LbpHistogramOptions::cell_weights), since (w a - w b)^2 / (w a + w b) = w (a - b)^2 / (a + b).
#include <algorithm>
#include <cstddef>

#include "rigsense/core/errors.hpp"

namespace rigsense::face {

template <typename Scalar>
double chi_square_distance(const Scalar* a, const Scalar* b, std::size_t n) {
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = double(a[i]) + double(b[i]);
    if (s > 0) {
      const double d = double(a[i]) - double(b[i]);
      sum += d * d / s;
    }
  }
  return sum;
}

template <typename Scalar>
double histogram_intersection(const Scalar* a, const Scalar* b, std::size_t n) {
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += std::min(double(a[i]), double(b[i]));
  return sum;
}

/// 1 - intersection / min(total a, total b); 0 when both are empty.
template <typename Scalar>
double histogram_intersection_distance(const Scalar* a, const Scalar* b, std::size_t n) {
  double total_a = 0, total_b = 0;
  for (std::size_t i = 0; i < n; ++i) total_a += a[i], total_b += b[i];
  const double smaller = std::min(total_a, total_b);
  return smaller > 0 ? 1.0 - histogram_intersection(a, b, n) / smaller : 0.0;
}

}  // namespace rigsense::face
