// Depth back-projection and depth-to-colour registration of 640x480 frames, beside OpenCV's
// cv::rgbd::depthTo3d and cv::rgbd::registerDepth in the same binary, with a memcpy of the
// output size as the floor. Goals (issue 2): back-projection >= 2x faster than depthTo3d and
// within 1.5x of the memcpy floor; registration >= 2x faster than registerDepth.
//   build/bench/bench_geometry_depth --benchmark_repetitions=5 --benchmark_min_time=0.2
#include <Eigen/Core>  // before opencv2/core/eigen.hpp
#include <cstring>
#include <opencv2/core/eigen.hpp>
#include <opencv2/rgbd.hpp>
#include <random>

#include "ratios.hpp"
#include "rigsense/geometry/backproject.hpp"
#include "rigsense/geometry/register_depth.hpp"

using namespace rigsense::geometry;

namespace {
const Intrinsics<double> kDepthIntrinsics{580.0, 580.0, 314.0, 238.0, 0.0, 640, 480};
const Intrinsics<double> kColourIntrinsics{525.0, 525.0, 319.5, 239.5, 0.0, 640, 480};

// A Kinect-like frame: a smooth room 1-4 m with 15 % missing readings.
const cv::Mat& kinect_like_depth_mm() {
  static const cv::Mat depth = [] {
    cv::Mat d(480, 640, CV_16UC1);
    std::mt19937 rng(1);
    std::bernoulli_distribution missing(0.15);
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u)
        d.at<uint16_t>(v, u) = missing(rng) ? 0 : uint16_t(1000 + 3 * u + 2 * v + (u / 80 % 2) * 300);
    return d;
  }();
  return depth;
}

const RigidTransform<double>& colour_from_depth() {
  static const auto T = RigidTransform<double>::from_axis_angle(Eigen::Vector3d(0.002, -0.004, 0.001),
                                                                Eigen::Vector3d(-0.025, 0, 0));
  return T;
}

void BM_Backproject_Ours(benchmark::State& state) {
  const DepthBackprojector backprojector(PinholeCamera<double>(kDepthIntrinsics), DepthEncoding{1000.0});
  cv::Mat cloud;
  for (auto _ : state) {
    backprojector.backproject(kinect_like_depth_mm(), cloud);
    benchmark::DoNotOptimize(cloud.data);
  }
}
BENCHMARK(BM_Backproject_Ours)->Unit(benchmark::kMicrosecond);

void BM_Backproject_OursOneShot(benchmark::State& state) {
  for (auto _ : state) {
    cv::Mat cloud = backproject(kinect_like_depth_mm(), kDepthIntrinsics, DepthEncoding{1000.0});
    benchmark::DoNotOptimize(cloud.data);
  }
}
BENCHMARK(BM_Backproject_OursOneShot)->Unit(benchmark::kMicrosecond);

void BM_Backproject_OpenCvDepthTo3d(benchmark::State& state) {
  const cv::Matx33f K(580.f, 0.f, 314.f, 0.f, 580.f, 238.f, 0.f, 0.f, 1.f);
  cv::Mat cloud;
  for (auto _ : state) {
    cv::rgbd::depthTo3d(kinect_like_depth_mm(), K, cloud);
    benchmark::DoNotOptimize(cloud.data);
  }
}
BENCHMARK(BM_Backproject_OpenCvDepthTo3d)->Unit(benchmark::kMicrosecond);

// The floor: writing 640x480x3 floats once (reading the 16-bit input is not even counted).
void BM_Backproject_MemcpyFloor(benchmark::State& state) {
  const cv::Mat source(480, 640, CV_32FC3, cv::Scalar::all(1.0));
  cv::Mat destination(480, 640, CV_32FC3);
  for (auto _ : state) {
    std::memcpy(destination.data, source.data, source.total() * source.elemSize());
    benchmark::DoNotOptimize(destination.data);
  }
}
BENCHMARK(BM_Backproject_MemcpyFloor)->Unit(benchmark::kMicrosecond);

void BM_Register_Ours(benchmark::State& state) {
  RegistrationOptions options;
  const DepthToColourRegistration registration(PinholeCamera<double>(kDepthIntrinsics),
                                               PinholeCamera<double>(kColourIntrinsics), colour_from_depth(),
                                               cv::Size(640, 480), options);
  cv::Mat registered;
  for (auto _ : state) {
    registration.register_depth(kinect_like_depth_mm(), registered);
    benchmark::DoNotOptimize(registered.data);
  }
}
BENCHMARK(BM_Register_Ours)->Unit(benchmark::kMicrosecond);

void BM_Register_OpenCvRegisterDepth(benchmark::State& state) {
  cv::Mat K_depth, K_colour, Rt, registered;
  cv::eigen2cv(Eigen::Matrix3d(kDepthIntrinsics.matrix()), K_depth);
  cv::eigen2cv(Eigen::Matrix3d(kColourIntrinsics.matrix()), K_colour);
  cv::eigen2cv(Eigen::Matrix4d(colour_from_depth().matrix()), Rt);
  for (auto _ : state) {
    cv::rgbd::registerDepth(K_depth, K_colour, cv::Mat(), Rt, kinect_like_depth_mm(), cv::Size(640, 480),
                            registered, false);
    benchmark::DoNotOptimize(registered.data);
  }
}
BENCHMARK(BM_Register_OpenCvRegisterDepth)->Unit(benchmark::kMicrosecond);
}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core for both sides: the goals are per core
  return rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_Backproject_Ours", "BM_Backproject_OpenCvDepthTo3d", 0.5, "(goal: >= 2x faster)"},
       {"BM_Backproject_Ours", "BM_Backproject_MemcpyFloor", 1.5, "(goal: within 1.5x of the floor)"},
       {"BM_Backproject_OursOneShot", "BM_Backproject_OpenCvDepthTo3d", 0, "(tables built per call)"},
       {"BM_Register_Ours", "BM_Register_OpenCvRegisterDepth", 0.5, "(goal: >= 2x faster)"}});
}
