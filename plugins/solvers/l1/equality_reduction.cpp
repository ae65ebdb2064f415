#include "l1/equality_reduction.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace cohandle::solvers {
namespace {

using Index = std::size_t;
Index at(int i) { return static_cast<Index>(i); }

int find_root(std::vector<int>& parent, int i) {
  while (parent[at(i)] != i) {
    parent[at(i)] = parent[at(parent[at(i)])];
    i = parent[at(i)];
  }
  return i;
}

// A row rewritten over the groups: sum_k coefficient_k y_{root_k} + constant (ascending roots).
struct MappedRow {
  std::vector<std::pair<int, double>> coefficients;
  double constant = 0.0;
};

MappedRow map_row(const L1Row& row, const EqualityReduction& r) {
  MappedRow out;
  out.constant = -row.target;
  double magnitude = 0.0;
  for (const auto& [v, c] : row.coefficients) {
    out.constant += c * r.offset[at(v)];
    if (r.root[at(v)] < 0) continue;
    const double k = c * r.scale[at(v)];
    magnitude += std::abs(k);
    const int root = r.root[at(v)];
    auto it = std::find_if(out.coefficients.begin(), out.coefficients.end(),
                           [root](const std::pair<int, double>& e) { return e.first == root; });
    if (it == out.coefficients.end()) {
      out.coefficients.emplace_back(r.root[at(v)], k);
    } else {
      it->second += k;
    }
  }
  // Coefficients that cancel (a cycle of substitutions) to rounding are zero.
  out.coefficients.erase(std::remove_if(out.coefficients.begin(), out.coefficients.end(),
                                        [&](const std::pair<int, double>& e) { return std::abs(e.second) <= 1e-13 * magnitude; }),
                         out.coefficients.end());
  std::sort(out.coefficients.begin(), out.coefficients.end());
  return out;
}

}  // namespace

EqualityReduction reduce_equalities(const L1Block& block, double hard_weight) {
  const int n = static_cast<int>(block.variables.size());
  const int m = static_cast<int>(block.rows.size());
  EqualityReduction r;
  r.root.resize(at(n));
  std::iota(r.root.begin(), r.root.end(), 0);
  r.scale.assign(at(n), 1.0);
  r.offset.assign(at(n), 0.0);
  r.substituted.assign(at(m), 0);
  r.lower_source.assign(at(n), -1);
  r.upper_source.assign(at(n), -1);
  std::vector<double> lower = block.lower, upper = block.upper;  // per root, in y
  std::vector<std::vector<int>> members(at(n));
  for (int v = 0; v < n; ++v) {
    members[at(v)] = {v};
    if (std::isfinite(lower[at(v)])) r.lower_source[at(v)] = v;
    if (std::isfinite(upper[at(v)])) r.upper_source[at(v)] = v;
  }

  std::vector<int> candidates;
  for (int i = 0; i < m; ++i) {
    const L1Row& row = block.rows[at(i)];
    if (row.weight >= hard_weight && row.coefficients.size() <= 2) candidates.push_back(i);
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](int a, int b) { return block.rows[at(a)].weight > block.rows[at(b)].weight; });

  for (int i : candidates) {
    const L1Row& original = block.rows[at(i)];
    if (original.coefficients.size() == 2 && r.root[at(original.coefficients[0].first)] >= 0 &&
        r.root[at(original.coefficients[0].first)] == r.root[at(original.coefficients[1].first)]) {
      continue;  // both variables in one group already: a cycle of identities, the row stays
    }
    const MappedRow row = map_row(original, r);
    if (row.coefficients.size() == 1) {
      // One group left: the row determines it, when the value lies within the group's bounds.
      const int p = row.coefficients[0].first;
      const double y = -row.constant / row.coefficients[0].second;
      const double slack = 1e-12 * (1.0 + std::abs(y));
      if (!std::isfinite(y) || y < lower[at(p)] - slack || y > upper[at(p)] + slack) continue;
      const double value = std::min(std::max(y, lower[at(p)]), upper[at(p)]);
      for (int v : members[at(p)]) {
        r.offset[at(v)] += r.scale[at(v)] * value;
        r.scale[at(v)] = 0.0;
        r.root[at(v)] = -1;
      }
      members[at(p)].clear();
    } else if (row.coefficients.size() == 2) {
      // Two groups: the one with the larger coefficient is expressed through the other,
      // y_q = gamma y_p + delta, when their bounds intersect.
      auto [p, alpha] = row.coefficients[0];
      auto [q, beta] = row.coefficients[1];
      if (std::abs(alpha) > std::abs(beta)) {
        std::swap(p, q);
        std::swap(alpha, beta);
      }
      const double gamma = -alpha / beta, delta = -row.constant / beta;
      // y_q in [lower_q, upper_q] as bounds on y_p.
      double from_q_lower = -HUGE_VAL, from_q_upper = HUGE_VAL;
      int source_lower = -1, source_upper = -1;
      if (gamma > 0) {
        from_q_lower = (lower[at(q)] - delta) / gamma;
        from_q_upper = (upper[at(q)] - delta) / gamma;
        source_lower = r.lower_source[at(q)];
        source_upper = r.upper_source[at(q)];
      } else {
        from_q_lower = (upper[at(q)] - delta) / gamma;
        from_q_upper = (lower[at(q)] - delta) / gamma;
        source_lower = r.upper_source[at(q)];
        source_upper = r.lower_source[at(q)];
      }
      double new_lower = lower[at(p)], new_upper = upper[at(p)];
      int new_lower_source = r.lower_source[at(p)], new_upper_source = r.upper_source[at(p)];
      if (std::isfinite(from_q_lower) && from_q_lower > new_lower) {
        new_lower = from_q_lower;
        new_lower_source = source_lower;
      }
      if (std::isfinite(from_q_upper) && from_q_upper < new_upper) {
        new_upper = from_q_upper;
        new_upper_source = source_upper;
      }
      if (!(new_lower <= new_upper) || !std::isfinite(gamma) || !std::isfinite(delta)) continue;
      for (int v : members[at(q)]) {
        r.offset[at(v)] += r.scale[at(v)] * delta;
        r.scale[at(v)] *= gamma;
        r.root[at(v)] = p;
        members[at(p)].push_back(v);
      }
      members[at(q)].clear();
      lower[at(p)] = new_lower;
      upper[at(p)] = new_upper;
      r.lower_source[at(p)] = new_lower_source;
      r.upper_source[at(p)] = new_upper_source;
    } else {
      continue;  // no group left (both determined already) or more than two: the row stays
    }
    r.substituted[at(i)] = 1;
    ++r.substituted_rows;
  }

  // The remaining rows over the groups; groups coupled through them form the reduced blocks.
  r.start.assign(at(n), 0.0);
  for (int v = 0; v < n; ++v) {
    if (r.root[at(v)] == v) r.start[at(v)] = std::min(std::max(block.start[at(v)], lower[at(v)]), upper[at(v)]);
  }
  std::vector<MappedRow> mapped(at(m));
  std::vector<int> parent(at(n));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> used(at(n), 0);
  for (int i = 0; i < m; ++i) {
    if (r.substituted[at(i)]) continue;
    mapped[at(i)] = map_row(block.rows[at(i)], r);
    const auto& c = mapped[at(i)].coefficients;
    for (const auto& e : c) used[at(e.first)] = 1;
    for (std::size_t k = 1; k < c.size(); ++k) {
      const int a = find_root(parent, c[0].first), b = find_root(parent, c[k].first);
      if (a != b) parent[at(std::max(a, b))] = std::min(a, b);
    }
  }
  std::vector<int> block_of(at(n), -1), local(at(n), -1);
  for (int v = 0; v < n; ++v) {
    if (!used[at(v)]) continue;
    const int top = find_root(parent, v);
    if (block_of[at(top)] < 0) {
      block_of[at(top)] = static_cast<int>(r.blocks.size());
      r.blocks.emplace_back();
      r.roots.emplace_back();
    }
    const int k = block_of[at(top)];
    block_of[at(v)] = k;
    L1Block& b = r.blocks[at(k)];
    local[at(v)] = static_cast<int>(b.variables.size());
    b.variables.push_back(block.variables[at(v)]);
    b.lower.push_back(lower[at(v)]);
    b.upper.push_back(upper[at(v)]);
    b.start.push_back(r.start[at(v)]);
    r.roots[at(k)].push_back(v);
  }
  for (int i = 0; i < m; ++i) {
    if (r.substituted[at(i)] || mapped[at(i)].coefficients.empty()) continue;
    const MappedRow& mr = mapped[at(i)];
    L1Block& b = r.blocks[at(block_of[at(mr.coefficients[0].first)])];
    L1Row row;
    row.target = -mr.constant;
    row.weight = block.rows[at(i)].weight;
    row.sigma = block.rows[at(i)].sigma;
    row.term = i;
    for (const auto& [v, c] : mr.coefficients) row.coefficients.emplace_back(local[at(v)], c);
    b.rows.push_back(std::move(row));
  }
  return r;
}

std::vector<double> expand_reduced(const EqualityReduction& reduction, const std::vector<std::vector<double>>& y) {
  std::vector<double> root_value = reduction.start;
  for (std::size_t k = 0; k < reduction.blocks.size(); ++k) {
    for (std::size_t j = 0; j < reduction.roots[k].size(); ++j) root_value[at(reduction.roots[k][j])] = y[k][j];
  }
  std::vector<double> x(reduction.root.size());
  for (std::size_t v = 0; v < x.size(); ++v) {
    const int root = reduction.root[v];
    x[v] = root < 0 ? reduction.offset[v] : reduction.scale[v] * root_value[at(root)] + reduction.offset[v];
  }
  return x;
}

L1Multipliers expand_multipliers(const L1Block& block, const EqualityReduction& reduction, const std::vector<double>& x,
                                 const std::vector<L1Multipliers>& reduced) {
  const std::size_t n = block.variables.size(), m = block.rows.size();
  L1Multipliers out;
  out.rows.assign(m, 0.0);
  out.bounds.assign(n, 0.0);
  std::vector<char> assigned(m, 0);
  for (std::size_t k = 0; k < reduction.blocks.size(); ++k) {
    const L1Block& b = reduction.blocks[k];
    for (std::size_t i = 0; i < b.rows.size(); ++i) {
      out.rows[at(b.rows[i].term)] = reduced[k].rows[i];
      assigned[at(b.rows[i].term)] = 1;
    }
    // A group's bound is one member's bound: x_v = scale y + offset, so its multiplier is the
    // group's divided by the scale (the sign follows the side the member is at).
    for (std::size_t j = 0; j < b.variables.size(); ++j) {
      const double nu = reduced[k].bounds[j];
      if (nu == 0.0) continue;
      const int root = reduction.roots[k][j];
      const int source = nu < 0 ? reduction.lower_source[at(root)] : reduction.upper_source[at(root)];
      if (source >= 0 && reduction.scale[at(source)] != 0.0) out.bounds[at(source)] += nu / reduction.scale[at(source)];
    }
  }
  // Rows left with no group (over determined variables only) are constants of the reduced problem.
  for (std::size_t i = 0; i < m; ++i) {
    if (assigned[i] || reduction.substituted[i]) continue;
    const L1Row& row = block.rows[i];
    if (!row_at_zero(row, x)) out.rows[i] = row.weight * (row_residual(row, x) > 0 ? 1.0 : -1.0);
  }
  // What the substituted rows must balance: q = sum over the other rows of mult a + bounds.
  std::vector<double> q = out.bounds;
  std::vector<std::vector<int>> substituted_rows_of(n);
  std::vector<int> degree(n, 0);
  for (std::size_t i = 0; i < m; ++i) {
    const L1Row& row = block.rows[i];
    for (const auto& [v, c] : row.coefficients) {
      if (reduction.substituted[i]) {
        substituted_rows_of[at(v)].push_back(static_cast<int>(i));
        ++degree[at(v)];
      } else {
        q[at(v)] += out.rows[i] * c;
      }
    }
  }
  // The substituted rows form a forest over the variables (each joined two groups or determined
  // one): peel it from the leaves, each leaf's row taking what its variable needs.
  std::vector<char> done(m, 0);
  std::vector<int> queue;
  for (std::size_t v = 0; v < n; ++v) {
    if (degree[v] == 1) queue.push_back(static_cast<int>(v));
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int v = queue[head];
    if (degree[at(v)] != 1) continue;
    int e = -1;
    for (int i : substituted_rows_of[at(v)]) {
      if (!done[at(i)]) e = i;
    }
    if (e < 0) continue;
    const L1Row& row = block.rows[at(e)];
    double c_v = 0.0;
    for (const auto& [u, c] : row.coefficients) {
      if (u == v) c_v = c;
    }
    const double lambda = -q[at(v)] / c_v;
    out.rows[at(e)] = lambda;
    done[at(e)] = 1;
    for (const auto& [u, c] : row.coefficients) {
      q[at(u)] += lambda * c;
      --degree[at(u)];
      if (u != v && degree[at(u)] == 1) queue.push_back(u);
    }
  }
  return out;
}

}  // namespace cohandle::solvers
