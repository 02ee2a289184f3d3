#pragma once
// Set distances between a true set X (n points) and an estimated set Y (m points), d-dimensional.
//
// OSPA (Schuhmacher, Vo, Vo 2008, eq. 3), cut-off c, order p, n <= m after swapping:
//   d_p^c(X, Y) = ( (1/m) ( min_pi sum_i min(c, |x_i - y_pi(i)|)^p + c^p (m - n) ) )^(1/p)
// split as in Vo's ospa_dist.m into localisation ((cost/m)^(1/p)) and cardinality
// ((c^p (m-n)/m)^(1/p)) parts. OSPA(empty, empty) = 0; one empty: c.
//
// GOSPA (Rahmathullah, Garcia-Fernandez, Svensson 2017, eq. 2) with alpha = 2:
//   d = ( min_gamma sum_(i,j) in gamma |x_i - y_j|^p + c^p/2 (|X| + |Y| - 2|gamma|) )^(1/p),
// where only pairs closer than c may be assigned; missed and false parts reported separately.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "rigsense/core/errors.hpp"
#include "rigsense/tracking/assignment.hpp"

namespace rigsense::tracking {

using PointSet = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct OspaResult {
  double distance = 0;      ///< the OSPA distance (units of the points)
  double localisation = 0;  ///< the part from matched pairs
  double cardinality = 0;   ///< the part from the size difference
};

struct GospaResult {
  double distance = 0;
  double localisation = 0;  ///< sum of |x-y|^p over assigned pairs
  double missed = 0;        ///< c^p/2 per missed true point
  double false_alarms = 0;  ///< c^p/2 per false estimate
  int n_missed = 0, n_false = 0;
};

namespace detail {
inline void check_sets(const Eigen::Ref<const PointSet>& X, const Eigen::Ref<const PointSet>& Y, double c,
                       double p) {
  require(X.rows() == 0 || Y.rows() == 0 || X.cols() == Y.cols(), "Y", "must have the dimension of X (",
          X.cols(), "), got ", Y.cols());
  require(X.allFinite(), "X", "must be finite");
  require(Y.allFinite(), "Y", "must be finite");
  require(std::isfinite(c) && c > 0, "c", "must be positive and finite, got ", c);
  require(std::isfinite(p) && p >= 1, "p", "must be >= 1 and finite, got ", p);
}

/// min(c, |x_i - y_j|)^p for every pair; also the plain distances.
inline Eigen::MatrixXd cut_cost(const Eigen::Ref<const PointSet>& X, const Eigen::Ref<const PointSet>& Y,
                                double c, double p, Eigen::MatrixXd* distances = nullptr) {
  Eigen::MatrixXd cost(X.rows(), Y.rows());
  if (distances) distances->resize(X.rows(), Y.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    for (Eigen::Index j = 0; j < Y.rows(); ++j) {
      const double d = (X.row(i) - Y.row(j)).norm();
      if (distances) (*distances)(i, j) = d;
      cost(i, j) = std::pow(std::min(d, c), p);
    }
  }
  return cost;
}
}  // namespace detail

inline OspaResult ospa(const Eigen::Ref<const PointSet>& X, const Eigen::Ref<const PointSet>& Y,
                       double c = 100.0, double p = 1.0) {
  detail::check_sets(X, Y, c, p);
  const double n = double(X.rows()), m = double(Y.rows());
  OspaResult r;
  if (n == 0 && m == 0) return r;
  if (n == 0 || m == 0) {
    r.distance = r.cardinality = c;
    return r;
  }
  const double cost = min_cost_assignment(detail::cut_cost(X, Y, c, p)).total_cost;
  const double N = std::max(n, m), cp_card = std::pow(c, p) * std::abs(m - n);
  r.distance = std::pow((cp_card + cost) / N, 1.0 / p);
  r.localisation = std::pow(cost / N, 1.0 / p);
  r.cardinality = std::pow(cp_card / N, 1.0 / p);
  return r;
}

inline GospaResult gospa(const Eigen::Ref<const PointSet>& X, const Eigen::Ref<const PointSet>& Y,
                         double c = 100.0, double p = 1.0) {
  detail::check_sets(X, Y, c, p);
  GospaResult r;
  const double penalty = std::pow(c, p) / 2.0;
  const int n = int(X.rows()), m = int(Y.rows());
  r.n_missed = n;
  r.n_false = m;
  if (n > 0 && m > 0) {
    // With alpha = 2 a pair at distance >= c costs no less than leaving both unassigned, so the
    // assignment over min(d, c)^p gives the GOSPA optimum; pairs at the cut-off count as misses.
    Eigen::MatrixXd distances;
    const Assignment a = min_cost_assignment(detail::cut_cost(X, Y, c, p, &distances));
    for (int i = 0; i < n; ++i) {
      const int j = a.column_of_row[i];
      if (j < 0 || distances(i, j) >= c) continue;
      r.localisation += std::pow(distances(i, j), p);
      --r.n_missed;
      --r.n_false;
    }
  }
  r.missed = penalty * r.n_missed;
  r.false_alarms = penalty * r.n_false;
  r.distance = std::pow(r.localisation + r.missed + r.false_alarms, 1.0 / p);
  return r;
}

}  // namespace rigsense::tracking
