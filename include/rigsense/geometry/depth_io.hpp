#pragma once
// Depth image files beyond what cv::imread gets right.
#include <opencv2/core.hpp>
#include <string>

namespace rigsense::geometry {

/// Reads a binary 16-bit PGM (P5, maxval > 255) with an explicit byte order. The PGM spec says
/// big-endian (what cv::imread assumes); the NYU Depth v2 raw dumps are little-endian, and
/// reading them as big-endian gives byte-swapped garbage. Throws FileError naming the file.
cv::Mat read_pgm16(const std::string& path, bool little_endian);

/// Kinect v1 raw 11-bit disparity -> metres (NYU Depth v2 toolbox: z = 351.3 / (1092.5 - raw)).
/// raw >= 2047 (no reading) and values that give z outside (0, 10] m -> NaN. CV_16U in, CV_32F out.
cv::Mat kinect_v1_disparity_to_metres(const cv::Mat& raw_disparity);

}  // namespace rigsense::geometry
