#pragma once
// Spatially enhanced LBP histogram (report 001 §3.4; Ahonen, Hadid, Pietikäinen, ECCV 2004):
// the face is divided into grid_rows x grid_cols cells, one histogram of LBP codes per cell,
//   H_{j,i} = sum_{(x, y) in cell j} [LBP(x, y) = i],   i = 0 .. bins - 1,
// concatenated cell by cell (row-major) into one vector of grid_rows * grid_cols * bins values,
// optionally normalised per cell and multiplied by a per-cell weight w_j (Ahonen's weighted chi^2
// is the plain chi^2 between histograms pre-multiplied by w_j).
//
// Cell j = (a, b) covers rows [floor(a H / grid_rows), floor((a + 1) H / grid_rows)) and the same
// for columns, so every pixel is in exactly one cell (also when the grid does not divide the
// image). Border pixels count, with the zero padding of lbp.hpp (scikit-image's convention).
#include <opencv2/core.hpp>

#include <vector>

#include "rigsense/face/lbp.hpp"

namespace rigsense::face {

enum class CellNormalisation {
  none,  ///< raw counts
  l1,    ///< each cell sums to 1 (cells of different size weigh the same)
  sqrt,  ///< l1, then the square root of each bin (Hellinger: linear kernels then compare like Bhattacharyya)
};

CellNormalisation cell_normalisation_from_name(const std::string& name,
                                               const char* argument = "normalisation");

struct LbpHistogramOptions {
  LbpOptions lbp;
  int grid_rows = 8, grid_cols = 8;
  CellNormalisation normalisation = CellNormalisation::l1;
  std::vector<float> cell_weights;  ///< empty (all 1) or grid_rows * grid_cols weights >= 0, row-major

  void check(const char* argument = "histogram options") const {
    lbp.check(argument);
    require(grid_rows >= 1 && grid_cols >= 1, argument, "grid must be at least 1x1, got ", grid_rows, "x",
            grid_cols);
    require(cell_weights.empty() || int(cell_weights.size()) == grid_rows * grid_cols, argument,
            "cell_weights needs grid_rows * grid_cols = ", grid_rows * grid_cols, " values, got ",
            cell_weights.size());
    for (float w : cell_weights) {
      require(std::isfinite(w) && w >= 0, argument, "cell weights must be finite and >= 0, got ", w);
    }
  }
  int length() const { return grid_rows * grid_cols * lbp_bin_count(lbp); }
};

/// Writes the descriptor (options.length() floats) to `out`. Throws InvalidArgument for a bad
/// image (see check_lbp_image) or a grid with more cells than pixels along a side.
template <typename Pixel>
void lbp_histogram(const cv::Mat_<Pixel>& gray, const LbpHistogramOptions& options, float* out);

/// Any supported depth -> 1 x length CV_32F row.
cv::Mat lbp_histogram(const cv::Mat& gray, const LbpHistogramOptions& options = {});

namespace detail {
inline void check_histogram_input(const cv::Mat& gray, const LbpHistogramOptions& options) {
  options.check();
  check_lbp_image(gray, options.lbp);
  require(options.grid_rows <= gray.rows && options.grid_cols <= gray.cols, "grid", "a ", options.grid_rows,
          "x", options.grid_cols, " grid (rows x cols) needs at least that many pixels; the image is ",
          gray.rows, "x", gray.cols, " (rows x cols)");
}
}  // namespace detail

inline CellNormalisation cell_normalisation_from_name(const std::string& name, const char* argument) {
  if (name == "none") return CellNormalisation::none;
  if (name == "l1") return CellNormalisation::l1;
  if (name == "sqrt") return CellNormalisation::sqrt;
  throw InvalidArgument(rigsense::detail::concat(argument, ": unknown normalisation '", name,
                                                 "' (expected 'none', 'l1' or 'sqrt')"));
}

template <typename Pixel>
void lbp_histogram(const cv::Mat_<Pixel>& gray, const LbpHistogramOptions& options, float* out) {
  detail::check_histogram_input(gray, options);
  const int bins = lbp_bin_count(options.lbp);
  const int grid_rows = options.grid_rows, grid_cols = options.grid_cols;
  std::fill(out, out + size_t(options.length()), 0.0f);

  // Cell column of each image column, and the first column of each cell.
  std::vector<int> cell_of_col(gray.cols);
  for (int b = 0; b < grid_cols; ++b) {
    const int begin = int(int64_t(b) * gray.cols / grid_cols),
              end = int(int64_t(b + 1) * gray.cols / grid_cols);
    for (int c = begin; c < end; ++c) cell_of_col[c] = b;
  }
  // Counting in int32 first keeps float rounding out of the counts.
  std::vector<int32_t> counts(size_t(grid_cols) * bins);
  int cell_row = 0;
  int cell_row_end = int(int64_t(1) * gray.rows / grid_rows);
  auto flush = [&](int a) {
    for (int b = 0; b < grid_cols; ++b) {
      float* cell = out + (size_t(a) * grid_cols + b) * bins;
      const int32_t* cell_counts = counts.data() + size_t(b) * bins;
      for (int i = 0; i < bins; ++i) cell[i] = float(cell_counts[i]);
    }
    std::fill(counts.begin(), counts.end(), 0);
  };
  detail::for_each_lbp_row(gray, options.lbp, [&](int r, const int32_t* codes) {
    while (r >= cell_row_end) {  // rows are visited in order
      flush(cell_row);
      ++cell_row;
      cell_row_end = int(int64_t(cell_row + 1) * gray.rows / grid_rows);
    }
    for (int c = 0; c < gray.cols; ++c) ++counts[size_t(cell_of_col[c]) * bins + codes[c]];
  });
  flush(cell_row);

  for (int j = 0; j < grid_rows * grid_cols; ++j) {
    float* cell = out + size_t(j) * bins;
    if (options.normalisation != CellNormalisation::none) {
      double total = 0;
      for (int i = 0; i < bins; ++i) total += cell[i];
      const float scale = total > 0 ? float(1.0 / total) : 0.0f;
      for (int i = 0; i < bins; ++i) cell[i] *= scale;
      if (options.normalisation == CellNormalisation::sqrt) {
        for (int i = 0; i < bins; ++i) cell[i] = std::sqrt(cell[i]);
      }
    }
    if (!options.cell_weights.empty()) {
      const float w = options.cell_weights[j];
      for (int i = 0; i < bins; ++i) cell[i] *= w;
    }
  }
}

inline cv::Mat lbp_histogram(const cv::Mat& gray, const LbpHistogramOptions& options) {
  detail::check_histogram_input(gray, options);
  cv::Mat out(1, options.length(), CV_32F);
  float* data = out.ptr<float>();
  switch (gray.depth()) {
    case CV_8U:
      lbp_histogram(cv::Mat_<uint8_t>(gray), options, data);
      break;
    case CV_16U:
      lbp_histogram(cv::Mat_<uint16_t>(gray), options, data);
      break;
    case CV_32F:
      lbp_histogram(cv::Mat_<float>(gray), options, data);
      break;
    default:
      lbp_histogram(cv::Mat_<double>(gray), options, data);
      break;
  }
  return out;
}

}  // namespace rigsense::face
