// Table and object detection in a colour image (include/rigsense/tracking/table_objects.hpp has
// the steps and their source, report 001 §3.3.1).
#include "rigsense/tracking/table_objects.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace rigsense::tracking {

namespace detail {
double otsu_from_histogram(const std::array<double, 256>& hist, double* mean_low, double* mean_high) {
  double total = 0, sum = 0;
  for (int i = 0; i < 256; ++i) {
    total += hist[i];
    sum += i * hist[i];
  }
  double best = -1, threshold = 0, w0 = 0, sum0 = 0;
  for (int t = 0; t < 255; ++t) {
    w0 += hist[t];
    sum0 += t * hist[t];
    const double w1 = total - w0;
    if (w0 <= 0 || w1 <= 0) continue;
    const double m0 = sum0 / w0, m1 = (sum - sum0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      threshold = t;
      if (mean_low) *mean_low = m0;
      if (mean_high) *mean_high = m1;
    }
  }
  return threshold;
}

}  // namespace detail

namespace {
void require_bgr(const cv::Mat& bgr) {
  require(bgr.type() == CV_8UC3, "bgr", "must be an 8-bit 3-channel (BGR) image, got type ", bgr.type());
}
}  // namespace

TableRegion detect_table(const cv::Mat& bgr, const TableDetectionOptions& options) {
  options.check();
  TableRegion region;
  if (bgr.empty()) return region;
  require_bgr(bgr);
  cv::Mat hsv, channels[3], bright;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::split(hsv, channels);
  const cv::Mat& value = channels[2];
  if (options.table_value_threshold > 0) {
    region.value_threshold = options.table_value_threshold;
    cv::threshold(value, bright, options.table_value_threshold, 255, cv::THRESH_BINARY);
  } else {
    region.value_threshold = cv::threshold(value, bright, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    if (region.value_threshold < options.min_table_value) {
      region.value_threshold = options.min_table_value;
      cv::threshold(value, bright, options.min_table_value, 255, cv::THRESH_BINARY);
    }
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(bright, labels, stats, centroids, 8, CV_32S);
  int largest = 0;
  for (int i = 1; i < n; ++i) {
    if (largest == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA))
      largest = i;
  }
  if (largest == 0 || stats.at<int>(largest, cv::CC_STAT_AREA) < options.min_table_fraction * bgr.total()) {
    return region;
  }
  const cv::Mat table_blob = labels == largest;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(table_blob, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  std::vector<cv::Point> all_points;
  for (const auto& c : contours) all_points.insert(all_points.end(), c.begin(), c.end());
  cv::convexHull(all_points, region.outline);
  region.mask = cv::Mat::zeros(bgr.size(), CV_8U);
  cv::fillConvexPoly(region.mask, region.outline, cv::Scalar(255));
  if (options.table_margin_px > 0) {
    const int k = 2 * options.table_margin_px + 1;
    cv::erode(region.mask, region.mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
  }
  region.area_px = cv::countNonZero(region.mask);
  region.bbox = cv::boundingRect(region.outline);
  region.success = region.area_px > 0;
  return region;
}

TableObjects detect_objects(const cv::Mat& bgr, const TableRegion& table,
                            const TableDetectionOptions& options) {
  options.check();
  TableObjects result;
  if (bgr.empty() || !table.success) return result;
  require_bgr(bgr);
  require(table.mask.size() == bgr.size(), "table", "was found in a ", table.mask.cols, "x", table.mask.rows,
          " image, this one is ", bgr.cols, "x", bgr.rows);
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::array<double, 256> hist{};
  for (int v = 0; v < grey.rows; ++v) {
    const uchar* g = grey.ptr<uchar>(v);
    const uchar* m = table.mask.ptr<uchar>(v);
    for (int u = 0; u < grey.cols; ++u) {
      if (m[u]) hist[g[u]] += 1;
    }
  }
  double mean_low = 0, mean_high = 0;
  result.grey_threshold = detail::otsu_from_histogram(hist, &mean_low, &mean_high);
  result.contrast = mean_high - mean_low;
  result.success = true;
  result.object_mask = cv::Mat::zeros(bgr.size(), CV_8U);
  result.edge_mask = cv::Mat::zeros(bgr.size(), CV_8U);
  if (result.contrast < options.min_contrast) return result;  // a bare table

  cv::Mat dark;
  cv::threshold(grey, dark, result.grey_threshold, 255, cv::THRESH_BINARY_INV);
  cv::bitwise_and(dark, table.mask, result.object_mask);
  if (options.open_px > 0) {
    const int k = 2 * options.open_px + 1;
    cv::morphologyEx(result.object_mask, result.object_mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(result.object_mask, labels, stats, centroids, 8, CV_32S);
  // Labels present in the band along the table outline: blobs reaching in from outside.
  cv::Mat inner;
  const int k = 2 * options.edge_band_px + 1;
  cv::erode(table.mask, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
  std::vector<char> touches(n, 0);
  for (int v = 0; v < labels.rows; ++v) {
    const int* l = labels.ptr<int>(v);
    const uchar* m = table.mask.ptr<uchar>(v);
    const uchar* in = inner.ptr<uchar>(v);
    for (int u = 0; u < labels.cols; ++u) {
      if (l[u] && m[u] && !in[u]) touches[l[u]] = 1;
    }
  }
  for (int v = 0; v < labels.rows; ++v) {
    const int* l = labels.ptr<int>(v);
    uchar* e = result.edge_mask.ptr<uchar>(v);
    for (int u = 0; u < labels.cols; ++u) {
      if (l[u] && touches[l[u]] && stats.at<int>(l[u], cv::CC_STAT_AREA) >= options.min_object_area_px)
        e[u] = 255;
    }
  }
  const double max_area = options.max_object_fraction * table.area_px;
  for (int i = 1; i < n; ++i) {
    Blob blob;
    blob.area_px = stats.at<int>(i, cv::CC_STAT_AREA);
    if (blob.area_px < options.min_object_area_px) continue;
    blob.centre_px = {centroids.at<double>(i, 0), centroids.at<double>(i, 1)};
    blob.bbox = cv::Rect(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                         stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    if (touches[i]) {
      result.edge_blobs.push_back(blob);
    } else if (blob.area_px <= max_area) {
      result.objects.push_back(blob);
    }
  }
  return result;
}

TableObjects TableObjectDetector::detect(const cv::Mat& bgr) {
  if (!table_.success || table_.mask.size() != bgr.size()) table_ = detect_table(bgr, options_);
  return detect_objects(bgr, table_, options_);
}

}  // namespace rigsense::tracking
