#pragma once
// Definitions for rigsense/face/lbp.hpp. Included from there only.
#include <algorithm>
#include <cmath>
#include <mutex>
#include <type_traits>
#include <vector>
#ifdef __SSE2__
#include <emmintrin.h>
#endif
#include <vector>

namespace rigsense::face {

inline LbpMethod lbp_method_from_name(const std::string& name, const char* argument) {
  if (name == "basic") return LbpMethod::basic;
  if (name == "default" || name == "circular") return LbpMethod::circular;
  if (name == "u2" || name == "uniform" || name == "nri_uniform") return LbpMethod::uniform;
  if (name == "riu2") return LbpMethod::rotation_invariant_uniform;
  throw InvalidArgument(rigsense::detail::concat(argument, ": unknown LBP method '", name,
                                                 "' (expected 'basic', 'default', 'u2' or 'riu2')"));
}

inline const char* lbp_method_name(LbpMethod method) {
  switch (method) {
    case LbpMethod::basic:
      return "basic";
    case LbpMethod::circular:
      return "default";
    case LbpMethod::uniform:
      return "u2";
    case LbpMethod::rotation_invariant_uniform:
      return "riu2";
  }
  return "?";
}

namespace detail {
/// Number of 0/1 changes between consecutive bits 0..P-1 (not wrapping): for a circular pattern
/// this is <= 2 exactly when the circular count is <= 2, which is how scikit-image tests it.
inline int linear_transitions(uint32_t pattern, int P) {
  int changes = 0;
  for (int i = 0; i + 1 < P; ++i) changes += ((pattern >> i) & 1u) != ((pattern >> (i + 1)) & 1u);
  return changes;
}
}  // namespace detail

inline int uniform_bin(uint32_t pattern, int P) {
  if (detail::linear_transitions(pattern, P) > 2) return P * (P - 1) + 2;
  int n_ones = 0, first_one = -1, first_zero = -1;
  for (int i = 0; i < P; ++i) {
    if ((pattern >> i) & 1u) {
      ++n_ones;
      if (first_one == -1) first_one = i;
    } else if (first_zero == -1) {
      first_zero = i;
    }
  }
  if (n_ones == 0) return 0;
  if (n_ones == P) return P * (P - 1) + 1;
  // Uniform patterns with n ones are the P rotations of one run; rot_index counts the shifts.
  const int rot_index = first_one == 0 ? n_ones - first_zero : P - first_one;
  return 1 + (n_ones - 1) * P + rot_index;
}

inline int rotation_invariant_uniform_bin(uint32_t pattern, int P) {
  if (detail::linear_transitions(pattern, P) > 2) return P + 1;
  int n_ones = 0;
  for (int i = 0; i < P; ++i) n_ones += (pattern >> i) & 1u;
  return n_ones;
}

inline void check_lbp_image(const cv::Mat& gray, const LbpOptions& options, const char* argument) {
  options.check();
  require(!gray.empty(), argument, "is empty");
  require(gray.channels() == 1, argument, "must be single-channel (grey), got ", gray.channels(),
          " channels");
  const int depth = gray.depth();
  require(depth == CV_8U || depth == CV_16U || depth == CV_32F || depth == CV_64F, argument,
          "must be uint8, uint16, float32 or float64");
  const int window = 2 * options.reach_px() + 1;
  require(gray.rows >= window && gray.cols >= window, argument, "is ", gray.cols, "x", gray.rows,
          " pixels; LBP with reach ", options.reach_px(), " needs at least ", window, "x", window);
}

namespace detail {

/// Where neighbour p of a pixel lies: an integer offset (basic operator, axis points of the
/// circle) or a bilinear sample with per-row / per-column tables (scikit-image's arithmetic:
/// r = row + rp, minr = floor(r), maxr = ceil(r), dr = r - minr).
struct LbpSample {
  double rp = 0, cp = 0;
  bool integral = false;
  int row_offset = 0, col_offset = 0;                   // when integral
  std::vector<int> row_min, row_max, col_min, col_max;  // when not integral
  std::vector<double> row_fraction, col_fraction;
};

inline double round5(double x) { return std::nearbyint(x * 1e5) / 1e5; }

inline std::vector<LbpSample> lbp_samples(const LbpOptions& options, int rows, int cols) {
  std::vector<LbpSample> samples;
  if (options.method == LbpMethod::basic) {
    static const int kRow[8] = {0, -1, -1, -1, 0, 1, 1, 1};
    static const int kCol[8] = {1, 1, 0, -1, -1, -1, 0, 1};
    for (int p = 0; p < 8; ++p) {
      LbpSample s;
      s.integral = true;
      s.row_offset = kRow[p];
      s.col_offset = kCol[p];
      s.rp = kRow[p];
      s.cp = kCol[p];
      samples.push_back(std::move(s));
    }
    return samples;
  }
  const int P = options.neighbours;
  const double R = options.radius_px;
  for (int p = 0; p < P; ++p) {
    LbpSample s;
    // scikit-image rounds the offsets to 5 decimals; so do we, to get the same codes.
    s.rp = round5(-R * std::sin(2 * M_PI * p / P));
    s.cp = round5(R * std::cos(2 * M_PI * p / P));
    s.integral = s.rp == std::floor(s.rp) && s.cp == std::floor(s.cp);
    if (s.integral) {
      s.row_offset = int(s.rp);
      s.col_offset = int(s.cp);
    } else {
      s.row_min.resize(rows), s.row_max.resize(rows), s.row_fraction.resize(rows);
      s.col_min.resize(cols), s.col_max.resize(cols), s.col_fraction.resize(cols);
      for (int r = 0; r < rows; ++r) {
        const double position = double(r) + s.rp;
        s.row_min[r] = int(std::floor(position));
        s.row_max[r] = int(std::ceil(position));
        s.row_fraction[r] = position - s.row_min[r];
      }
      for (int c = 0; c < cols; ++c) {
        const double position = double(c) + s.cp;
        s.col_min[c] = int(std::floor(position));
        s.col_max[c] = int(std::ceil(position));
        s.col_fraction[c] = position - s.col_min[c];
      }
    }
    samples.push_back(std::move(s));
  }
  return samples;
}

/// u2 / riu2 lookup table of a P-bit pattern (P <= 12), built once per (method, P) and shared.
inline const std::vector<int32_t>& lbp_code_table(LbpMethod method, int P) {
  static std::once_flag once[2][13];
  static std::vector<int32_t> tables[2][13];
  const int m = method == LbpMethod::uniform ? 0 : 1;
  std::call_once(once[m][P], [&] {
    std::vector<int32_t>& table = tables[m][P];
    table.resize(size_t(1) << P);
    for (uint32_t pattern = 0; pattern < table.size(); ++pattern) {
      table[pattern] = m == 0 ? uniform_bin(pattern, P) : rotation_invariant_uniform_bin(pattern, P);
    }
  });
  return tables[m][P];
}

/// Raw pattern -> code of the method; a table when P is small, else computed per pixel.
class LbpCodeMap {
 public:
  explicit LbpCodeMap(const LbpOptions& options)
      : method_(options.method), P_(options.effective_neighbours()) {
    if (method_ == LbpMethod::basic || method_ == LbpMethod::circular || P_ > 12) return;
    table_ = lbp_code_table(method_, P_).data();
  }
  bool identity() const { return method_ == LbpMethod::basic || method_ == LbpMethod::circular; }
  int32_t operator()(uint32_t pattern) const {
    if (identity()) return int32_t(pattern);
    if (table_) return table_[pattern];
    return method_ == LbpMethod::uniform ? uniform_bin(pattern, P_)
                                         : rotation_invariant_uniform_bin(pattern, P_);
  }

 private:
  LbpMethod method_;
  int P_;
  const int32_t* table_ = nullptr;
};

/// Bit p of pattern[c] for an integer-offset neighbour: integer pixels compare exactly as
/// integers (g_p - g_c >= 0 in double is g_p >= g_c), floating ones in double.
template <bool kBitOnTie, typename Pixel>
void integral_bits(const Pixel* __restrict neighbour, const Pixel* __restrict centre_pixels,
                   const double* __restrict centre, uint32_t* __restrict pattern, int begin, int end, int p) {
  if constexpr (std::is_integral_v<Pixel>) {
    (void)centre;
    for (int c = begin; c < end; ++c) {
      pattern[c] |= uint32_t(kBitOnTie ? neighbour[c] >= centre_pixels[c] : neighbour[c] > centre_pixels[c])
                    << p;
    }
  } else {
    (void)centre_pixels;
    for (int c = begin; c < end; ++c) {
      const double d = double(neighbour[c]) - centre[c];
      pattern[c] |= uint32_t(kBitOnTie ? d >= 0 : d > 0) << p;
    }
  }
}

/// Bit p for a bilinear neighbour, scikit-image's arithmetic term by term (the SSE2 path does
/// the same IEEE operations in the same order, two pixels at a time, so the bits are identical).
template <bool kBitOnTie>
void interpolated_bits(const double* __restrict top, const double* __restrict bottom, int c0_offset,
                       int c1_offset, double dr, const double* __restrict dcs,
                       const double* __restrict centre, uint32_t* __restrict pattern, int begin, int end,
                       int p) {
  int c = begin;
#ifdef __SSE2__
  const __m128d one = _mm_set1_pd(1.0), zero = _mm_setzero_pd();
  const __m128d weight_top = _mm_set1_pd(1 - dr), weight_bottom = _mm_set1_pd(dr);
  for (; c + 2 <= end; c += 2) {
    const __m128d dc = _mm_loadu_pd(dcs + c);
    const __m128d one_minus_dc = _mm_sub_pd(one, dc);
    const __m128d t = _mm_add_pd(_mm_mul_pd(one_minus_dc, _mm_loadu_pd(top + c + c0_offset)),
                                 _mm_mul_pd(dc, _mm_loadu_pd(top + c + c1_offset)));
    const __m128d b = _mm_add_pd(_mm_mul_pd(one_minus_dc, _mm_loadu_pd(bottom + c + c0_offset)),
                                 _mm_mul_pd(dc, _mm_loadu_pd(bottom + c + c1_offset)));
    const __m128d d = _mm_sub_pd(_mm_add_pd(_mm_mul_pd(weight_top, t), _mm_mul_pd(weight_bottom, b)),
                                 _mm_loadu_pd(centre + c));
    const int mask = _mm_movemask_pd(kBitOnTie ? _mm_cmpge_pd(d, zero) : _mm_cmpgt_pd(d, zero));
    pattern[c] |= uint32_t(mask & 1) << p;
    pattern[c + 1] |= uint32_t((mask >> 1) & 1) << p;
  }
#endif
  for (; c < end; ++c) {
    const double dc = dcs[c];
    const double t = (1 - dc) * top[c + c0_offset] + dc * top[c + c1_offset];
    const double b = (1 - dc) * bottom[c + c0_offset] + dc * bottom[c + c1_offset];
    const double d = ((1 - dr) * t + dr * b) - centre[c];
    pattern[c] |= uint32_t(kBitOnTie ? d >= 0 : d > 0) << p;
  }
}

/// Calls sink(row, const int32_t* codes) for each image row, in order; the buffer is reused.
///
/// Speed: one sample at a time over a whole row (contiguous loads the compiler vectorises), the
/// bounds checks only in the border band; interpolation weights come from the per-row and
/// per-column tables so the arithmetic stays scikit-image's, bit for bit.
template <typename Pixel, typename RowSink>
void for_each_lbp_row(const cv::Mat_<Pixel>& gray, const LbpOptions& options, RowSink&& sink) {
  const int rows = gray.rows, cols = gray.cols;
  const std::vector<LbpSample> samples = lbp_samples(options, rows, cols);
  const LbpCodeMap code_map(options);
  const int P = int(samples.size());
  const bool bit_on_tie = options.bit_on_tie;

  // Rows / columns where every neighbour of every sample lies inside the image.
  const int reach = options.reach_px();
  const int safe_row_begin = std::min(reach, rows), safe_row_end = std::max(rows - reach, safe_row_begin);
  const int safe_col_begin = std::min(reach, cols), safe_col_end = std::max(cols - reach, safe_col_begin);

  auto checked = [&](int r, int c) -> double {
    return (r >= 0 && r < rows && c >= 0 && c < cols) ? double(gray(r, c)) : 0.0;
  };
  auto set_bit = [bit_on_tie](double value, double centre) {
    return uint32_t(bit_on_tie ? value - centre >= 0 : value - centre > 0);
  };
  auto sample_value = [&](const LbpSample& s, int r, int c) -> double {
    if (s.integral) return checked(r + s.row_offset, c + s.col_offset);
    const int r0 = s.row_min[r], r1 = s.row_max[r], c0 = s.col_min[c], c1 = s.col_max[c];
    const double dr = s.row_fraction[r], dc = s.col_fraction[c];
    const double top = (1 - dc) * checked(r0, c0) + dc * checked(r0, c1);
    const double bottom = (1 - dc) * checked(r1, c0) + dc * checked(r1, c1);
    return (1 - dr) * top + dr * bottom;
  };

  // Interpolation reads double rows (converted once): the loops vectorise, the values are the same.
  cv::Mat_<double> as_double;
  if constexpr (std::is_same_v<Pixel, double>) {
    as_double = gray;
  } else {
    gray.convertTo(as_double, CV_64F);
  }
  std::vector<int32_t> codes(cols);
  std::vector<uint32_t> pattern(cols);
  std::vector<double> centre(cols);
  for (int r = 0; r < rows; ++r) {
    const Pixel* row = gray[r];
    for (int c = 0; c < cols; ++c) centre[c] = double(row[c]);
    std::fill(pattern.begin(), pattern.end(), 0u);
    const bool row_safe = r >= safe_row_begin && r < safe_row_end;
    const int begin = row_safe ? safe_col_begin : cols, end = row_safe ? safe_col_end : cols;
    for (int p = 0; p < P; ++p) {
      const LbpSample& s = samples[p];
      const uint32_t bit = 1u << p;
      // Border band: checked reads, zero outside.
      for (int c = 0; c < begin; ++c) pattern[c] |= set_bit(sample_value(s, r, c), centre[c]) ? bit : 0u;
      for (int c = end; c < cols; ++c) pattern[c] |= set_bit(sample_value(s, r, c), centre[c]) ? bit : 0u;
      if (begin >= end) continue;
      if (s.integral) {
        const Pixel* src = gray[r + s.row_offset] + s.col_offset;
        if (bit_on_tie) {
          integral_bits<true>(src, row, centre.data(), pattern.data(), begin, end, p);
        } else {
          integral_bits<false>(src, row, centre.data(), pattern.data(), begin, end, p);
        }
      } else {
        // c0 = c + floor(cp) and c1 = c0 + (cp not integral), exactly, since |cp - round(cp)| >= 1e-5.
        const int c0_offset = s.col_min[begin] - begin, c1_offset = s.col_max[begin] - begin;
        const double* top = as_double[s.row_min[r]];
        const double* bottom = as_double[s.row_max[r]];
        if (bit_on_tie) {
          interpolated_bits<true>(top, bottom, c0_offset, c1_offset, s.row_fraction[r], s.col_fraction.data(),
                                  centre.data(), pattern.data(), begin, end, p);
        } else {
          interpolated_bits<false>(top, bottom, c0_offset, c1_offset, s.row_fraction[r],
                                   s.col_fraction.data(), centre.data(), pattern.data(), begin, end, p);
        }
      }
    }
    if (code_map.identity()) {
      for (int c = 0; c < cols; ++c) codes[c] = int32_t(pattern[c]);
    } else {
      for (int c = 0; c < cols; ++c) codes[c] = code_map(pattern[c]);
    }
    sink(r, codes.data());
  }
}

}  // namespace detail

template <typename Pixel>
cv::Mat_<int32_t> lbp_codes(const cv::Mat_<Pixel>& gray, const LbpOptions& options) {
  check_lbp_image(gray, options);
  cv::Mat_<int32_t> out(gray.rows, gray.cols);
  detail::for_each_lbp_row(gray, options,
                           [&](int r, const int32_t* codes) { std::copy(codes, codes + gray.cols, out[r]); });
  return out;
}

inline cv::Mat lbp_codes(const cv::Mat& gray, const LbpOptions& options) {
  check_lbp_image(gray, options);
  switch (gray.depth()) {
    case CV_8U:
      return lbp_codes(cv::Mat_<uint8_t>(gray), options);
    case CV_16U:
      return lbp_codes(cv::Mat_<uint16_t>(gray), options);
    case CV_32F:
      return lbp_codes(cv::Mat_<float>(gray), options);
    default:
      return lbp_codes(cv::Mat_<double>(gray), options);
  }
}

}  // namespace rigsense::face
