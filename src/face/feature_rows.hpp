#pragma once
// Private to src/face: the one check-and-convert of feature matrices that the SVM and kNN
// classifiers share (N samples x D features, float32 or float64 in; float32 continuous out).
#include <opencv2/core.hpp>

#include "rigsense/core/errors.hpp"

namespace rigsense::face::detail {

/// N x D CV_32F continuous copy of `features`; throws InvalidArgument naming `argument` for a bad
/// shape, type or value. `expected_cols` < 0: any width. `non_negative_for` non-null: values must be
/// >= 0, and the message says what needs it ("the chi2 kernel").
inline cv::Mat float_feature_rows(const cv::Mat& features, const char* argument, int expected_cols,
                                  const char* non_negative_for = nullptr) {
  require(!features.empty(), argument, "is empty");
  require(features.channels() == 1 && (features.depth() == CV_32F || features.depth() == CV_64F), argument,
          "must be a single-channel float32 or float64 matrix");
  require(expected_cols < 0 || features.cols == expected_cols, argument, "has ", features.cols,
          " columns, the model was trained on ", expected_cols);
  cv::Mat out;
  features.convertTo(out, CV_32F);
  out = out.isContinuous() ? out : out.clone();
  require(cv::checkRange(out), argument, "must be finite");
  if (non_negative_for) {
    double lowest = 0;
    cv::minMaxLoc(out, &lowest);
    require(lowest >= 0, argument, "must be >= 0 for ", non_negative_for, ", got ", lowest);
  }
  return out;
}

}  // namespace rigsense::face::detail
