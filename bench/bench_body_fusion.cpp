// Fusing two 25-joint Kinect v2 skeletons of one person into the world frame.
// Peer: the weighted average of Caon et al. (the thesis's related work) written with OpenCV:
// cv::transform each sensor's joints into the world, then a per-joint weighted mean by cv::Mat
// arithmetic. It does less than ours (no association, no rejection, no provenance), so the ratio
// says what those cost.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <random>

#include "ratios.hpp"
#include "rigsense/body/fusion.hpp"

namespace {
using namespace rigsense::body;
using rigsense::geometry::RigidTransformd;

struct Scene {
  RigidTransformd world_from_a = RigidTransformd::from_axis_angle({0, 0.4, 0}, {1.2, 0, -0.4});
  RigidTransformd world_from_b = RigidTransformd::from_axis_angle({0, -0.7, 0}, {-1.6, 0.1, 0.5});
  Skeleton a, b;
  Scene() {
    std::mt19937 random(1);
    std::normal_distribution<double> noise(0, 0.02);
    Positions world(25, 3);
    for (int j = 0; j < 25; ++j) world.row(j) << 0.3 + 0.01 * j, 0.07 * j - 0.8, 2.5;
    a = Skeleton(JointSet::kinect_v2, 0, 1);
    b = Skeleton(JointSet::kinect_v2, 0, 4);
    const Positions in_a = world_from_a.inverse().apply(world), in_b = world_from_b.inverse().apply(world);
    for (int j = 0; j < 25; ++j) {
      a.set(j, in_a.row(j).transpose() + Eigen::Vector3d(noise(random), noise(random), noise(random)),
            j % 6 == 0 ? TrackingState::inferred : TrackingState::tracked, 1.0);
      if (j % 9 != 4) b.set(j, in_b.row(j).transpose(), TrackingState::tracked, 0.9);
    }
  }
};

void BM_FuseTwoV2_Ours(benchmark::State& state) {
  const Scene scene;
  const SkeletonFuser fuser({scene.world_from_a, scene.world_from_b});
  const std::vector<std::vector<Skeleton>> bodies{{scene.a}, {scene.b}};
  for (auto _ : state) {
    auto fused = fuser.fuse(bodies);
    benchmark::DoNotOptimize(fused.data());
  }
}
BENCHMARK(BM_FuseTwoV2_Ours)->Unit(benchmark::kMicrosecond);

void BM_FuseTwoV2_OpenCvWeightedMean(benchmark::State& state) {
  const Scene scene;
  auto to_cv = [](const Skeleton& s, cv::Mat& points, cv::Mat& weights) {
    points.create(s.size(), 1, CV_64FC3);
    weights.create(s.size(), 1, CV_64FC3);
    for (int j = 0; j < s.size(); ++j) {
      const double w =
          s.usable(j) ? (s.states[j] == TrackingState::tracked ? 1.0 : 0.25) * s.confidence(j) : 0.0;
      points.at<cv::Vec3d>(j) = s.usable(j)
                                    ? cv::Vec3d(s.positions_m(j, 0), s.positions_m(j, 1), s.positions_m(j, 2))
                                    : cv::Vec3d(0, 0, 0);
      weights.at<cv::Vec3d>(j) = cv::Vec3d(w, w, w);
    }
  };
  auto affine = [](const RigidTransformd& T) {
    cv::Mat m(3, 4, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m.at<double>(r, c) = T.rotation()(r, c);
      m.at<double>(r, 3) = T.translation()(r);
    }
    return m;
  };
  const cv::Mat ma = affine(scene.world_from_a), mb = affine(scene.world_from_b);
  cv::Mat pa, wa, pb, wb, world_a, world_b, sum, weight_sum, fused;
  for (auto _ : state) {
    // The conversion from the SDK's joints is part of the peer's work, as it is of ours.
    to_cv(scene.a, pa, wa);
    to_cv(scene.b, pb, wb);
    cv::transform(pa, world_a, ma);
    cv::transform(pb, world_b, mb);
    sum = world_a.mul(wa) + world_b.mul(wb);
    weight_sum = wa + wb;
    cv::divide(sum, weight_sum, fused);
    benchmark::DoNotOptimize(fused.data);
  }
}
BENCHMARK(BM_FuseTwoV2_OpenCvWeightedMean)->Unit(benchmark::kMicrosecond);

void BM_FuseViews_OursJointsOnly(benchmark::State& state) {
  const Scene scene;
  std::vector<BodyView> views{{0, scene.a}, {1, scene.b}};
  views[0].skeleton_in_world.positions_m = scene.world_from_a.apply(scene.a.positions_m);
  views[1].skeleton_in_world.positions_m = scene.world_from_b.apply(scene.b.positions_m);
  for (auto _ : state) {
    auto fused = fuse_views(views, 2);
    benchmark::DoNotOptimize(fused.skeleton.positions_m.data());
  }
}
BENCHMARK(BM_FuseViews_OursJointsOnly)->Unit(benchmark::kMicrosecond);
}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  return rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_FuseTwoV2_Ours", "BM_FuseTwoV2_OpenCvWeightedMean", 3.0,
        "(goal: within 3x of a bare weighted mean; ours also associates, rejects, records provenance)"},
       {"BM_FuseViews_OursJointsOnly", "BM_FuseTwoV2_OpenCvWeightedMean", 0, "(joint-wise part only)"}});
}
