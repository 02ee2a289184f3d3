#pragma once
// Reads FG-NET's eyes.csv (true pupils and eye corners) for the eye-centre tests and benchmarks.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace rigsense::testing {

struct FgnetEyes {
  std::string image;
  cv::Point2d pupil_a, pupil_b, outer_a, inner_a, inner_b, outer_b;
  double iod_px = 0;
};

inline std::vector<FgnetEyes> read_fgnet_eyes(const std::string& csv_path) {
  std::ifstream in(csv_path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<FgnetEyes> rows;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(fields, cell, ',')) cells.push_back(cell);
    if (cells.size() < 16) continue;
    auto v = [&](int i) { return std::stod(cells[i]); };
    rows.push_back({cells[0],
                    {v(3), v(4)},
                    {v(5), v(6)},
                    {v(7), v(8)},
                    {v(9), v(10)},
                    {v(11), v(12)},
                    {v(13), v(14)},
                    v(15)});
  }
  return rows;
}

}  // namespace rigsense::testing
