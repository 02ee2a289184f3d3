#pragma once
// Minimum-cost rectangular assignment (the Hungarian method in its shortest-augmenting-path
// form, Jonker-Volgenant style, O(n^2 m)): used by OSPA, GOSPA and CLEAR MOT, where the
// matrices are small (targets x estimates). Rows <= columns is handled by transposing.
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace rigsense::tracking {

struct Assignment {
  std::vector<int> column_of_row;  ///< -1 where a row is unassigned (only when rows > columns)
  double total_cost = 0;
};

/// Assigns every row to a distinct column (or every column to a row when there are more rows)
/// minimising the summed cost. Costs must be finite.
inline Assignment min_cost_assignment(const Eigen::MatrixXd& cost) {
  Assignment result;
  const int rows = int(cost.rows()), cols = int(cost.cols());
  result.column_of_row.assign(rows, -1);
  if (rows == 0 || cols == 0) return result;
  const bool transposed = rows > cols;
  const Eigen::MatrixXd C = transposed ? Eigen::MatrixXd(cost.transpose()) : cost;
  const int n = int(C.rows()), m = int(C.cols());  // n <= m
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0), min_slack(m + 1);
  std::vector<int> row_of_col(m + 1, 0), way(m + 1, 0);
  std::vector<char> used(m + 1);
  for (int i = 1; i <= n; ++i) {
    row_of_col[0] = i;
    int j0 = 0;
    std::fill(min_slack.begin(), min_slack.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = row_of_col[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double slack = C(i0 - 1, j - 1) - u[i0] - v[j];
        if (slack < min_slack[j]) {
          min_slack[j] = slack;
          way[j] = j0;
        }
        if (min_slack[j] < delta) {
          delta = min_slack[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[row_of_col[j]] += delta;
          v[j] -= delta;
        } else {
          min_slack[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of_col[j0] != 0);
    do {
      const int j1 = way[j0];
      row_of_col[j0] = row_of_col[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= m; ++j) {
    const int i = row_of_col[j];
    if (i == 0) continue;
    result.total_cost += C(i - 1, j - 1);
    if (transposed) {
      result.column_of_row[j - 1] = i - 1;
    } else {
      result.column_of_row[i - 1] = j - 1;
    }
  }
  return result;
}

}  // namespace rigsense::tracking
