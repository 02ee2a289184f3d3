#pragma once
// Part of rigsense._face_lbp (python/src/face_lbp.cpp): LBP codes, histograms and histogram distances.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "numpy_views.hpp"
#include "rigsense/face/histogram_distance.hpp"
#include "rigsense/face/lbp_histogram.hpp"

namespace rigsense::python {
namespace py = pybind11;

inline face::LbpOptions lbp_options_from(const std::string& method, int neighbours, double radius,
                                         bool bit_on_tie) {
  face::LbpOptions options;
  options.method = face::lbp_method_from_name(method, "method");
  options.neighbours = neighbours;
  options.radius_px = radius;
  options.bit_on_tie = bit_on_tie;
  options.check("lbp options");
  return options;
}

/// A grey image view (H, W) of dtype uint8/uint16/float32/float64; ValueError naming `argument`.
inline cv::Mat grey_view(const py::array& image, const char* argument) {
  require(image.ndim() == 2, argument, "must be a 2-D grey image (H, W), got ", image.ndim(), " dimensions");
  return mat_view(image, argument, {CV_8U, CV_16U, CV_32F, CV_64F}, {1});
}

inline face::LbpHistogramOptions histogram_options_from(
    std::pair<int, int> grid, const std::string& method, int neighbours, double radius, bool bit_on_tie,
    const std::string& normalisation, const std::optional<std::vector<float>>& cell_weights) {
  face::LbpHistogramOptions options;
  options.lbp = lbp_options_from(method, neighbours, radius, bit_on_tie);
  options.grid_rows = grid.first;
  options.grid_cols = grid.second;
  options.normalisation = face::cell_normalisation_from_name(normalisation, "normalisation");
  if (cell_weights) options.cell_weights = *cell_weights;
  options.check("histogram options");
  return options;
}

/// A 1-D float view of `array` (copied to float64 when needed).
inline py::array_t<double, py::array::c_style | py::array::forcecast> histogram_vector(const py::array& array,
                                                                                       const char* argument) {
  auto out = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  require(bool(out) && out.ndim() == 1, argument, "must be a 1-D numeric array");
  return out;
}

inline void register_lbp_kernels(py::module_ m) {
  m.def(
      "lbp",
      [](const py::array& image, const std::string& method, int neighbours, double radius, bool bit_on_tie) {
        const cv::Mat gray = grey_view(image, "image");
        const face::LbpOptions options = lbp_options_from(method, neighbours, radius, bit_on_tie);
        cv::Mat codes;
        {
          py::gil_scoped_release release;
          codes = face::lbp_codes(gray, options);
        }
        return to_numpy<int32_t>(codes);
      },
      py::arg("image"), py::arg("method") = "u2", py::arg("neighbours") = 8, py::arg("radius") = 1.0,
      py::arg("bit_on_tie") = true, R"doc(
Local Binary Pattern code of every pixel (Ojala et al. 2002; report 001 section 3.4).

``LBP_{P,R} = sum_p s(g_p - g_c) 2^p`` with ``s(d) = 1`` for ``d >= 0`` (``bit_on_tie=False``:
only ``d > 0``); neighbour p at angle ``2 pi p / P`` counter-clockwise from the right, bilinear
interpolation, zero outside the image.

Parameters
----------
image : (H, W) uint8, uint16, float32 or float64
method : {'basic', 'default', 'u2', 'riu2'}
    'basic': the 3x3 square operator (256 codes); 'default': circular (P, R), 2^P codes, equal to
    scikit-image's ``local_binary_pattern(..., 'default')``; 'u2': uniform patterns, P(P-1)+3
    bins (scikit-image 'nri_uniform'); 'riu2': rotation-invariant uniform, P+2 bins
    (scikit-image 'uniform').
neighbours : int
    P (ignored by 'basic').
radius : float
    R in pixels (ignored by 'basic').

Returns
-------
(H, W) int32
)doc");

  m.def(
      "lbp_histogram",
      [](const py::array& image, std::pair<int, int> grid, const std::string& method, int neighbours,
         double radius, bool bit_on_tie, const std::string& normalisation,
         const std::optional<std::vector<float>>& cell_weights) {
        const cv::Mat gray = grey_view(image, "image");
        const face::LbpHistogramOptions options =
            histogram_options_from(grid, method, neighbours, radius, bit_on_tie, normalisation, cell_weights);
        cv::Mat histogram;
        {
          py::gil_scoped_release release;
          histogram = face::lbp_histogram(gray, options);
        }
        py::array_t<float> out(histogram.cols);
        std::copy(histogram.ptr<float>(), histogram.ptr<float>() + histogram.cols, out.mutable_data());
        return out;
      },
      py::arg("image"), py::arg("grid") = std::pair<int, int>{8, 8}, py::arg("method") = "u2",
      py::arg("neighbours") = 8, py::arg("radius") = 1.0, py::arg("bit_on_tie") = true,
      py::arg("normalisation") = "l1", py::arg("cell_weights") = py::none(), R"doc(
Spatially enhanced LBP histogram (Ahonen et al. 2004; report 001 section 3.4).

The image is split into ``grid = (rows, cols)`` cells (cell a spans rows
``[floor(a H / rows), floor((a + 1) H / rows))``), one histogram of LBP codes per cell,
concatenated row-major.

Parameters
----------
image : (H, W) uint8, uint16, float32 or float64
grid : (int, int)
    Cells along rows and columns; at most (H, W).
method, neighbours, radius, bit_on_tie :
    As for :func:`lbp`.
normalisation : {'l1', 'none', 'sqrt'}
    Per cell: sum to 1, raw counts, or square root of the l1-normalised bins (Hellinger).
cell_weights : sequence of rows*cols floats, optional
    Multiplies each cell (Ahonen's weighted chi-square).

Returns
-------
(rows * cols * bins,) float32
)doc");

  m.def(
      "chi_square_distance",
      [](const py::array& a, const py::array& b) {
        const auto x = histogram_vector(a, "a"), y = histogram_vector(b, "b");
        require(x.size() == y.size(), "b", "has ", y.size(), " bins, a has ", x.size());
        return face::chi_square_distance(x.data(), y.data(), size_t(x.size()));
      },
      py::arg("a"), py::arg("b"),
      "Chi-square distance ``sum_i (a_i - b_i)^2 / (a_i + b_i)`` (terms with a_i + b_i = 0 count 0).");
  m.def(
      "histogram_intersection",
      [](const py::array& a, const py::array& b) {
        const auto x = histogram_vector(a, "a"), y = histogram_vector(b, "b");
        require(x.size() == y.size(), "b", "has ", y.size(), " bins, a has ", x.size());
        return face::histogram_intersection(x.data(), y.data(), size_t(x.size()));
      },
      py::arg("a"), py::arg("b"), "Histogram intersection ``sum_i min(a_i, b_i)`` (a similarity).");
}

}  // namespace rigsense::python
