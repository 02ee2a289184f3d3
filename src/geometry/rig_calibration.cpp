// Rig calibration from marked pairs (see rigsense/geometry/rig_calibration.hpp).
#include "rigsense/geometry/rig_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "rigsense/geometry/epnp.hpp"
#include "rigsense/geometry/register_depth.hpp"

namespace rigsense::geometry {
namespace {

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

/// Depth on the Kinect colour grid, CV_32F metres (NaN invalid).
cv::Mat depth_on_colour_grid(const SensorCalibration& kinect, const cv::Mat& depth) {
  require_depth_image(depth, "kinect_depth");
  const auto& colour = kinect.colour.intrinsics();
  if (kinect.depth && kinect.colour_from_depth) {
    const auto& K = kinect.depth->intrinsics();
    require(depth.cols == K.width && depth.rows == K.height, "kinect_depth", "is ", depth.cols, "x",
            depth.rows, " but the rig's depth camera of ", kinect.id, " is ", K.width, "x", K.height);
    require(colour.width > 0 && colour.height > 0, "rig", kinect.id,
            " colour intrinsics need the image size");
    RegistrationOptions options;
    options.encoding = kinect.depth_encoding;
    return register_depth(depth, *kinect.depth, kinect.colour, *kinect.colour_from_depth,
                          cv::Size(colour.width, colour.height), options);
  }
  if (colour.width > 0 && colour.height > 0) {
    require(depth.cols == colour.width && depth.rows == colour.height, "kinect_depth", "is ", depth.cols, "x",
            depth.rows, " but ", kinect.id,
            " has no depth camera in the rig, so it must be registered to its ", colour.width, "x",
            colour.height, " colour image");
  }
  cv::Mat metres(depth.size(), CV_32FC1);
  const RawDepthRange raw(kinect.depth_encoding);
  for (int v = 0; v < depth.rows; ++v) {
    float* out = metres.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      out[u] = depth.type() == CV_16UC1 ? raw.metres(depth.at<uint16_t>(v, u))
                                        : valid_depth_or_nan(depth.at<float>(v, u), kinect.depth_encoding);
    }
  }
  return metres;
}

/// Median of the finite depths in the window; NaN when there are none.
double window_depth(const cv::Mat& metres, const Eigen::Vector2d& pixel, int half_width) {
  const int cu = int(std::lround(pixel.x())), cv_ = int(std::lround(pixel.y()));
  std::vector<float> values;
  for (int v = cv_ - half_width; v <= cv_ + half_width; ++v) {
    if (v < 0 || v >= metres.rows) continue;
    for (int u = cu - half_width; u <= cu + half_width; ++u) {
      if (u < 0 || u >= metres.cols) continue;
      const float z = metres.at<float>(v, u);
      if (std::isfinite(z) && z > 0) values.push_back(z);
    }
  }
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

PoseResult<double> estimate_pose(const PnPPoints<double>& points, const PnPPixels<double>& pixels,
                                 const Intrinsics<double>& K, const RigCalibrationOptions& options) {
  PoseResult<double> estimate;
  double threshold = options.robust.threshold_px;
  switch (options.method) {
    case PoseMethod::robust:
      return solve_pnp_robust<double>(points, pixels, K, options.robust);
    case PoseMethod::resampled:
      estimate = solve_pnp_resampled<double>(points, pixels, K, options.resampled);
      threshold = options.resampled.threshold_px;
      break;
    case PoseMethod::epnp:
      estimate = epnp<double>(points, pixels, K);
      threshold = std::numeric_limits<double>::infinity();
      break;
  }
  if (!estimate.success || !options.refine) return estimate;
  PoseRefinementOptions lm;
  lm.inlier_threshold_px = threshold;
  PnPMask use = estimate.inlier_mask;
  if (std::isfinite(threshold)) use = (estimate.reprojection_errors_px.array() <= threshold).matrix();
  PoseResult<double> refined = refine_pose<double>(estimate.pose, points, pixels, K, lm, use);
  refined.iterations += estimate.iterations;
  return refined.success ? refined : estimate;
}

}  // namespace

std::vector<MarkedPair> parse_marked_pairs(const std::string& csv_text, const std::string& origin) {
  std::vector<MarkedPair> pairs;
  std::istringstream lines(csv_text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    line = trim(line);
    if (line.empty() || line.rfind("camera_id", 0) == 0) continue;
    std::vector<std::string> fields;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) fields.push_back(trim(cell));
    if (fields.size() != 5 || fields[0].empty()) {
      throw FileError(origin + ":" + std::to_string(number) +
                      ": expected camera_id,camera_u,camera_v,kinect_u,kinect_v, got '" + line + "'");
    }
    double values[4];
    for (int k = 0; k < 4; ++k) {
      try {
        size_t used = 0;
        values[k] = std::stod(fields[k + 1], &used);
        if (used != fields[k + 1].size() || !std::isfinite(values[k])) throw std::invalid_argument("");
      } catch (const std::exception&) {
        throw FileError(origin + ":" + std::to_string(number) + ": '" + fields[k + 1] +
                        "' is not a finite number");
      }
    }
    pairs.push_back({fields[0], {values[0], values[1]}, {values[2], values[3]}});
  }
  return pairs;
}

PoseMethod pose_method_from_name(const std::string& name) {
  if (name == "robust") return PoseMethod::robust;
  if (name == "resampled") return PoseMethod::resampled;
  if (name == "epnp") return PoseMethod::epnp;
  throw InvalidArgument("method: must be 'robust', 'resampled' or 'epnp', got '" + name + "'");
}

std::vector<MarkedPair> load_marked_pairs(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path + ": cannot open the marked pairs file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_marked_pairs(text.str(), path);
}

RigCalibrationResult calibrate_rig(const Rig& rig, const cv::Mat& kinect_depth,
                                   const std::vector<MarkedPair>& pairs,
                                   const RigCalibrationOptions& options) {
  options.check();
  const SensorCalibration& kinect = rig.sensor(options.kinect_id);
  const cv::Mat metres = depth_on_colour_grid(kinect, kinect_depth);
  const RigidTransform<double> kinect_from_world = kinect.world_from_sensor.inverse();

  // Cameras in order of first appearance.
  std::vector<std::string> camera_ids;
  std::map<std::string, std::vector<const MarkedPair*>> by_camera;
  for (const MarkedPair& pair : pairs) {
    require(pair.camera_id != options.kinect_id, "pairs", "a pair names the Kinect '", options.kinect_id,
            "' as its camera");
    (void)rig.sensor(pair.camera_id);  // throws naming the unknown id
    if (!by_camera.count(pair.camera_id)) camera_ids.push_back(pair.camera_id);
    by_camera[pair.camera_id].push_back(&pair);
  }

  RigCalibrationResult result;
  result.rig = rig;
  result.success = !camera_ids.empty();
  for (const std::string& id : camera_ids) {
    const SensorCalibration& camera = rig.sensor(id);
    CameraCalibration calibration;
    calibration.camera_id = id;
    std::vector<int> with_depth;
    for (const MarkedPair* pair : by_camera[id]) {
      PairReport report;
      report.line = int(calibration.pairs.size());
      report.camera_px = pair->camera_px;
      report.kinect_px = pair->kinect_px;
      const double z = window_depth(metres, pair->kinect_px, options.depth_window_px);
      if (std::isfinite(z)) {
        const Eigen::Vector3d in_kinect = kinect.colour.unproject(pair->kinect_px, z);  // eq 5-2
        if (in_kinect.allFinite()) {
          report.has_depth = true;
          report.point_world = kinect.world_from_sensor * in_kinect;
          with_depth.push_back(report.line);
        }
      }
      calibration.pairs.push_back(report);
    }
    if (int(with_depth.size()) < options.min_pairs) {
      calibration.message =
          "only " + std::to_string(with_depth.size()) + " of " + std::to_string(calibration.pairs.size()) +
          " pairs have a valid Kinect depth (need " + std::to_string(options.min_pairs) + ")";
      result.success = false;
      result.cameras.push_back(std::move(calibration));
      continue;
    }
    PnPPoints<double> points(with_depth.size(), 3);
    PnPPixels<double> pixels(with_depth.size(), 2);
    for (size_t k = 0; k < with_depth.size(); ++k) {
      const PairReport& report = calibration.pairs[with_depth[k]];
      points.row(k) = report.point_world.transpose();
      pixels.row(k) = camera.colour.undistort_pixel(report.camera_px).transpose();
    }
    require(pixels.allFinite(), "pairs", "a pixel of camera '", id, "' cannot be undistorted");
    calibration.estimate = estimate_pose(points, pixels, camera.colour.intrinsics(), options);
    for (size_t k = 0; k < with_depth.size(); ++k) {
      PairReport& report = calibration.pairs[with_depth[k]];
      if (calibration.estimate.reprojection_errors_px.size() == Eigen::Index(with_depth.size())) {
        report.reprojection_error_px = calibration.estimate.reprojection_errors_px(k);
        report.inlier = calibration.estimate.inlier_mask(k);
      }
    }
    calibration.success = calibration.estimate.success;
    calibration.message = calibration.estimate.message;
    if (calibration.success) {
      const RigidTransform<double> world_from_cam = calibration.estimate.pose.world_from_cam();
      calibration.kinect_from_cam = kinect_from_world * world_from_cam;
      result.rig.sensor(id).world_from_sensor = world_from_cam;
    } else {
      result.success = false;
    }
    result.cameras.push_back(std::move(calibration));
  }
  return result;
}

std::string pair_report_csv(const RigCalibrationResult& result) {
  std::ostringstream out;
  out << std::setprecision(9);
  out << "camera_id,index,camera_u,camera_v,kinect_u,kinect_v,has_depth,x_m,y_m,z_m,inlier,reprojection_"
         "error_px\n";
  for (const CameraCalibration& camera : result.cameras) {
    for (const PairReport& pair : camera.pairs) {
      out << camera.camera_id << ',' << pair.line << ',' << pair.camera_px.x() << ',' << pair.camera_px.y()
          << ',' << pair.kinect_px.x() << ',' << pair.kinect_px.y() << ',' << int(pair.has_depth) << ','
          << pair.point_world.x() << ',' << pair.point_world.y() << ',' << pair.point_world.z() << ','
          << int(pair.inlier) << ',' << pair.reprojection_error_px << '\n';
    }
  }
  return out.str();
}

}  // namespace rigsense::geometry
