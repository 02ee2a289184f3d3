#pragma once
// Facial landmarks in the 68-point FG-NET layout (the Talking-Face style layout of
// ../shared/data/landmarks/fgnet, NOT iBUG/300-W), and the .pts files they come in:
//   version: 1 / n_points: 68 / { x y ... }   (pixels, origin at the top-left pixel).
// Indices (0-based): 0-14 jaw (7 chin), 15-20 and 21-26 eyebrows, 27-30 eye A contour
// (27 outer, 28 upper lid, 29 inner, 30 lower lid), 31 pupil A, 32-36 eye B likewise, 37-47
// nose (41 subnasale), 48-67 mouth (48, 54 corners), 67 nose tip. Eye A is the image's left eye.
#include <Eigen/Core>

#include <fstream>
#include <sstream>
#include <string>

#include "rigsense/core/errors.hpp"

namespace rigsense::face {

/// N landmarks (u, v) in pixels, one per row (numpy (N, 2) layout).
using Landmarks = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

namespace fgnet {
constexpr int num_points = 68;
constexpr int chin = 7;
constexpr int outer_corner_a = 27, inner_corner_a = 29, pupil_a = 31;
constexpr int outer_corner_b = 32, inner_corner_b = 34, pupil_b = 36;
constexpr int subnasale = 41, nose_tip = 67;
constexpr int mouth_corner_a = 48, mouth_corner_b = 54;
}  // namespace fgnet

/// Reads a .pts file; throws FileError naming the file (and what is wrong) when it cannot.
inline Landmarks read_pts(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path + ": cannot open");
  std::string token;
  int n_points = -1;
  while (in >> token && token != "{") {
    if (token == "n_points:" && !(in >> n_points)) throw FileError(path + ": bad n_points");
  }
  if (token != "{") throw FileError(path + ": no '{' before the points");
  if (n_points <= 0) throw FileError(path + ": missing or non-positive n_points");
  Landmarks points(n_points, 2);
  for (int i = 0; i < n_points; ++i) {
    if (!(in >> points(i, 0) >> points(i, 1))) {
      throw FileError(path + ": point " + std::to_string(i) + " of " + std::to_string(n_points) +
                      " unreadable");
    }
  }
  if (!(in >> token) || token != "}") throw FileError(path + ": no closing '}' after the points");
  return points;
}

/// Pupil-to-pupil distance of a 68-point FG-NET shape (the normaliser of NME and eye errors).
inline double interocular_px(const Landmarks& shape) {
  require(shape.rows() == fgnet::num_points, "shape", "must have 68 FG-NET points, got ", shape.rows());
  return (shape.row(fgnet::pupil_a) - shape.row(fgnet::pupil_b)).norm();
}

}  // namespace rigsense::face
