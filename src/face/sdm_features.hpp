#pragma once
// Private to src/face: the pieces SDM fitting and training share: the similarity between the
// image and the reference frame, the warped reference-frame gradients, and the SIFT-like point
// descriptor (4x4 cells x 8 signed orientations, Gaussian-weighted, orientation-interpolated,
// L2 / clip 0.2 / L2 normalised as in Lowe's SIFT).
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "rigsense/face/landmark_detector.hpp"

namespace rigsense::face::sdm {

constexpr int cells_per_side = 4;
constexpr int orientation_bins = 8;
constexpr int descriptor_size = cells_per_side * cells_per_side * orientation_bins;  // 128

/// p' = [a -b; b a] p + t: a similarity without reflection.
struct Similarity {
  double a = 1, b = 0, tx = 0, ty = 0;

  Eigen::Vector2d apply(double x, double y) const { return {a * x - b * y + tx, b * x + a * y + ty}; }
  Eigen::Vector2d apply_linear(double x, double y) const { return {a * x - b * y, b * x + a * y}; }
  Similarity inverse() const {
    const double n = a * a + b * b;
    Similarity inv{a / n, -b / n, 0, 0};
    const Eigen::Vector2d t = inv.apply_linear(-tx, -ty);
    inv.tx = t.x();
    inv.ty = t.y();
    return inv;
  }
  Landmarks apply(const Landmarks& shape) const {
    Landmarks out(shape.rows(), 2);
    for (Eigen::Index i = 0; i < shape.rows(); ++i) out.row(i) = apply(shape(i, 0), shape(i, 1)).transpose();
    return out;
  }
  cv::Matx23d matrix() const { return {a, -b, tx, b, a, ty}; }
};

/// The least-squares similarity taking `from` onto `to` (Umeyama without reflection).
inline Similarity fit_similarity(const Landmarks& from, const Landmarks& to) {
  const Eigen::RowVector2d mf = from.colwise().mean(), mt = to.colwise().mean();
  double sxx = 0, sxy = 0, norm = 0;
  for (Eigen::Index i = 0; i < from.rows(); ++i) {
    const double x = from(i, 0) - mf.x(), y = from(i, 1) - mf.y();
    const double u = to(i, 0) - mt.x(), v = to(i, 1) - mt.y();
    sxx += x * u + y * v;
    sxy += x * v - y * u;
    norm += x * x + y * y;
  }
  Similarity s;
  s.a = norm > 0 ? sxx / norm : 1;
  s.b = norm > 0 ? sxy / norm : 0;
  const Eigen::Vector2d t = Eigen::Vector2d(mt.x(), mt.y()) - s.apply_linear(mf.x(), mf.y());
  s.tx = t.x();
  s.ty = t.y();
  return s;
}

/// CV_8UC1 view or conversion of a grey / BGR / BGRA image; InvalidArgument otherwise.
inline cv::Mat grey_of(const cv::Mat& image, const char* argument) {
  require(!image.empty(), argument, "is empty");
  require(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3 || image.channels() == 4),
          argument, "must be 8-bit grey, BGR or BGRA, got type ", image.type());
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  return grey;
}

/// Gradient magnitude and orientation of the image warped into the reference frame.
struct ReferenceGradients {
  cv::Mat magnitude, angle_bins;  // CV_32F; angle_bins in [0, 8): orientation / (2 pi / 8)

  void compute(const cv::Mat& grey, const Similarity& image_to_ref, int canvas_px) {
    cv::Mat canvas, gx, gy;
    cv::warpAffine(grey, canvas, cv::Mat(image_to_ref.matrix()), cv::Size(canvas_px, canvas_px),
                   cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    canvas.convertTo(canvas, CV_32F);
    cv::Sobel(canvas, gx, CV_32F, 1, 0, 1);
    cv::Sobel(canvas, gy, CV_32F, 0, 1, 1);
    cv::cartToPolar(gx, gy, magnitude, angle_bins);  // radians in [0, 2 pi)
    angle_bins *= orientation_bins / (2 * M_PI);
  }

  /// The 128 raw descriptor values at reference-frame point (x, y), cells of `cell_px`.
  void descriptor(double x, double y, int cell_px, float* out) const {
    std::fill(out, out + descriptor_size, 0.f);
    const int half = cells_per_side * cell_px / 2;
    const int x0 = int(std::lround(x)) - half, y0 = int(std::lround(y)) - half;
    const float inv_two_sigma2 = 1.f / (2.f * float(half * half));  // sigma = half the patch
    for (int dy = 0; dy < 2 * half; ++dy) {
      const int v = y0 + dy;
      if (v < 0 || v >= magnitude.rows) continue;
      const float* mag = magnitude.ptr<float>(v);
      const float* bin = angle_bins.ptr<float>(v);
      const int cell_row = dy / cell_px;
      const float ry = float(dy - half) + 0.5f;
      for (int dx = 0; dx < 2 * half; ++dx) {
        const int u = x0 + dx;
        if (u < 0 || u >= magnitude.cols) continue;
        const float rx = float(dx - half) + 0.5f;
        const float w = mag[u] * std::exp(-(rx * rx + ry * ry) * inv_two_sigma2);
        const float o = bin[u];
        const int b0 = int(o) % orientation_bins;
        const float f = o - std::floor(o);
        float* cell = out + (cell_row * cells_per_side + dx / cell_px) * orientation_bins;
        cell[b0] += (1 - f) * w;
        cell[(b0 + 1) % orientation_bins] += f * w;
      }
    }
    normalise(out);
  }

  static void normalise(float* d) {
    auto l2 = [d] {
      double s = 0;
      for (int i = 0; i < descriptor_size; ++i) s += double(d[i]) * d[i];
      const float scale = float(1.0 / (std::sqrt(s) + 1e-6));
      for (int i = 0; i < descriptor_size; ++i) d[i] *= scale;
    };
    l2();
    for (int i = 0; i < descriptor_size; ++i) d[i] = std::min(d[i], 0.2f);
    l2();
  }
};

/// Raw descriptors of all points of `shape_ref` (reference frame): (68 x 128) row-major floats.
inline void raw_descriptors(const ReferenceGradients& gradients, const Landmarks& shape_ref, int cell_px,
                            float* out) {
  for (Eigen::Index i = 0; i < shape_ref.rows(); ++i) {
    gradients.descriptor(shape_ref(i, 0), shape_ref(i, 1), cell_px, out + i * descriptor_size);
  }
}

/// phi: the PCA-projected descriptors of all points, concatenated (68 P).
inline Eigen::VectorXf project(const SdmStage& stage, const float* raw, int num_points) {
  const int p = int(stage.descriptor_basis.cols());
  Eigen::VectorXf phi(num_points * p);
  for (int i = 0; i < num_points; ++i) {
    const Eigen::Map<const Eigen::VectorXf> d(raw + i * descriptor_size, descriptor_size);
    phi.segment(i * p, p).noalias() = stage.descriptor_basis.transpose() * (d - stage.descriptor_mean);
  }
  return phi;
}

/// Flattened (x0, y0, x1, y1, ...) of a shape, as the regressors' 136 outputs.
inline Eigen::VectorXd flatten(const Landmarks& shape) {
  return Eigen::Map<const Eigen::VectorXd>(shape.data(), shape.size());
}

}  // namespace rigsense::face::sdm
