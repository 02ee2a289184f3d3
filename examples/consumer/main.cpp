// Back-projects one synthetic depth pixel and moves it to the world frame with the installed
// rigsense headers and compiled core, and says where the installed models are found.
#include <iostream>
#include <rigsense/core/model_files.hpp>
#include <rigsense/core/version.hpp>
#include <rigsense/geometry/backproject.hpp>
#include <rigsense/geometry/rig.hpp>
#include <rigsense/rig/session.hpp>  // the session API's old path and names (rigsense::world's now) still build

int main() {
  using namespace rigsense::geometry;
  Intrinsics<double> K{525.0, 525.0, 319.5, 239.5, 0.0, 640, 480};
  cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(2000));  // 2 m everywhere
  const cv::Mat cloud = backproject(depth, K, DepthEncoding{1000.0});
  const cv::Vec3f centre = cloud.at<cv::Vec3f>(240, 320);
  const Rig rig = parse_rig(R"({"version": 1, "sensors": [{"id": "kinect0", "kind": "kinect_v1",
      "intrinsics": {"width": 640, "height": 480, "fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5},
      "world_from_sensor": {"R": [[1,0,0],[0,1,0],[0,0,1]], "t": [0, 0, 1]}}]})");
  const Eigen::Vector3d x_in_world =
      rig.sensor("kinect0").world_from_sensor * Eigen::Vector3d(centre[0], centre[1], centre[2]);
  std::cout << "rigsense " << rigsense::version() << ": centre pixel at " << x_in_world.transpose()
            << " m in the world\n";
  std::cout << "landmark model: "
            << rigsense::find_model("RIGSENSE_LANDMARK_MODEL", "landmarks/sdm_fgnet.rsm", false,
                                    "landmark model", "cmake --install puts it in <datadir>/rigsense/models")
            << "\n";
  rigsense::rig::Session session;
  if (session.version != rigsense::rig::kSessionFormatVersion ||
      session.find("kinect0", rigsense::rig::StreamKind::depth))
    return 1;
  return (x_in_world.z() > 2.99 && x_in_world.z() < 3.01) ? 0 : 1;
}
