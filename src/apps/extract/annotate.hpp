#pragma once
// rigsense-extract --annotate: what the chain found, drawn on a copy of the frame (boxes with ids,
// the 68 landmarks, the eye centres with their iris radius, the gaze rays and the head-pose axes;
// with --body, each person's skeleton with their id).
#include <opencv2/core.hpp>

#include <vector>

#include "columns.hpp"
#include "rigsense/face/face_extractor.hpp"
#include "rigsense/geometry/camera.hpp"

namespace rigsense::extract {

/// A BGR copy of `image` (grey is converted) with `faces` and `bodies` drawn on it. Skeletons:
/// BlazePose's bones (MediaPipe's POSE_CONNECTIONS, as rigsense.draw's 'blazepose' set) between
/// keypoints of confidence >= 0.5, the keypoints as dots, "person N" at the nose.
cv::Mat annotate(const cv::Mat& image, const std::vector<face::ExtractedFace>& faces,
                 const geometry::Intrinsics<double>& intrinsics, const std::vector<BodyRow>& bodies = {});

}  // namespace rigsense::extract
