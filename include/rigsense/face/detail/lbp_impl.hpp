#pragma once
// Definitions for rigsense/face/lbp.hpp. Included from there only.
#include <algorithm>
#include <cmath>
#include <vector>

namespace rigsense::face {

inline LbpMethod lbp_method_from_name(const std::string& name, const char* argument) {
  if (name == "basic") return LbpMethod::basic;
  if (name == "default" || name == "circular") return LbpMethod::circular;
  if (name == "u2" || name == "uniform" || name == "nri_uniform") return LbpMethod::uniform;
  if (name == "riu2") return LbpMethod::rotation_invariant_uniform;
  throw InvalidArgument(detail::concat(argument, ": unknown LBP method '", name,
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

/// Raw pattern -> code of the method; a table when P is small, else computed per pixel.
class LbpCodeMap {
 public:
  explicit LbpCodeMap(const LbpOptions& options)
      : method_(options.method), P_(options.effective_neighbours()) {
    if (method_ == LbpMethod::basic || method_ == LbpMethod::circular || P_ > 12) return;
    table_.resize(size_t(1) << P_);
    for (uint32_t pattern = 0; pattern < table_.size(); ++pattern) table_[pattern] = compute(pattern);
  }
  int32_t operator()(uint32_t pattern) const {
    if (method_ == LbpMethod::basic || method_ == LbpMethod::circular) return int32_t(pattern);
    return table_.empty() ? compute(pattern) : table_[pattern];
  }

 private:
  int32_t compute(uint32_t pattern) const {
    return method_ == LbpMethod::uniform ? uniform_bin(pattern, P_)
                                         : rotation_invariant_uniform_bin(pattern, P_);
  }
  LbpMethod method_;
  int P_;
  std::vector<int32_t> table_;
};

/// Calls sink(row, const int32_t* codes) for each image row, in order; the buffer is reused.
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
  std::vector<int32_t> codes(cols);
  std::vector<double> texture(P);
  for (int r = 0; r < rows; ++r) {
    const bool row_safe = r >= safe_row_begin && r < safe_row_end;
    for (int c = 0; c < cols; ++c) {
      const double centre = double(gray(r, c));
      const bool safe = row_safe && c >= safe_col_begin && c < safe_col_end;
      uint32_t pattern = 0;
      for (int p = 0; p < P; ++p) {
        const LbpSample& s = samples[p];
        double value;
        if (s.integral) {
          value = safe ? double(gray(r + s.row_offset, c + s.col_offset))
                       : checked(r + s.row_offset, c + s.col_offset);
        } else {
          const int r0 = s.row_min[r], r1 = s.row_max[r], c0 = s.col_min[c], c1 = s.col_max[c];
          const double dr = s.row_fraction[r], dc = s.col_fraction[c];
          double top_left, top_right, bottom_left, bottom_right;
          if (safe) {
            const Pixel* top = gray[r0];
            const Pixel* bottom = gray[r1];
            top_left = double(top[c0]), top_right = double(top[c1]);
            bottom_left = double(bottom[c0]), bottom_right = double(bottom[c1]);
          } else {
            top_left = checked(r0, c0), top_right = checked(r0, c1);
            bottom_left = checked(r1, c0), bottom_right = checked(r1, c1);
          }
          const double top = (1 - dc) * top_left + dc * top_right;
          const double bottom = (1 - dc) * bottom_left + dc * bottom_right;
          value = (1 - dr) * top + dr * bottom;
        }
        const bool bit = bit_on_tie ? value - centre >= 0 : value - centre > 0;
        pattern |= uint32_t(bit) << p;
      }
      codes[c] = code_map(pattern);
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
