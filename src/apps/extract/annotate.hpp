#pragma once
// rigsense-extract --annotate: what the chain found, drawn on a copy of the frame (boxes with ids,
// the 68 landmarks, the eye centres with their iris radius, the gaze rays and the head-pose axes).
#include <opencv2/core.hpp>

#include <vector>

#include "rigsense/face/face_extractor.hpp"
#include "rigsense/geometry/camera.hpp"

namespace rigsense::extract {

/// A BGR copy of `image` (grey is converted) with `faces` drawn on it.
cv::Mat annotate(const cv::Mat& image, const std::vector<face::ExtractedFace>& faces,
                 const geometry::Intrinsics<double>& intrinsics);

}  // namespace rigsense::extract
