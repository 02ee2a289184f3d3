// GM-PHD step on the toolbox scenario (the oracle dump's measurements when present, else
// synthetic ones of the same model), and the slab merge against the all-pairs merge it replaces.
// The numpy oracle is timed against the bound filter in python/tests/test_tracking_speed.py and
// scripts/eval-tracking (same process); here the peer for the merge is the all-pairs loop.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "data_path.hpp"
#include "ratios.hpp"
#include "rigsense/tracking/cv_gm_phd.hpp"

namespace {
using namespace rigsense::tracking;

std::vector<CvGmPhdFilter::Measurements> toolbox_scans() {
  std::map<int, std::vector<Eigen::Vector2d>> by_scan;
  if (const auto folder = rigsense::testing::reference_path("gmphd/dump_vo_toolbox_seed2024_3runs")) {
    std::ifstream in(*folder / "meas.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::replace(line.begin(), line.end(), ',', ' ');
      std::istringstream fields(line);
      int run, k;
      double x, y;
      fields >> run >> k >> x >> y;
      if (run == 0) by_scan[k].push_back({x, y});
    }
  } else {  // 60 clutter points a scan and ~6 targets
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1000, 1000);
    for (int k = 1; k <= 100; ++k)
      for (int i = 0; i < 66; ++i) by_scan[k].push_back({u(rng), u(rng)});
  }
  std::vector<CvGmPhdFilter::Measurements> scans;
  for (auto& [k, points] : by_scan) {
    CvGmPhdFilter::Measurements z(points.size(), 2);
    for (size_t i = 0; i < points.size(); ++i) z.row(i) = points[i].transpose();
    scans.push_back(z);
  }
  return scans;
}

void BM_FilterStep(benchmark::State& state, GmPhdOptions options) {
  const auto scans = toolbox_scans();
  auto filter = make_filter(options);
  size_t k = 0;
  for (auto _ : state) {
    if (k == scans.size()) {
      k = 0;
      filter.reset();
    }
    benchmark::DoNotOptimize(filter.step(scans[k++]));
  }
}

ComponentList<4, double> random_components(int n) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> position(-1000, 1000), weight(1e-5, 1.0);
  ComponentList<4, double> out(n);
  for (auto& c : out) {
    c.weight = weight(rng);
    c.mean << position(rng), position(rng), 0, 0;
    c.cov = Eigen::Vector4d(100, 100, 25, 25).asDiagonal();
  }
  return out;
}

void BM_MergeSlab(benchmark::State& state) {
  const auto in = random_components(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(merge_components<4, double>(in, 4.0, MergeStyle::toolbox));
}

void BM_MergeAllPairs(benchmark::State& state) {  // gaus_merge.m's loop: every remaining one tested
  const auto in = random_components(int(state.range(0)));
  for (auto _ : state) {
    std::vector<char> left(in.size(), 1);
    ComponentList<4, double> out;
    for (;;) {
      int j = -1;
      for (int i = 0; i < int(in.size()); ++i)
        if (left[i] && (j < 0 || in[i].weight > in[j].weight)) j = i;
      if (j < 0) break;
      const Eigen::Matrix4d inverse = in[j].cov.inverse();
      GaussianComponent<4, double> m;
      m.weight = 0;
      m.mean.setZero();
      m.cov.setZero();
      for (int i = 0; i < int(in.size()); ++i) {
        if (!left[i]) continue;
        const Eigen::Vector4d d = in[i].mean - in[j].mean;
        if (d.dot(inverse * d) > 4.0) continue;
        m.weight += in[i].weight;
        m.mean += in[i].weight * in[i].mean;
        m.cov += in[i].weight * in[i].cov;
        left[i] = 0;
      }
      out.push_back(m);
    }
    benchmark::DoNotOptimize(out);
  }
}

GmPhdOptions labelled_options() {
  GmPhdOptions o = GmPhdOptions::toolbox_scenario();
  o.labelled = true;
  o.tracks.confirm_frames = 1;
  o.tracks.split_confirm_frames = 4;
  return o;
}

}  // namespace

BENCHMARK_CAPTURE(BM_FilterStep, toolbox, GmPhdOptions::toolbox_scenario());
BENCHMARK_CAPTURE(BM_FilterStep, labelled, labelled_options());
BENCHMARK(BM_MergeSlab)->Arg(100)->Arg(1000)->Arg(4000);
BENCHMARK(BM_MergeAllPairs)->Arg(100)->Arg(1000)->Arg(4000);

int main(int argc, char** argv) {
  return rigsense::bench::run_with_ratios(
      argc, argv,
      {{"BM_MergeSlab/1000", "BM_MergeAllPairs/1000", 0.5, "slab merge vs all pairs, 1000 components"},
       {"BM_MergeSlab/4000", "BM_MergeAllPairs/4000", 0.25, "slab merge vs all pairs, 4000 components"},
       {"BM_FilterStep/labelled", "BM_FilterStep/toolbox", 0, "labelled tracks cost"}});
}
