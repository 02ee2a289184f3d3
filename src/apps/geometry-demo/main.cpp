// rigsense-geometry-demo: the geometry core on real RGB-D frames.
//  - slambook2 ch5: five depth frames back-projected (eq 5-2) and moved to the world with their
//    camera-to-world poses (eq 5-3), written as one coloured PLY point cloud;
//  - the raw NYU Depth v2 pair: depth registered to the colour camera, written as an overlay
//    PNG beside the unregistered overlay.
// Usage: rigsense-geometry-demo [--data DIR] [--out DIR]
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rigsense/geometry/backproject.hpp"
#include "rigsense/geometry/depth_io.hpp"
#include "rigsense/geometry/register_depth.hpp"
#include "rigsense/geometry/trajectory_io.hpp"

namespace fs = std::filesystem;
using namespace rigsense::geometry;

namespace {
struct Arguments {
  fs::path data = fs::path(RIGSENSE_DEFAULT_DATA_DIR);
  fs::path out = "out/geometry-demo";
};

Arguments parse(int argc, char** argv) {
  Arguments args;
  if (const char* env = std::getenv("RIGSENSE_DATA")) args.data = env;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::cout << "usage: rigsense-geometry-demo [--data DIR] [--out DIR]\n"
                   "  --data DIR  the real data folder (default ../shared/data, or $RIGSENSE_DATA)\n"
                   "  --out DIR   where the PLY cloud, overlays and report go (default out/geometry-demo)\n";
      std::exit(0);
    }
    if (i + 1 >= argc) throw std::invalid_argument(flag + ": needs a value");
    if (flag == "--data")
      args.data = argv[++i];
    else if (flag == "--out")
      args.out = argv[++i];
    else
      throw std::invalid_argument("unknown option " + flag + " (see --help)");
  }
  return args;
}

// Every 4th pixel of every frame, coloured, in the world frame.
size_t write_world_cloud(const fs::path& folder, const fs::path& ply_path, std::ostream& report) {
  const auto world_from_cam = read_tum_trajectory((folder / "pose.txt").string());
  const DepthBackprojector backprojector(
      PinholeCamera<double>(Intrinsics<double>{518.0, 519.0, 325.5, 253.5, 0.0, 640, 480}),
      DepthEncoding{1000.0, 0.0, 7.0});
  std::vector<cv::Vec3f> points;
  std::vector<cv::Vec3b> colours;
  for (size_t i = 0; i < world_from_cam.size(); ++i) {
    const std::string name = std::to_string(i + 1);
    const cv::Mat depth = cv::imread((folder / "depth" / (name + ".pgm")).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat colour = cv::imread((folder / "color" / (name + ".png")).string());
    if (depth.empty() || colour.empty())
      throw rigsense::FileError((folder / name).string() + ": frame missing");
    const auto start = std::chrono::steady_clock::now();
    const cv::Mat cloud = backprojector.backproject(depth);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const Eigen::Matrix3f R = world_from_cam[i].rotation().cast<float>();
    const Eigen::Vector3f t = world_from_cam[i].translation().cast<float>();
    size_t kept = 0;
    for (int v = 0; v < cloud.rows; v += 4) {
      for (int u = 0; u < cloud.cols; u += 4) {
        const cv::Vec3f p = cloud.at<cv::Vec3f>(v, u);
        if (std::isnan(p[2])) continue;
        const Eigen::Vector3f w = R * Eigen::Vector3f(p[0], p[1], p[2]) + t;
        points.emplace_back(w.x(), w.y(), w.z());
        colours.push_back(colour.at<cv::Vec3b>(v, u));
        ++kept;
      }
    }
    report << "slambook2 frame " << name << ": back-projected in " << ms << " ms, " << kept
           << " points kept\n";
  }
  std::ofstream ply(ply_path);
  ply << "ply\nformat ascii 1.0\nelement vertex " << points.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar "
         "green\nproperty uchar blue\nend_header\n";
  for (size_t i = 0; i < points.size(); ++i) {
    ply << points[i][0] << ' ' << points[i][1] << ' ' << points[i][2] << ' ' << int(colours[i][2]) << ' '
        << int(colours[i][1]) << ' ' << int(colours[i][0]) << '\n';
  }
  return points.size();
}

cv::Mat overlay(const cv::Mat& colour, const cv::Mat& depth_m) {
  cv::Mat scaled, colourmap, out = colour.clone();
  depth_m.convertTo(scaled, CV_8U, 255.0 / 6.0);
  cv::applyColorMap(scaled, colourmap, cv::COLORMAP_JET);
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u)
      if (std::isfinite(depth_m.at<float>(v, u)))
        out.at<cv::Vec3b>(v, u) = 0.5 * out.at<cv::Vec3b>(v, u) + 0.5 * colourmap.at<cv::Vec3b>(v, u);
  return out;
}

PinholeCamera<double> camera_from_json(const nlohmann::json& j) {
  Distortion<double> d;
  d.coefficients = {j["k1"], j["k2"], j["p1"], j["p2"], j["k3"], 0, 0, 0};
  return PinholeCamera<double>(Intrinsics<double>{j["fx"], j["fy"], j["cx"], j["cy"], 0.0, 640, 480}, d);
}

void register_nyu(const fs::path& rgbd, const fs::path& out, std::ostream& report) {
  const fs::path folder = rgbd / "open3d_testdata/RGBD/other_formats";
  const nlohmann::json nyu = nlohmann::json::parse(
      std::ifstream(rgbd / "intrinsics.json"))["open3d_testdata/RGBD/other_formats/NYU_*"];
  const cv::Mat depth_m =
      kinect_v1_disparity_to_metres(read_pgm16((folder / "NYU_depth.pgm").string(), true));
  const cv::Mat colour = cv::imread((folder / "NYU_color.ppm").string());
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = nyu["depth_to_rgb"]["R"][r][c];
    t(r) = nyu["depth_to_rgb"]["t_m"][r];
  }
  // docs/geometry.md: the toolbox's (R, t) maps colour to depth; colour_from_depth is its inverse.
  const auto colour_from_depth = RigidTransform<double>::from_approximate_rotation(R, t).inverse();
  const DepthToColourRegistration registration(camera_from_json(nyu["depth"]), camera_from_json(nyu["rgb"]),
                                               colour_from_depth, cv::Size(640, 480));
  const auto start = std::chrono::steady_clock::now();
  const cv::Mat registered = registration.register_depth(depth_m);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  cv::imwrite((out / "nyu_unregistered_overlay.png").string(), overlay(colour, depth_m));
  cv::imwrite((out / "nyu_registered_overlay.png").string(), overlay(colour, registered));
  report << "NYU pair registered to the colour camera in " << ms << " ms (with both distortion models)\n";
}
}  // namespace

int main(int argc, char** argv) {
  try {
    const Arguments args = parse(argc, argv);
    const fs::path rgbd = args.data / "rgbd";
    if (!fs::exists(rgbd)) {
      std::cerr << "rigsense-geometry-demo: real data absent: " << rgbd
                << " not found (set --data or RIGSENSE_DATA)\n";
      return 2;
    }
    fs::create_directories(args.out);
    std::ofstream report_file(args.out / "report.txt");
    std::ostringstream report;
    const size_t n = write_world_cloud(rgbd / "slambook2/ch5_rgbd", args.out / "slambook2_world.ply", report);
    report << "slambook2 world cloud: " << n << " points -> slambook2_world.ply\n";
    register_nyu(rgbd, args.out, report);
    report_file << report.str();
    std::cout << report.str();
    std::cout << fs::absolute(args.out).lexically_normal().string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "rigsense-geometry-demo: " << e.what() << "\n";
    return 1;
  }
}
