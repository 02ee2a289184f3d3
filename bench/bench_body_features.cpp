// The per-frame body features of one Kinect v1 skeleton: arm angles, pairwise relative positions,
// body centre, posture score, and one step of the streaming waving and posture detectors.
// Peer for the relative positions (the heaviest part): the same feature by OpenCV matrix
// arithmetic (per joint, P - repeat(p_i) and one cv::gemm with the body rotation).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "ratios.hpp"
#include "rigsense/body/posture.hpp"
#include "rigsense/body/wave.hpp"

namespace {
using namespace rigsense::body;

Skeleton standing(double t) {
  // A plausible UTKinect-like pose (metres, Kinect v1 order).
  static const double joints[20][3] = {
      {0.81, -0.06, 2.00}, {0.81, -0.01, 1.99}, {0.83, 0.29, 1.97},  {0.78, 0.47, 1.94},
      {0.71, 0.24, 2.10},  {0.72, 0.07, 2.17},  {0.70, -0.11, 2.21}, {0.66, -0.32, 2.26},
      {0.92, 0.16, 1.90},  {0.96, -0.03, 1.88}, {0.95, -0.22, 1.86}, {0.93, -0.32, 1.87},
      {0.76, -0.11, 2.05}, {0.78, -0.42, 2.11}, {0.84, -0.79, 2.02}, {0.80, -0.82, 2.09},
      {0.85, -0.15, 1.96}, {0.80, -0.46, 2.12}, {1.12, -0.67, 2.23}, {1.14, -0.70, 2.20}};
  Skeleton s(JointSet::kinect_v1, t);
  for (int j = 0; j < 20; ++j)
    s.set(j, Eigen::Vector3d(joints[j][0], joints[j][1] + 0.01 * std::sin(t), joints[j][2]));
  return s;
}

void BM_RelativePositions_Ours(benchmark::State& state) {
  const Skeleton s = standing(0);
  for (auto _ : state) {
    auto r = relative_positions(s);
    benchmark::DoNotOptimize(r->data());
  }
}
BENCHMARK(BM_RelativePositions_Ours)->Unit(benchmark::kMicrosecond);

void BM_RelativePositions_OpenCv(benchmark::State& state) {
  const Skeleton s = standing(0);
  cv::Mat points(20, 3, CV_64F);
  for (int j = 0; j < 20; ++j)
    for (int k = 0; k < 3; ++k) points.at<double>(j, k) = s.positions_m(j, k);
  const auto frame = *body_frame(s);
  cv::Mat rotation(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rotation.at<double>(r, c) = frame.axes(c, r) / frame.shoulder_width_m;
  cv::Mat out(190, 3, CV_64F), diff, rotated;
  for (auto _ : state) {
    int row = 0;
    for (int i = 0; i < 19; ++i) {
      const cv::Mat rest = points.rowRange(i + 1, 20);
      diff = cv::repeat(points.row(i), rest.rows, 1) - rest;
      cv::gemm(diff, rotation, 1.0, cv::noArray(), 0.0, rotated, cv::GEMM_2_T);
      rotated.copyTo(out.rowRange(row, row + rest.rows));
      row += rest.rows;
    }
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_RelativePositions_OpenCv)->Unit(benchmark::kMicrosecond);

void BM_FeaturesPerFrame_Ours(benchmark::State& state) {
  WaveDetector wave;
  PostureOptions options;
  options.floor = FloorPlane::at_height(-0.85);
  PostureClassifier posture(options);
  double t = 0;
  for (auto _ : state) {
    const Skeleton s = standing(t);
    t += 1.0 / 15;
    const auto angles = arm_angles_deg(s);
    const auto relative = relative_positions(s);
    const auto centre = body_centre(s);
    const bool waving = wave.push(s);
    const Posture p = posture.push(s);
    benchmark::DoNotOptimize(angles.data());
    benchmark::DoNotOptimize(relative->data());
    benchmark::DoNotOptimize(centre->data());
    benchmark::DoNotOptimize(waving);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_FeaturesPerFrame_Ours)->Unit(benchmark::kMicrosecond);

void BM_MakeSkeleton_Floor(benchmark::State& state) {
  double t = 0;
  for (auto _ : state) {
    const Skeleton s = standing(t);
    t += 1.0 / 15;
    benchmark::DoNotOptimize(s.positions_m.data());
  }
}
BENCHMARK(BM_MakeSkeleton_Floor)->Unit(benchmark::kMicrosecond);
}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  return rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_RelativePositions_Ours", "BM_RelativePositions_OpenCv", 1.0, "(goal: not slower than OpenCV)"},
       {"BM_FeaturesPerFrame_Ours", "BM_MakeSkeleton_Floor", 0, "(all features vs building the skeleton)"}});
}
