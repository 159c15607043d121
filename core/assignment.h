// Minimum-cost bipartite assignment (Hungarian / Kuhn-Munkres with potentials, O(n^2 m)).
#pragma once

#include <utility>
#include <vector>

namespace csrd {

// cost is row-major rows x cols (rectangular allowed). Returns, for each row, its
// column or -1; min(rows, cols) rows are assigned and the total cost is minimal.
std::vector<int> min_cost_assignment(const std::vector<double>& cost, int rows, int cols);

// Pairs (row, col) with cost < gate: as many pairs as possible, and among those the
// least total cost (the usual tracking-metric convention).
std::vector<std::pair<int, int>> gated_assignment(const std::vector<double>& cost, int rows,
                                                  int cols, double gate);

}  // namespace csrd
