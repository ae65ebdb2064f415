#include "cohandle/learn/cluster_metrics.h"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>

namespace cohandle {

std::vector<int> max_weight_assignment(const std::vector<std::vector<double>>& weight) {
  const std::size_t rows = weight.size();
  const std::size_t cols = rows == 0 ? 0 : weight[0].size();
  const std::size_t n = std::max(rows, cols);
  if (n == 0) return {};
  double top = 0;
  for (const auto& row : weight) {
    for (double w : row) top = std::max(top, w);
  }
  // Square cost matrix (maximise weight = minimise top - weight), padded with zero-weight cells.
  std::vector<std::vector<double>> cost(n + 1, std::vector<double>(n + 1, top));
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) cost[r + 1][c + 1] = top - weight[r][c];
  }
  // Shortest augmenting paths with potentials (1-based; column 0 is the virtual start).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<std::size_t> match(n + 1, 0), way(n + 1, 0);
  for (std::size_t r = 1; r <= n; ++r) {
    match[0] = r;
    std::size_t c0 = 0;
    std::vector<double> min_to(n + 1, inf);
    std::vector<bool> used(n + 1, false);
    do {
      used[c0] = true;
      std::size_t r0 = match[c0], c1 = 0;
      double delta = inf;
      for (std::size_t c = 1; c <= n; ++c) {
        if (used[c]) continue;
        double reduced = cost[r0][c] - u[r0] - v[c];
        if (reduced < min_to[c]) {
          min_to[c] = reduced;
          way[c] = c0;
        }
        if (min_to[c] < delta) {
          delta = min_to[c];
          c1 = c;
        }
      }
      for (std::size_t c = 0; c <= n; ++c) {
        if (used[c]) {
          u[match[c]] += delta;
          v[c] -= delta;
        } else {
          min_to[c] -= delta;
        }
      }
      c0 = c1;
    } while (match[c0] != 0);
    do {
      std::size_t c1 = way[c0];
      match[c0] = match[c1];
      c0 = c1;
    } while (c0 != 0);
  }
  std::vector<int> result(rows, -1);
  for (std::size_t c = 1; c <= n; ++c) {
    if (match[c] >= 1 && match[c] <= rows && c <= cols) result[match[c] - 1] = static_cast<int>(c - 1);
  }
  return result;
}

namespace {

// Dense ids 0..k-1 in order of first appearance.
std::vector<int> compact(const std::vector<int>& ids, int* count) {
  std::map<int, int> index;
  std::vector<int> out(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] < 0) throw std::invalid_argument("cluster ids must be non-negative");
    out[i] = index.emplace(ids[i], static_cast<int>(index.size())).first->second;
  }
  *count = static_cast<int>(index.size());
  return out;
}

std::vector<std::vector<double>> contingency(const std::vector<int>& a, int na, const std::vector<int>& b, int nb) {
  std::vector<std::vector<double>> table(static_cast<std::size_t>(na), std::vector<double>(static_cast<std::size_t>(nb), 0.0));
  for (std::size_t i = 0; i < a.size(); ++i) table[static_cast<std::size_t>(a[i])][static_cast<std::size_t>(b[i])] += 1;
  return table;
}

double pairs(double n) { return n * (n - 1) / 2; }

}  // namespace

double clustering_accuracy(const std::vector<int>& predicted, const std::vector<int>& truth) {
  if (predicted.size() != truth.size()) throw std::invalid_argument("predicted and truth differ in length");
  if (predicted.empty()) return 1.0;
  int np = 0, nt = 0;
  std::vector<int> p = compact(predicted, &np), t = compact(truth, &nt);
  auto table = contingency(p, np, t, nt);
  std::vector<int> assignment = max_weight_assignment(table);
  double matched = 0;
  for (std::size_t r = 0; r < assignment.size(); ++r) {
    if (assignment[r] >= 0) matched += table[r][static_cast<std::size_t>(assignment[r])];
  }
  return matched / static_cast<double>(predicted.size());
}

double adjusted_rand_index(const std::vector<int>& predicted, const std::vector<int>& truth) {
  if (predicted.size() != truth.size()) throw std::invalid_argument("predicted and truth differ in length");
  int np = 0, nt = 0;
  std::vector<int> p = compact(predicted, &np), t = compact(truth, &nt);
  auto table = contingency(p, np, t, nt);
  double index = 0, sum_rows = 0, sum_cols = 0;
  std::vector<double> col_totals(static_cast<std::size_t>(nt), 0.0);
  for (const auto& row : table) {
    double row_total = 0;
    for (std::size_t c = 0; c < row.size(); ++c) {
      index += pairs(row[c]);
      row_total += row[c];
      col_totals[c] += row[c];
    }
    sum_rows += pairs(row_total);
  }
  for (double c : col_totals) sum_cols += pairs(c);
  const double total = pairs(static_cast<double>(predicted.size()));
  if (total == 0) return 1.0;
  const double expected = sum_rows * sum_cols / total;
  const double maximum = (sum_rows + sum_cols) / 2;
  if (maximum == expected) return 1.0;  // both trivial partitions: nothing to compare
  return (index - expected) / (maximum - expected);
}

}  // namespace cohandle
