// rigsense-calibrate: every camera's pose relative to the front Kinect from marked pairs
// (report 001 §5.2). Writes the rig file with the new poses and a CSV of every pair's error.
//
//   rigsense-calibrate --rig rig.json --pairs pairs.csv --depth kinect_depth.png --out rig_out.json
//                      [--report pairs_report.csv] [--kinect kinect0]
//                      [--method robust|resampled|epnp] [--threshold-px 8] [--seed 0]
//                      [--depth-window 2]
//   rigsense-calibrate import-dream FOLDER -o rig.json [--convention auto|pnp|kinect0_from_camera]
//                      [--settings runner-settings.json] [...]   (DREAM's calibration folder: import_dream.cpp)
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "import_dream.hpp"
#include "rigsense/geometry/rig_calibration.hpp"

namespace {

void usage() {
  std::fprintf(stderr,
               "usage: rigsense-calibrate --rig RIG.json --pairs PAIRS.csv --depth DEPTH.png --out OUT.json\n"
               "       [--report REPORT.csv] [--kinect ID] [--method robust|resampled|epnp]\n"
               "       [--threshold-px PX] [--seed N] [--depth-window W]\n"
               "PAIRS.csv lines: camera_id,camera_u,camera_v,kinect_u,kinect_v\n"
               "DEPTH: the Kinect depth image (16-bit PNG raw units, or 32-bit float TIFF/EXR metres)\n"
               "       rigsense-calibrate import-dream FOLDER -o RIG.json [...]   (DREAM's calibration folder;\n"
               "       rigsense-calibrate import-dream --help)\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rigsense::geometry;
  std::string rig_path, pairs_path, depth_path, out_path, report_path, method = "robust";
  RigCalibrationOptions options;
  if (argc >= 2 && std::string(argv[1]) == "import-dream") return import_dream_main(argc - 2, argv + 2);
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "-h" || flag == "--help") {
      usage();
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "rigsense-calibrate: %s needs a value\n", flag.c_str());
      usage();
      return 2;
    }
    const std::string value = argv[++i];
    if (flag == "--rig")
      rig_path = value;
    else if (flag == "--pairs")
      pairs_path = value;
    else if (flag == "--depth")
      depth_path = value;
    else if (flag == "--out")
      out_path = value;
    else if (flag == "--report")
      report_path = value;
    else if (flag == "--kinect")
      options.kinect_id = value;
    else if (flag == "--method")
      method = value;
    else if (flag == "--threshold-px")
      options.robust.threshold_px = options.resampled.threshold_px = std::atof(value.c_str());
    else if (flag == "--seed")
      options.robust.seed = options.resampled.seed = std::strtoull(value.c_str(), nullptr, 10);
    else if (flag == "--depth-window")
      options.depth_window_px = std::atoi(value.c_str());
    else {
      std::fprintf(stderr, "rigsense-calibrate: unknown option %s\n", flag.c_str());
      usage();
      return 2;
    }
  }
  if (rig_path.empty() || pairs_path.empty() || depth_path.empty() || out_path.empty()) {
    usage();
    return 2;
  }
  try {
    options.method = pose_method_from_name(method);
  } catch (const rigsense::InvalidArgument& e) {
    std::fprintf(stderr, "rigsense-calibrate: --%s\n", e.what());
    return 2;
  }
  try {
    const Rig rig = load_rig(rig_path);
    const auto pairs = load_marked_pairs(pairs_path);
    const cv::Mat depth = cv::imread(depth_path, cv::IMREAD_ANYDEPTH);
    if (depth.empty()) throw rigsense::FileError(depth_path + ": cannot read the depth image");
    const RigCalibrationResult result = calibrate_rig(rig, depth, pairs, options);
    for (const CameraCalibration& camera : result.cameras) {
      if (!camera.success) {
        std::printf("%-10s FAILED: %s\n", camera.camera_id.c_str(), camera.message.c_str());
        continue;
      }
      const auto& t = camera.kinect_from_cam.translation();
      const double angle_deg = Eigen::AngleAxisd(camera.kinect_from_cam.rotation()).angle() * 180 / M_PI;
      std::printf(
          "%-10s inliers %d/%d  rms %.3f px  kinect_from_cam t = (%.4f, %.4f, %.4f) m, rotation %.2f deg\n",
          camera.camera_id.c_str(), camera.estimate.num_inliers, int(camera.estimate.inlier_mask.size()),
          camera.estimate.rms_inlier_error_px, t.x(), t.y(), t.z(), angle_deg);
    }
    save_rig(result.rig, out_path);
    if (!report_path.empty()) {
      std::ofstream report(report_path);
      if (!report) throw rigsense::FileError(report_path + ": cannot write the pair report");
      report << pair_report_csv(result);
    }
    std::printf("wrote %s%s%s\n", out_path.c_str(), report_path.empty() ? "" : " and ", report_path.c_str());
    return result.success ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rigsense-calibrate: %s\n", e.what());
    return 2;
  }
}
