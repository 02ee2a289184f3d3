// Keypoint lifting with a registered depth image (include/rigsense/body/lift_keypoints.hpp).
#include "rigsense/body/lift_keypoints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "rigsense/body/pose_estimator.hpp"
#include "rigsense/core/errors.hpp"

namespace rigsense::body {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Valid depths in the window around (u, v); empty when (u, v) is not finite or off the image.
/// With a table plane (n . p + d, n up, camera frame), samples within `margin` above it or below
/// it are dropped (step 1b).
std::vector<float> window_depths(const cv::Mat& depth, double u, double v, int radius,
                                 const Eigen::Matrix3d& K_inv, const Eigen::Vector4d* table, double margin) {
  std::vector<float> out;
  if (!std::isfinite(u) || !std::isfinite(v)) return out;
  const int cu = int(std::lround(u)), cv_ = int(std::lround(v));
  if (cu < 0 || cv_ < 0 || cu >= depth.cols || cv_ >= depth.rows) return out;
  const int y0 = std::max(0, cv_ - radius), y1 = std::min(depth.rows - 1, cv_ + radius);
  const int x0 = std::max(0, cu - radius), x1 = std::min(depth.cols - 1, cu + radius);
  out.reserve(std::size_t((y1 - y0 + 1) * (x1 - x0 + 1)));
  for (int y = y0; y <= y1; ++y) {
    const float* row = depth.ptr<float>(y);
    for (int x = x0; x <= x1; ++x) {
      if (!(std::isfinite(row[x]) && row[x] > 0)) continue;
      if (table) {
        const Eigen::Vector3d p = double(row[x]) * (K_inv * Eigen::Vector3d(x, y, 1.0));
        if (table->head<3>().dot(p) + (*table)(3) < margin) continue;
      }
      out.push_back(row[x]);
    }
  }
  return out;
}

/// Step 3 on sorted samples: the medians of the clusters big enough, nearest first.
std::vector<double> cluster_depths(std::vector<float>& samples, const LiftOptions& o) {
  std::vector<double> out;
  if (int(samples.size()) < o.min_samples) return out;
  std::sort(samples.begin(), samples.end());
  const std::size_t needed = std::max<std::size_t>(
      std::size_t(o.min_samples), std::size_t(std::ceil(o.min_cluster_fraction * samples.size())));
  std::size_t start = 0;
  for (std::size_t i = 1; i <= samples.size(); ++i) {
    if (i == samples.size() || samples[i] - samples[i - 1] > o.cluster_gap_m) {
      if (i - start >= needed) {
        const std::size_t n = i - start;
        out.push_back(n % 2 ? samples[start + n / 2]
                            : 0.5 * (double(samples[start + n / 2 - 1]) + samples[start + n / 2]));
      }
      start = i;
    }
  }
  return out;
}

double nearest_cluster_depth(std::vector<float>& samples, const LiftOptions& o) {
  const std::vector<double> c = cluster_depths(samples, o);
  return c.empty() ? kNaN : c.front();
}

struct Bone {
  int parent, child;
  bool leg;
};

/// Shoulder -> elbow -> wrist and hip -> knee -> ankle of the two layouts (parents first).
std::vector<Bone> bones(int k) {
  if (k == 33)
    return {{11, 13, false}, {13, 15, false}, {12, 14, false}, {14, 16, false},
            {23, 25, true},  {25, 27, true},  {24, 26, true},  {26, 28, true}};
  if (k == 17)
    return {{5, 7, false},  {7, 9, false},  {6, 8, false},  {8, 10, false},
            {11, 13, true}, {13, 15, true}, {12, 14, true}, {14, 16, true}};
  return {};
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// The torso keypoints of the two layouts pose_depth_offsets_m knows (shoulders and hips).
std::vector<int> torso_indices(int k) {
  if (k == 33) return {11, 12, 23, 24};
  if (k == 17) return {5, 6, 11, 12};
  return {};
}
}  // namespace

void LiftOptions::check() const {
  require(window_radius_px >= 0 && window_radius_px <= 64, "window_radius_px", "must be in [0, 64], got ",
          window_radius_px);
  require(std::isfinite(cluster_gap_m) && cluster_gap_m > 0, "cluster_gap_m", "must be positive, got ",
          cluster_gap_m);
  require(min_cluster_fraction >= 0 && min_cluster_fraction <= 1, "min_cluster_fraction",
          "must be in [0, 1], got ", min_cluster_fraction);
  require(min_samples >= 1, "min_samples", "must be at least 1, got ", min_samples);
  require(std::isfinite(background_margin_m), "background_margin_m", "must be finite, got ",
          background_margin_m);
  if (table_plane) {
    require(table_plane->allFinite() && table_plane->head<3>().norm() > 0, "table_plane",
            "must be finite with a non-zero normal (n_x, n_y, n_z, d)");
  }
  require(std::isfinite(table_margin_m), "table_margin_m", "must be finite, got ", table_margin_m);
  require(std::isfinite(max_arm_bone_m), "max_arm_bone_m", "must be finite, got ", max_arm_bone_m);
  require(std::isfinite(max_leg_bone_m), "max_leg_bone_m", "must be finite, got ", max_leg_bone_m);
  for (double d : depth_offset_m) require(std::isfinite(d), "depth_offset_m", "must be finite, got ", d);
}

std::vector<double> pose_depth_offsets_m(int keypoint_count) {
  auto by_name = [](const std::string& n) {
    auto has = [&](const char* part) { return n.find(part) != std::string::npos; };
    if (has("shoulder")) return 0.05;
    if (has("elbow")) return 0.035;
    if (has("wrist")) return 0.025;
    if (has("pinky") || has("index") || has("thumb")) return 0.01;
    if (has("hip")) return 0.07;
    if (has("knee")) return 0.05;
    if (has("ankle")) return 0.035;
    if (has("heel") || has("foot")) return 0.02;
    return 0.0;  // face points are on the surface they name
  };
  std::vector<double> out(std::size_t(std::max(keypoint_count, 0)), 0.0);
  if (keypoint_count == 33) {
    for (int i = 0; i < 33; ++i) out[std::size_t(i)] = by_name(pose_keypoint_names()[std::size_t(i)]);
  } else if (keypoint_count == 17) {
    static const char* coco[17] = {
        "nose",           "left_eye",   "right_eye",   "left_ear",   "right_ear",   "left_shoulder",
        "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hip",
        "right_hip",      "left_knee",  "right_knee",  "left_ankle", "right_ankle"};
    for (int i = 0; i < 17; ++i) out[std::size_t(i)] = by_name(coco[i]);
  }
  return out;
}

Joints3dc lift_keypoints(const KeypointsXyc& keypoints, const cv::Mat& depth_m, const Eigen::Matrix3d& K,
                         const LiftOptions& options) {
  options.check();
  require(!depth_m.empty(), "depth_m", "must not be empty");
  require(depth_m.type() == CV_32FC1, "depth_m", "must be float32 metres (CV_32FC1), got type ",
          depth_m.type());
  require(K.allFinite() && K(0, 0) > 0 && K(1, 1) > 0 && K(2, 2) == 1 && K(1, 0) == 0 && K(2, 0) == 0 &&
              K(2, 1) == 0,
          "K", "must be a finite pinhole matrix [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0");
  const int k = int(keypoints.rows());
  const std::vector<double> offsets =
      options.depth_offset_m.empty() ? pose_depth_offsets_m(k) : options.depth_offset_m;
  require(int(offsets.size()) == k, "depth_offset_m", "has ", offsets.size(), " values for ", k,
          " keypoints");

  const Eigen::Matrix3d K_inv = K.inverse();
  Eigen::Vector4d table = Eigen::Vector4d::Zero();
  if (options.table_plane) {  // normalised: n unit, pointing up
    table = *options.table_plane / options.table_plane->head<3>().norm();
  }
  // Steps 1 + 3 without the background rejection, for the torso's depth.
  std::vector<std::vector<float>> samples(static_cast<std::size_t>(k));
  std::vector<double> first(static_cast<std::size_t>(k), kNaN);
  for (int i = 0; i < k; ++i) {
    samples[std::size_t(i)] =
        window_depths(depth_m, keypoints(i, 0), keypoints(i, 1), options.window_radius_px, K_inv,
                      options.table_plane ? &table : nullptr, options.table_margin_m);
    std::vector<float> copy = samples[std::size_t(i)];
    first[std::size_t(i)] = nearest_cluster_depth(copy, options);
  }
  std::vector<double> torso;
  for (int i : torso_indices(k))
    if (std::isfinite(first[std::size_t(i)])) torso.push_back(first[std::size_t(i)]);
  if (torso.empty())
    for (double d : first)
      if (std::isfinite(d)) torso.push_back(d);
  const double reference = median(torso);

  std::vector<int> parent(std::size_t(k), -1);
  std::vector<double> max_bone(std::size_t(k), 0);
  if (options.max_arm_bone_m > 0 || options.max_leg_bone_m > 0) {
    for (const Bone& b : bones(k)) {
      const double limit = b.leg ? options.max_leg_bone_m : options.max_arm_bone_m;
      if (limit <= 0) continue;
      parent[std::size_t(b.child)] = b.parent;
      max_bone[std::size_t(b.child)] = limit;
    }
  }
  Joints3dc out(k, 4);
  for (int i = 0; i < k; ++i) {  // parents have smaller indices than their children
    std::vector<float>& s = samples[std::size_t(i)];
    if (options.background_margin_m > 0 && std::isfinite(reference)) {
      const float limit = float(reference + options.background_margin_m);
      s.erase(std::remove_if(s.begin(), s.end(), [&](float d) { return d > limit; }), s.end());
    }
    out(i, 3) = keypoints(i, 2);
    out.row(i).head<3>().setConstant(kNaN);
    const Eigen::Vector3d ray = K_inv * Eigen::Vector3d(keypoints(i, 0), keypoints(i, 1), 1.0);
    auto centre = [&](double z) {
      const Eigen::Vector3d surface = z * ray;
      return Eigen::Vector3d(surface + offsets[std::size_t(i)] * surface.normalized());
    };
    // Step 5: the nearest cluster that keeps the bone to the lifted parent no longer than a bone.
    const int p = parent[std::size_t(i)];
    const bool check = p >= 0 && out.row(p).head<3>().allFinite();
    for (double z : cluster_depths(s, options)) {
      const Eigen::Vector3d c = centre(z);
      if (check && (c - out.row(p).head<3>().transpose()).norm() > max_bone[std::size_t(i)]) continue;
      out.row(i).head<3>() = c.transpose();
      break;
    }
  }
  return out;
}

}  // namespace rigsense::body
