#pragma once
// Rig calibration from marked pairs (report 001 §5.2.1, report 000 §2.2.1-2.2.2): for every
// camera, about 20 points marked both in its image and in the front Kinect's colour image.
//   1. the Kinect depth is registered onto its colour grid (register_depth.hpp) unless it is
//      already there (no depth camera in the rig file);
//   2. each marked Kinect pixel gets the median valid depth in a small window and is
//      back-projected through the Kinect colour camera (eq 5-2), then moved into the world by the
//      Kinect's world_from_sensor: the 2D-3D pairs;
//   3. the camera's marked pixels are undistorted and its pose estimated (robust PnP by default;
//      the reports' EPnP with resampling or plain EPnP on request), giving cam_from_world;
//   4. the rig's world_from_sensor of that camera becomes world_from_cam (eq 5-3 direction), and
//      kinect_from_cam = kinect_from_world * world_from_cam is reported with every pair's error.
// The pairs file is CSV, one pair per line: camera_id,camera_u,camera_v,kinect_u,kinect_v
// (pixels; '#' starts a comment; a first line starting with "camera_id" is a header).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "rigsense/geometry/pnp_refine.hpp"
#include "rigsense/geometry/pnp_resampled.hpp"
#include "rigsense/geometry/pnp_robust.hpp"
#include "rigsense/geometry/rig.hpp"

namespace rigsense::geometry {

struct MarkedPair {
  std::string camera_id;
  Eigen::Vector2d camera_px;  ///< as marked in the camera image (distorted)
  Eigen::Vector2d kinect_px;  ///< as marked in the Kinect colour image (distorted)
};

/// Reads the CSV pairs file; throws FileError naming the file and line.
std::vector<MarkedPair> load_marked_pairs(const std::string& path);
/// Parses CSV text (`origin` names it in errors).
std::vector<MarkedPair> parse_marked_pairs(const std::string& csv_text,
                                           const std::string& origin = "<string>");

enum class PoseMethod { robust, resampled, epnp };
/// "robust", "resampled" or "epnp"; throws InvalidArgument naming `method` otherwise.
PoseMethod pose_method_from_name(const std::string& name);

struct RigCalibrationOptions {
  std::string kinect_id = "kinect0";
  PoseMethod method = PoseMethod::robust;
  RobustPnPOptions robust;
  ResampledPnPOptions resampled;
  /// LM on the inliers after EPnP / EPnP with resampling (robust refines anyway).
  bool refine = true;
  /// Median of the valid depths in the (2w+1)^2 window around a marked Kinect pixel: marks
  /// often sit on edges where single readings are missing.
  int depth_window_px = 2;
  /// Pairs whose window holds no valid depth are dropped; fewer than this many left for a
  /// camera is a failure for that camera.
  int min_pairs = 6;

  void check() const {
    require(!kinect_id.empty(), "kinect_id", "must not be empty");
    require(depth_window_px >= 0 && depth_window_px <= 20, "depth_window_px", "must be in [0, 20], got ",
            depth_window_px);
    require(min_pairs >= 4, "min_pairs", "must be at least 4, got ", min_pairs);
    robust.check();
    resampled.check();
  }
};

struct PairReport {
  int line = 0;  ///< index of the pair among this camera's pairs in the input
  Eigen::Vector2d camera_px;
  Eigen::Vector2d kinect_px;
  bool has_depth = false;
  Eigen::Vector3d point_world = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool inlier = false;
  double reprojection_error_px = std::numeric_limits<double>::quiet_NaN();
};

struct CameraCalibration {
  std::string camera_id;
  bool success = false;
  std::string message;
  PoseResult<double> estimate;             ///< cam_from_world over the pairs with depth
  RigidTransform<double> kinect_from_cam;  ///< x_in_kinect = kinect_from_cam * x_in_cam
  std::vector<PairReport> pairs;
};

struct RigCalibrationResult {
  Rig rig;  ///< the input rig with every calibrated camera's world_from_sensor replaced
  std::vector<CameraCalibration> cameras;
  bool success = false;  ///< every camera calibrated
};

/// `kinect_depth`: the Kinect's depth image (its depth camera's grid when the rig file has one,
/// else already on the colour grid), uint16 raw (the sensor's depth_scale) or float32 metres.
/// Throws InvalidArgument for unknown sensor ids or an image of the wrong size; a camera whose
/// pose cannot be estimated is success = false in its entry (the rig keeps its old pose).
RigCalibrationResult calibrate_rig(const Rig& rig, const cv::Mat& kinect_depth,
                                   const std::vector<MarkedPair>& pairs,
                                   const RigCalibrationOptions& options = {});

/// CSV of every pair: camera_id,index,camera_u,camera_v,kinect_u,kinect_v,has_depth,x_m,y_m,z_m,
/// inlier,reprojection_error_px.
std::string pair_report_csv(const RigCalibrationResult& result);

}  // namespace rigsense::geometry
