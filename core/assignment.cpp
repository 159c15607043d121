#include "core/assignment.h"

#include <algorithm>
#include <limits>

#include "core/error.h"

namespace csrd {

namespace {
// n <= m; a is 1-based n x m in the classic formulation (e-maxx), kept 0-based here.
std::vector<int> assign_rows_le_cols(const std::vector<double>& a, int n, int m) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);  // p[j]: row (1-based) matched to column j
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, false);
    do {
      used[j0] = true;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a[(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  std::vector<int> row_to_col(n, -1);
  for (int j = 1; j <= m; ++j)
    if (p[j]) row_to_col[p[j] - 1] = j - 1;
  return row_to_col;
}
}  // namespace

std::vector<int> min_cost_assignment(const std::vector<double>& cost, int rows, int cols) {
  CSRD_CHECK(static_cast<int>(cost.size()) == rows * cols, "cost matrix size");
  if (rows == 0 || cols == 0) return std::vector<int>(rows, -1);
  if (rows <= cols) return assign_rows_le_cols(cost, rows, cols);
  std::vector<double> t(cost.size());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) t[c * rows + r] = cost[r * cols + c];
  const std::vector<int> col_to_row = assign_rows_le_cols(t, cols, rows);
  std::vector<int> row_to_col(rows, -1);
  for (int c = 0; c < cols; ++c)
    if (col_to_row[c] >= 0) row_to_col[col_to_row[c]] = c;
  return row_to_col;
}

std::vector<std::pair<int, int>> gated_assignment(const std::vector<double>& cost, int rows,
                                                  int cols, double gate) {
  // A pair outside the gate costs more than any set of pairs inside it can, so the
  // assignment first maximises the number of gated pairs, then minimises their cost.
  const int k = std::min(rows, cols);
  const double outside = gate * (k + 1) + 1.0;
  std::vector<double> c(cost.size());
  for (size_t i = 0; i < cost.size(); ++i) c[i] = cost[i] < gate ? cost[i] : outside;
  const std::vector<int> row_to_col = min_cost_assignment(c, rows, cols);
  std::vector<std::pair<int, int>> pairs;
  for (int r = 0; r < rows; ++r)
    if (row_to_col[r] >= 0 && cost[r * cols + row_to_col[r]] < gate)
      pairs.emplace_back(r, row_to_col[r]);
  return pairs;
}

}  // namespace csrd
