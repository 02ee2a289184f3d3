#include <cmath>
#include <fstream>
#include <limits>

#include "rigsense/core/errors.hpp"
#include "rigsense/geometry/depth_io.hpp"

namespace rigsense::geometry {
namespace {
// Reads the next header token of a PGM, skipping whitespace and '#' comments.
std::string next_token(std::istream& in) {
  std::string token;
  int c;
  while ((c = in.get()) != EOF) {
    if (c == '#') {
      while ((c = in.get()) != EOF && c != '\n') {
      }
      continue;
    }
    if (std::isspace(c)) {
      if (!token.empty()) break;
      continue;
    }
    token.push_back(char(c));
  }
  return token;
}
}  // namespace

cv::Mat read_pgm16(const std::string& path, bool little_endian) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open");
  if (next_token(in) != "P5") throw FileError(path + ": not a binary PGM (P5)");
  int width = 0, height = 0, maxval = 0;
  try {
    width = std::stoi(next_token(in));
    height = std::stoi(next_token(in));
    maxval = std::stoi(next_token(in));
  } catch (const std::exception&) {
    throw FileError(path + ": malformed PGM header");
  }
  if (width <= 0 || height <= 0 || maxval <= 255 || maxval > 65535) {
    throw FileError(path + ": not a 16-bit PGM (width " + std::to_string(width) + ", height " +
                    std::to_string(height) + ", maxval " + std::to_string(maxval) + ")");
  }
  cv::Mat image(height, width, CV_16UC1);
  in.read(reinterpret_cast<char*>(image.data), std::streamsize(image.total() * 2));
  if (in.gcount() != std::streamsize(image.total() * 2)) {
    throw FileError(path + ": cut off: " + std::to_string(in.gcount()) + " of " +
                    std::to_string(image.total() * 2) + " pixel bytes");
  }
  const bool host_little = [] {
    const uint16_t probe = 1;
    return *reinterpret_cast<const uint8_t*>(&probe) == 1;
  }();
  if (host_little != little_endian) {
    image.forEach<uint16_t>([](uint16_t& v, const int*) { v = uint16_t((v >> 8) | (v << 8)); });
  }
  return image;
}

cv::Mat kinect_v1_disparity_to_metres(const cv::Mat& raw_disparity) {
  require(!raw_disparity.empty() && raw_disparity.type() == CV_16UC1, "raw_disparity",
          "must be a non-empty uint16 single-channel image");
  cv::Mat metres(raw_disparity.size(), CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < raw_disparity.rows; ++v) {
    const uint16_t* in = raw_disparity.ptr<uint16_t>(v);
    float* out = metres.ptr<float>(v);
    for (int u = 0; u < raw_disparity.cols; ++u) {
      const double z = in[u] >= 2047 ? -1.0 : 351.3 / (1092.5 - in[u]);
      out[u] = (z > 0 && z <= 10.0) ? float(z) : nan;
    }
  }
  return metres;
}

}  // namespace rigsense::geometry
