// Assignment against brute force over permutations; OSPA and GOSPA closed forms; CLEAR MOT on a
// hand-made sequence whose misses, false positives and switches are counted by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "rigsense/tracking/clear_mot.hpp"
#include "rigsense/tracking/ospa.hpp"

namespace rigsense::tracking {
namespace {

double brute_force_min(const Eigen::MatrixXd& C) {
  const bool t = C.rows() > C.cols();
  const Eigen::MatrixXd A = t ? Eigen::MatrixXd(C.transpose()) : C;
  std::vector<int> cols(A.cols());
  std::iota(cols.begin(), cols.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double s = 0;
    for (int i = 0; i < A.rows(); ++i) s += A(i, cols[i]);
    best = std::min(best, s);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

TEST(Assignment, MatchesBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> size(1, 6);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::MatrixXd C = (Eigen::MatrixXd::Random(size(rng), size(rng)).array() + 1.0) * 50.0;
    const Assignment a = min_cost_assignment(C);
    EXPECT_NEAR(a.total_cost, brute_force_min(C), 1e-9);
    std::vector<int> used;
    double sum = 0;
    for (int i = 0; i < C.rows(); ++i) {
      if (a.column_of_row[i] < 0) continue;
      used.push_back(a.column_of_row[i]);
      sum += C(i, a.column_of_row[i]);
    }
    EXPECT_EQ(int(used.size()), int(std::min(C.rows(), C.cols())));
    std::sort(used.begin(), used.end());
    EXPECT_EQ(std::unique(used.begin(), used.end()), used.end());
    EXPECT_NEAR(sum, a.total_cost, 1e-9);
  }
}

TEST(Ospa, ClosedForms) {
  PointSet X(2, 2), Y(3, 2), empty(0, 2);
  X << 0, 0, 10, 0;
  Y << 0, 3, 10, 4, 500, 500;
  // matched: 3 + 4, one extra at the cut-off: ((3 + 4 + 100) / 3)
  const OspaResult r = ospa(X, Y, 100.0, 1.0);
  EXPECT_NEAR(r.distance, 107.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.localisation, 7.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.cardinality, 100.0 / 3.0, 1e-12);
  EXPECT_NEAR(ospa(X, Y, 100.0, 2.0).distance, std::sqrt((9.0 + 16.0 + 1e4) / 3.0), 1e-12);
  EXPECT_EQ(ospa(empty, empty).distance, 0.0);
  EXPECT_EQ(ospa(X, empty, 42.0).distance, 42.0);
  EXPECT_NEAR(ospa(X, X).distance, 0.0, 1e-12);
  EXPECT_THROW(ospa(X, Y, -1.0), InvalidArgument);
  EXPECT_THROW(ospa(X, Y, 100.0, 0.5), InvalidArgument);
}

TEST(Gospa, ClosedForms) {
  PointSet X(2, 2), Y(2, 2);
  X << 0, 0, 10, 0;
  Y << 0, 3, 300, 0;  // one match at 3, one miss, one false alarm: 3 + 2 * 100 / 2
  const GospaResult r = gospa(X, Y, 100.0, 1.0);
  EXPECT_NEAR(r.distance, 103.0, 1e-12);
  EXPECT_EQ(r.n_missed, 1);
  EXPECT_EQ(r.n_false, 1);
}

TEST(ClearMot, CountsByHand) {
  ClearMotAccumulator acc(5.0);
  using P = ClearMotAccumulator::Points;
  auto points = [](std::initializer_list<double> v) {
    P p(v.size() / 2, 2);
    int i = 0;
    for (double x : v) p(i / 2, i % 2) = x, ++i;
    return p;
  };
  acc.add_frame({1, 2}, points({0, 0, 20, 0}), {10, 11}, points({1, 0, 20, 1}));  // 2 matches
  acc.add_frame({1, 2}, points({0, 0, 20, 0}), {10}, points({0, 1}));             // 1 miss
  acc.add_frame({1, 2}, points({0, 0, 20, 0}), {10, 12, 13},
                points({0, 0, 21, 0, 50, 50}));  // switch 2: 11->12, 1 FP
  const ClearMot& r = acc.result();
  EXPECT_EQ(r.truth, 6);
  EXPECT_EQ(r.matches, 5);
  EXPECT_EQ(r.misses, 1);
  EXPECT_EQ(r.false_positives, 1);
  EXPECT_EQ(r.id_switches, 1);
  EXPECT_EQ(r.id_switches_of_truth.at(2), 1);
  EXPECT_NEAR(r.mota(), 1.0 - 3.0 / 6.0, 1e-12);
  EXPECT_NEAR(r.motp(), (1 + 1 + 1 + 0 + 1) / 5.0, 1e-12);
}

}  // namespace
}  // namespace rigsense::tracking
