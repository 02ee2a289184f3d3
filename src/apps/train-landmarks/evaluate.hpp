#pragma once
// The issue-4 landmark evaluation: NME per image (inter-ocular = true pupil distance), its
// median, the shares under 0.05 and 0.10, the failure rate and the pupil-error share, for the
// SDM model beside the mean shape placed in the same face box.
#include <string>
#include <vector>

#include "fgnet_set.hpp"
#include "rigsense/face/landmark_detector.hpp"

namespace rigsense::apps {

/// Prints the table (markdown) to stdout, writes one CSV row per image when `per_image_csv` is set.
int evaluate_landmarks(const std::vector<LabelledImage>& images, const face::SdmLandmarkDetector& detector,
                       const std::string& per_image_csv);

}  // namespace rigsense::apps
