#include <fstream>
#include <sstream>

#include "rigsense/geometry/trajectory_io.hpp"

namespace rigsense::geometry {
namespace {
[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  throw FileError(path + ":" + std::to_string(line) + ": " + what);
}

std::vector<double> numbers_of(const std::string& text) {
  std::istringstream in(text);
  std::vector<double> values;
  double value;
  while (in >> value) values.push_back(value);
  return values;
}

bool blank_or_comment(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == '#';
}
}  // namespace

std::vector<RigidTransform<double>> read_tum_trajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path + ": cannot open the trajectory file");
  std::vector<RigidTransform<double>> poses;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (blank_or_comment(line)) continue;
    std::vector<double> v = numbers_of(line);
    if (v.size() == 8) v.erase(v.begin());  // timestamp column
    if (v.size() != 7)
      fail(path, number, "expected 'tx ty tz qx qy qz qw', got " + std::to_string(v.size()) + " numbers");
    try {
      poses.push_back(RigidTransform<double>::from_quaternion(Eigen::Quaterniond(v[6], v[3], v[4], v[5]),
                                                              Eigen::Vector3d(v[0], v[1], v[2])));
    } catch (const InvalidArgument& e) {
      fail(path, number, e.what());
    }
  }
  return poses;
}

std::vector<RigidTransform<double>> read_redwood_trajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path + ": cannot open the trajectory file");
  std::vector<RigidTransform<double>> poses;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (blank_or_comment(line)) continue;
    if (numbers_of(line).size() != 3) fail(path, number, "expected the 'id id id' header of a frame");
    Eigen::Matrix4d T;
    for (int row = 0; row < 4; ++row) {
      if (!std::getline(in, line)) fail(path, number + 1, "cut off inside a 4x4 matrix");
      ++number;
      const std::vector<double> v = numbers_of(line);
      if (v.size() != 4) fail(path, number, "expected 4 numbers in a matrix row");
      for (int col = 0; col < 4; ++col) T(row, col) = v[col];
    }
    try {
      poses.push_back(RigidTransform<double>::from_matrix(T, 1e-5));
    } catch (const InvalidArgument& e) {
      fail(path, number, e.what());
    }
  }
  return poses;
}

}  // namespace rigsense::geometry
