#pragma once
// Landmark errors normalised by the true pupil-to-pupil distance (interocular_px of
// landmarks.hpp), as in the issue-4 evaluation:
//   NME = mean_i |x_i - x*_i| / IOD*,    pupil error e = max(|p_a - p*_a|, |p_b - p*_b|) / IOD*.
#include <algorithm>

#include "rigsense/face/landmarks.hpp"

namespace rigsense::face {

inline double normalised_mean_error(const Landmarks& shape, const Landmarks& truth) {
  require(shape.rows() == truth.rows(), "shape", "has ", shape.rows(), " points, truth ", truth.rows());
  return (shape - truth).rowwise().norm().mean() / interocular_px(truth);
}

inline double pupil_error(const Landmarks& shape, const Landmarks& truth) {
  require(shape.rows() == fgnet::num_points, "shape", "must have 68 FG-NET points, got ", shape.rows());
  const double a = (shape.row(fgnet::pupil_a) - truth.row(fgnet::pupil_a)).norm();
  const double b = (shape.row(fgnet::pupil_b) - truth.row(fgnet::pupil_b)).norm();
  return std::max(a, b) / interocular_px(truth);
}

}  // namespace rigsense::face
