#pragma once
// Google Benchmark main that also prints ours/peer ratios (medians when --benchmark_repetitions
// is given, else the single run) with the goal each ratio is held to. Machines here are noisy:
// quote medians and ratios, not absolute times.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace rigsense::bench {

struct Ratio {
  std::string numerator;    ///< benchmark name, e.g. "BM_Backproject/ours"
  std::string denominator;  ///< the peer or floor it is compared with
  double goal_max = 0;      ///< the ratio the goal allows (0: none, printed for information)
  std::string note;
};

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      std::string name = run.benchmark_name();
      const bool is_median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      if (run.run_type == Run::RT_Aggregate && !is_median) continue;
      if (is_median) name = name.substr(0, name.size() - std::string("_median").size());
      if (is_median || !from_median_[name]) {
        seconds_[name] = run.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
        from_median_[name] = is_median;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  /// Median (or single-run) CPU time per iteration (single-threaded kernels: robust to other load on the machine) in seconds; < 0 when it did not run.
  double seconds(const std::string& name) const {
    const auto it = seconds_.find(name);
    return it == seconds_.end() ? -1.0 : it->second;
  }

 private:
  std::map<std::string, double> seconds_;
  std::map<std::string, bool> from_median_;
};

inline int run_with_ratios(int argc, char** argv, const std::vector<Ratio>& ratios) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::printf("\n%-52s %-40s %9s  %s\n", "ratio (CPU time per call, median)", "", "value", "goal");
  for (const Ratio& ratio : ratios) {
    const double a = reporter.seconds(ratio.numerator), b = reporter.seconds(ratio.denominator);
    if (a < 0 || b <= 0) continue;  // filtered out by --benchmark_filter
    const double value = a / b;
    std::string goal = "-";
    if (ratio.goal_max > 0) {
      char text[64];
      std::snprintf(text, sizeof text, "<= %.2f %s", ratio.goal_max,
                    value <= ratio.goal_max ? "met" : "NOT MET");
      goal = text;
    }
    std::printf("%-52s / %-38s %9.3f  %s %s\n", ratio.numerator.c_str(), ratio.denominator.c_str(), value,
                goal.c_str(), ratio.note.c_str());
  }
  return 0;
}

}  // namespace rigsense::bench
