#pragma once
// Objects on a white table in a colour image (report 001 §3.3.1):
//   1. BGR -> HSV; global threshold of V (Otsu's threshold of V unless one is given);
//   2. the largest bright blob is the table; its convex hull is kept as the table area (a hand or
//      a toy on the edge cuts a notch in the blob, not in the hull) and refreshed on demand;
//   3. inside it: grey, Otsu's threshold computed over the table pixels only, pixels darker than
//      it are object pixels, unless the two Otsu classes are closer than min_contrast grey levels
//      (a bare table: nothing to split);
//   4. connected blobs (area, centre, bounding box) above min_object_area_px are measurements;
//      blobs touching the table outline reach in from outside (a hand and arm, a sleeve) and are
//      returned apart as edge blobs, not as objects.
#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::tracking {

struct TableDetectionOptions {
  int table_value_threshold = 0;  ///< V threshold (0-255) for the table; 0: Otsu's on V
  int min_table_value = 120;      ///< Otsu's V threshold is raised to this (a dark scene has no white table)
  double min_table_fraction = 0.05;  ///< the table blob must cover this share of the image
  int table_margin_px = 4;           ///< the table area is shrunk by this so its rim is no object
  int edge_band_px = 3;              ///< blobs reaching this close to the outline are edge blobs
  double min_object_area_px = 60;    ///< smaller blobs are noise
  double max_object_fraction = 0.3;  ///< larger blobs (share of the table area) are not toys
  double min_contrast = 30;          ///< grey levels between the Otsu class means
  int open_px = 1;                   ///< radius of the opening that removes speckle (0: none)

  void check() const {
    require(table_value_threshold >= 0 && table_value_threshold <= 255, "table_value_threshold",
            "must be in [0, 255], got ", table_value_threshold);
    require(min_table_value >= 0 && min_table_value <= 255, "min_table_value", "must be in [0, 255], got ",
            min_table_value);
    require(min_table_fraction > 0 && min_table_fraction < 1, "min_table_fraction", "must be in (0, 1), got ",
            min_table_fraction);
    require(table_margin_px >= 0, "table_margin_px", "must be >= 0, got ", table_margin_px);
    require(edge_band_px >= 1, "edge_band_px", "must be >= 1, got ", edge_band_px);
    require(min_object_area_px >= 1, "min_object_area_px", "must be >= 1, got ", min_object_area_px);
    require(max_object_fraction > 0 && max_object_fraction <= 1, "max_object_fraction",
            "must be in (0, 1], got ", max_object_fraction);
    require(min_contrast >= 0, "min_contrast", "must be >= 0, got ", min_contrast);
    require(open_px >= 0, "open_px", "must be >= 0, got ", open_px);
  }
};

struct TableRegion {
  bool success = false;
  cv::Mat mask;                    ///< CV_8U 255 inside the table area (after the margin)
  std::vector<cv::Point> outline;  ///< the convex hull, pixels
  cv::Rect bbox;
  double area_px = 0;
  double value_threshold = 0;  ///< the V threshold used
};

struct Blob {
  double area_px = 0;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  ///< (u, v), centroid of the blob
  cv::Rect bbox;
};

struct TableObjects {
  bool success = false;  ///< false: no table (the region failed) or an empty image
  std::vector<Blob> objects;
  std::vector<Blob> edge_blobs;  ///< blobs touching the table outline (hands, arms)
  cv::Mat object_mask;           ///< CV_8U 255 where a pixel is darker than the Otsu threshold
  cv::Mat edge_mask;             ///< CV_8U 255 on the edge blobs' pixels (where a hand is)
  double grey_threshold = 0;     ///< Otsu's threshold over the table pixels
  double contrast = 0;           ///< difference of the Otsu class means
};

namespace detail {
/// Otsu's threshold of a 256-bin histogram; also the class means. Returns the threshold t: the
/// classes are [0, t] and (t, 255].
double otsu_from_histogram(const std::array<double, 256>& hist, double* mean_low = nullptr,
                           double* mean_high = nullptr);
}  // namespace detail

/// Steps 1-2: the table area. success=false (not a throw) when the image is empty or no bright
/// blob is big enough.
TableRegion detect_table(const cv::Mat& bgr, const TableDetectionOptions& options = {});

/// Steps 3-4 inside a table area found before (kept between frames).
TableObjects detect_objects(const cv::Mat& bgr, const TableRegion& table,
                            const TableDetectionOptions& options = {});

/// Keeps the table area between frames (report 001: "once the table area is detected, it is
/// saved"); refresh_table() finds it again on the next frame.
class TableObjectDetector {
 public:
  explicit TableObjectDetector(const TableDetectionOptions& options = {}) : options_(options) {
    options_.check();
  }

  /// Finds the table on the first frame (or after refresh_table(), or when the image size
  /// changes), then the objects inside it.
  TableObjects detect(const cv::Mat& bgr);
  void refresh_table() { table_ = TableRegion{}; }
  const TableRegion& table() const { return table_; }
  const TableDetectionOptions& options() const { return options_; }

 private:
  TableDetectionOptions options_;
  TableRegion table_;
};

}  // namespace rigsense::tracking
