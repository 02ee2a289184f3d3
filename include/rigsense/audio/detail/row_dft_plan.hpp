#pragma once
// A forward real DFT of every row of a fixed-size CV_32F or CV_64F matrix (CCS-packed rows, the
// output of cv::dft(src, dst, cv::DFT_ROWS)), planned once. cv::dft creates and initialises a DFT
// context on every call; for the 4 x 512 frame spectra of SRP-PHAT that set-up is about a fifth of
// the transform's time (4.7 against 5.7 us per frame, docs/audio.md).
//
// The plan has scratch buffers, so one plan must not run on two threads at once: a copy makes
// its own plan (a copied SrpPhat can move to another thread).
#include <opencv2/core.hpp>
#include <opencv2/core/hal/hal.hpp>

#include "rigsense/core/errors.hpp"

namespace rigsense::audio::detail {

class RowDftPlan {
 public:
  RowDftPlan() = default;
  RowDftPlan(int rows, int cols, int depth = CV_32F) : rows_(rows), cols_(cols), depth_(depth) {
    require(depth == CV_32F || depth == CV_64F, "depth", "must be CV_32F or CV_64F, got ", depth);
    create();
  }
  RowDftPlan(const RowDftPlan& other) : rows_(other.rows_), cols_(other.cols_), depth_(other.depth_) {
    create();
  }
  RowDftPlan& operator=(const RowDftPlan& other) {
    if (this != &other) rows_ = other.rows_, cols_ = other.cols_, depth_ = other.depth_, create();
    return *this;
  }
  RowDftPlan(RowDftPlan&&) = default;
  RowDftPlan& operator=(RowDftPlan&&) = default;

  /// dst = cv::dft(src, cv::DFT_ROWS); both rows x cols of the plan's depth and continuous.
  void apply(const cv::Mat& src, cv::Mat& dst) const {
    require(plan_ && src.type() == depth_ && src.rows == rows_ && src.cols == cols_ && src.isContinuous(),
            "src", "must be a continuous ", rows_, " x ", cols_, " matrix of the plan's depth (", depth_,
            ")");
    require(dst.type() == depth_ && dst.rows == rows_ && dst.cols == cols_ && dst.isContinuous() &&
                dst.data != src.data,
            "dst", "must be a separate continuous ", rows_, " x ", cols_, " matrix of the plan's depth");
    plan_->apply(src.data, src.step, dst.data, dst.step);
  }

 private:
  void create() {
    plan_ = rows_ > 0 && cols_ > 0 ? cv::hal::DFT2D::create(cols_, rows_, depth_, 1, 1,
                                                            CV_HAL_DFT_ROWS | CV_HAL_DFT_IS_CONTINUOUS)
                                   : cv::Ptr<cv::hal::DFT2D>();
  }

  int rows_ = 0, cols_ = 0, depth_ = CV_32F;
  cv::Ptr<cv::hal::DFT2D> plan_;
};

}  // namespace rigsense::audio::detail
