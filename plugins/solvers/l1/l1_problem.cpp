#include "l1/l1_problem.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <map>
#include <numeric>

#include <Eigen/SparseCore>
#include <Eigen/SparseQR>

#include "cohandle/error.h"
#include "l1/active_set_finish.h"
#include "l1/equality_reduction.h"

namespace cohandle::solvers {
namespace {

int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

double clamp_to(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

}  // namespace

std::string to_string(BlockReport::Status status) {
  switch (status) {
    case BlockReport::Status::Converged: return "converged";
    case BlockReport::Status::MaxIterations: return "max-iterations";
    case BlockReport::Status::Failed: return "failed";
  }
  return "failed";
}

double row_residual(const L1Row& row, const std::vector<double>& x) {
  double r = -row.target;
  for (const auto& [v, c] : row.coefficients) r += c * x[static_cast<std::size_t>(v)];
  return r;
}

double block_objective(const L1Block& block, const std::vector<double>& x) {
  double total = 0.0;
  for (const L1Row& row : block.rows) total += row.weight * std::abs(row_residual(row, x));
  return total;
}

L1Problem make_l1_problem(const PropagationProblem& problem, const std::vector<double>& weights) {
  const int n = static_cast<int>(problem.variables.size());
  if (weights.size() != problem.terms.size()) {
    throw InputError("propagation solver: " + std::to_string(weights.size()) + " weights for " +
                     std::to_string(problem.terms.size()) + " terms");
  }
  const std::vector<double> start = propagation_start(problem);

  // Each kept term over its free variables (merged, zero coefficients dropped), fixed ones folded
  // into the target.
  struct Pending {
    std::vector<std::pair<int, double>> coefficients;  // global free variable, coefficient
    double target = 0.0;
    std::size_t term = 0;
  };
  std::vector<Pending> pending;
  L1Problem out;
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t t = 0; t < problem.terms.size(); ++t) {
    const PropagationTerm& term = problem.terms[t];
    if (!(weights[t] > 0.0)) continue;
    Pending p;
    p.term = t;
    p.target = term.target;
    std::map<int, double> merged;
    for (const auto& [v, c] : term.coefficients) {
      if (v < 0 || v >= n) {
        throw InputError("propagation term " + std::to_string(t) + " (" + term.label + ") names variable " +
                         std::to_string(v) + ", which does not exist");
      }
      const PropagationVariable& var = problem.variables[static_cast<std::size_t>(v)];
      if (var.fixed) {
        p.target -= c * var.fixed_value;
      } else {
        merged[v] += c;
      }
    }
    for (const auto& [v, c] : merged) {
      if (c != 0.0) p.coefficients.emplace_back(v, c);
    }
    if (p.coefficients.empty()) {
      out.constant += weights[t] * std::abs(p.target);
      continue;
    }
    for (std::size_t k = 1; k < p.coefficients.size(); ++k) {
      const int a = find_root(parent, p.coefficients[0].first);
      const int b = find_root(parent, p.coefficients[k].first);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
    pending.push_back(std::move(p));
  }

  // Blocks in order of their smallest variable; the root of a set is its smallest member.
  std::vector<int> block_of(static_cast<std::size_t>(n), -1);
  std::vector<int> local(static_cast<std::size_t>(n), -1);
  std::vector<char> used(static_cast<std::size_t>(n), 0);
  for (const Pending& p : pending) {
    for (const auto& vc : p.coefficients) used[static_cast<std::size_t>(vc.first)] = 1;
  }
  for (int v = 0; v < n; ++v) {
    if (!used[static_cast<std::size_t>(v)]) continue;
    const int root = find_root(parent, v);
    if (block_of[static_cast<std::size_t>(root)] < 0) {
      block_of[static_cast<std::size_t>(root)] = static_cast<int>(out.blocks.size());
      out.blocks.emplace_back();
    }
    L1Block& block = out.blocks[static_cast<std::size_t>(block_of[static_cast<std::size_t>(root)])];
    block_of[static_cast<std::size_t>(v)] = block_of[static_cast<std::size_t>(root)];
    local[static_cast<std::size_t>(v)] = static_cast<int>(block.variables.size());
    const PropagationVariable& var = problem.variables[static_cast<std::size_t>(v)];
    block.variables.push_back(v);
    block.lower.push_back(var.lower);
    block.upper.push_back(var.upper);
    block.start.push_back(start[static_cast<std::size_t>(v)]);
  }
  for (const Pending& p : pending) {
    L1Block& block = out.blocks[static_cast<std::size_t>(block_of[static_cast<std::size_t>(p.coefficients[0].first)])];
    L1Row row;
    row.target = p.target;
    row.weight = weights[p.term];
    row.sigma = problem.terms[p.term].sigma;
    row.term = static_cast<int>(p.term);
    for (const auto& [v, c] : p.coefficients) row.coefficients.emplace_back(local[static_cast<std::size_t>(v)], c);
    block.rows.push_back(std::move(row));
  }
  return out;
}

int polish_l1(const L1Block& block, std::vector<double>& x) {
  const int n = static_cast<int>(block.variables.size());
  double best_objective = block_objective(block, x);
  std::vector<double> best = x;
  int accepted = 0;
  // From strict to loose: a loose threshold may take a row as active that is not, which the
  // objective comparison then rejects.
  for (double tau : {1e-10, 1e-8, 1e-6, 1e-4}) {
    std::vector<double> candidate = x;
    // Variables at a bound are snapped to it and held there.
    std::vector<int> column(static_cast<std::size_t>(n), -1);
    int columns = 0;
    for (int j = 0; j < n; ++j) {
      const std::size_t u = static_cast<std::size_t>(j);
      const double lo = block.lower[u], hi = block.upper[u];
      if (std::isfinite(lo) && x[u] - lo <= tau * (1.0 + std::abs(lo))) {
        candidate[u] = lo;
      } else if (std::isfinite(hi) && hi - x[u] <= tau * (1.0 + std::abs(hi))) {
        candidate[u] = hi;
      } else {
        column[u] = columns++;
      }
    }
    // Rows at (near) zero residual are the active equalities.
    std::vector<Eigen::Triplet<double>> triplets;
    std::vector<double> rhs;
    for (const L1Row& row : block.rows) {
      double scale = std::abs(row.target);
      for (const auto& [v, c] : row.coefficients) scale += std::abs(c * x[static_cast<std::size_t>(v)]);
      if (std::abs(row_residual(row, x)) > tau * (1.0 + scale)) continue;
      const int r = static_cast<int>(rhs.size());
      for (const auto& [v, c] : row.coefficients) {
        if (column[static_cast<std::size_t>(v)] >= 0) triplets.emplace_back(r, column[static_cast<std::size_t>(v)], c);
      }
      rhs.push_back(-row_residual(row, candidate));
    }
    if (!rhs.empty() && columns > 0) {
      // The smallest change that satisfies the active equalities: least squares on A delta = b
      // stacked over rho * I delta = 0. The tiny rho gives full column rank whatever the active
      // set (under- or overdetermined, dependent rows), keeps delta at zero along directions the
      // equalities do not determine, and moves the equalities' residual by O(rho^2) only.
      const int active = static_cast<int>(rhs.size());
      double largest = 0.0;
      for (const auto& e : triplets) largest = std::max(largest, std::abs(e.value()));
      const double rho = 1e-9 * (largest > 0.0 ? largest : 1.0);
      for (int j = 0; j < columns; ++j) triplets.emplace_back(active + j, j, rho);
      Eigen::SparseMatrix<double> A(active + columns, columns);
      A.setFromTriplets(triplets.begin(), triplets.end());
      A.makeCompressed();
      Eigen::SparseQR<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> qr;
      qr.compute(A);
      if (qr.info() != Eigen::Success) continue;
      Eigen::VectorXd b = Eigen::VectorXd::Zero(active + columns);
      for (int r = 0; r < active; ++r) b[r] = rhs[static_cast<std::size_t>(r)];
      const Eigen::VectorXd delta = qr.solve(b);
      if (qr.info() != Eigen::Success || !delta.allFinite()) continue;
      for (int j = 0; j < n; ++j) {
        const std::size_t u = static_cast<std::size_t>(j);
        if (column[u] >= 0) candidate[u] = clamp_to(x[u] + delta[column[u]], block.lower[u], block.upper[u]);
      }
    }
    const double objective = block_objective(block, candidate);
    if (std::isfinite(objective) && objective <= best_objective) {
      best_objective = objective;
      best = std::move(candidate);
      ++accepted;
    }
  }
  x = std::move(best);
  return accepted;
}

bool row_at_zero(const L1Row& row, const std::vector<double>& x) {
  double scale = 1.0 + std::abs(row.target);
  for (const auto& [v, c] : row.coefficients) scale += std::abs(c * x[static_cast<std::size_t>(v)]);
  return std::abs(row_residual(row, x)) <= 1e-11 * scale;
}

bool verify_l1_certificate(const L1Block& block, const std::vector<double>& x, const L1Multipliers& multipliers) {
  const std::size_t n = block.variables.size(), m = block.rows.size();
  if (multipliers.rows.size() != m || multipliers.bounds.size() != n) return false;
  std::vector<double> sum(n, 0.0), magnitude(n, 0.0);
  double largest_weight = 0.0;
  for (const L1Row& row : block.rows) largest_weight = std::max(largest_weight, row.weight);
  // The absolute part of the stationarity tolerance, as the finish's: 1e-10 of the largest weight.
  const double floor = 1e-10 * largest_weight;
  for (std::size_t i = 0; i < m; ++i) {
    const L1Row& row = block.rows[i];
    const double mu = multipliers.rows[i];
    if (!std::isfinite(mu)) return false;
    if (row_at_zero(row, x)) {
      if (std::abs(mu) > row.weight * (1.0 + 1e-9)) return false;
    } else if (std::abs(mu - row.weight * (row_residual(row, x) > 0 ? 1.0 : -1.0)) > 1e-9 * row.weight) {
      return false;
    }
    for (const auto& [v, c] : row.coefficients) {
      sum[static_cast<std::size_t>(v)] += mu * c;
      magnitude[static_cast<std::size_t>(v)] += std::abs(mu * c);
    }
  }
  for (std::size_t j = 0; j < n; ++j) {
    const double nu = multipliers.bounds[j];
    const double lo = block.lower[j], hi = block.upper[j];
    const bool at_lower = std::isfinite(lo) && x[j] - lo <= 1e-11 * (1.0 + std::abs(lo));
    const bool at_upper = std::isfinite(hi) && hi - x[j] <= 1e-11 * (1.0 + std::abs(hi));
    const double slack = 1e-9 * magnitude[j];
    if (!std::isfinite(nu)) return false;
    if (nu < -slack && !at_lower) return false;
    if (nu > slack && !at_upper) return false;
    if (std::abs(sum[j] + nu) > 1e-8 * (magnitude[j] + std::abs(nu)) + floor) return false;
  }
  return true;
}

namespace {

// What became of one block of the full problem.
struct BlockOutcome {
  BlockReport::Status status = BlockReport::Status::Converged;
  bool certified = false;
  int iterations = 0, finish_steps = 0;
  int substituted = 0;  // identities substituted as equalities
  int local_lps = 0;    // finish steps along a direction from the local LP (degenerate vertices)
  double method_objective = 0.0;  // the full block's objective at the method's own answer
};

void clamp_into(const L1Block& block, std::vector<double>& x, bool* finite) {
  for (std::size_t j = 0; j < x.size(); ++j) {
    if (!std::isfinite(x[j])) *finite = false;
    x[j] = clamp_to(x[j], block.lower[j], block.upper[j]);
  }
}

// Solves one block of the full problem: its identities substituted (reduce_equalities), each
// reduced block solved by the method, then certified — by the method's own multipliers when it
// has them, else after the vertex snap and the active-set finish of every reduced block — and,
// when the reduced certificate fails, by the finish on the full block.
BlockOutcome solve_block(const L1Block& block, double hard_weight, bool polish, const BlockSolver& solver,
                         std::vector<double>& x, std::string& messages) {
  BlockOutcome out;
  const EqualityReduction reduction = reduce_equalities(block, hard_weight);
  const std::size_t parts = reduction.blocks.size();
  out.substituted = reduction.substituted_rows;
  std::vector<std::vector<double>> y(parts);
  std::vector<L1Multipliers> method_multipliers(parts);
  bool finite = true, method_has_multipliers = true;
  for (std::size_t k = 0; k < parts; ++k) {
    const L1Block& part = reduction.blocks[k];
    y[k] = part.start;
    BlockReport report = solver(part, y[k]);
    out.iterations += report.iterations;
    if (!report.message.empty() && messages.find(report.message) == std::string::npos) {
      messages += (messages.empty() ? "" : "; ") + report.message;
    }
    if (static_cast<int>(report.status) > static_cast<int>(out.status)) out.status = report.status;
    clamp_into(part, y[k], &finite);
    method_has_multipliers = method_has_multipliers && !report.multipliers.rows.empty();
    method_multipliers[k] = std::move(report.multipliers);
  }
  x = expand_reduced(reduction, y);
  clamp_into(block, x, &finite);
  out.method_objective = block_objective(block, x);
  if (!finite || !polish) return out;

  // A certified point is snapped onto its active set once more where its zero rows' residuals
  // (rounding-sized after the method's vertex or the finish's steps, but magnified by weights of
  // 1e4..1e6) weigh more than 1e-12 of the objective; the snapped point is kept only when the same
  // multipliers still certify it.
  auto certify = [&](const std::vector<L1Multipliers>& multipliers) {
    x = expand_reduced(reduction, y);
    clamp_into(block, x, &finite);
    if (!verify_l1_certificate(block, x, expand_multipliers(block, reduction, x, multipliers))) return false;
    const std::vector<std::vector<double>> unsnapped = y;
    bool snapped = false;
    for (std::size_t k = 0; k < parts; ++k) {
      double at_zero = 0.0;
      for (const L1Row& row : reduction.blocks[k].rows) {
        if (row_at_zero(row, y[k])) at_zero += row.weight * std::abs(row_residual(row, y[k]));
      }
      if (at_zero > 1e-12 * (1.0 + block_objective(reduction.blocks[k], y[k]))) {
        polish_l1(reduction.blocks[k], y[k]);
        snapped = true;
      }
    }
    if (!snapped) return true;
    const std::vector<double> unsnapped_x = x;
    x = expand_reduced(reduction, y);
    clamp_into(block, x, &finite);
    if (!verify_l1_certificate(block, x, expand_multipliers(block, reduction, x, multipliers))) {
      y = unsnapped;
      x = unsnapped_x;
    }
    return true;
  };
  if (method_has_multipliers) out.certified = certify(method_multipliers);
  if (!out.certified) {
    std::vector<L1Multipliers> finish_multipliers(parts);
    bool all = true;
    for (std::size_t k = 0; k < parts; ++k) {
      const L1Block& part = reduction.blocks[k];
      polish_l1(part, y[k]);
      const FinishReport finish =
          finish_l1(part, y[k], 20 * static_cast<int>(part.variables.size() + part.rows.size()) + 100);
      out.finish_steps += finish.steps;
      out.local_lps += finish.local_lps;
      all = all && finish.certified;
      finish_multipliers[k] = finish.multipliers;
    }
    if (all) {
      out.certified = certify(finish_multipliers);
    } else {
      x = expand_reduced(reduction, y);
      clamp_into(block, x, &finite);
    }
  }
  if (!out.certified && reduction.substituted_rows > 0) {
    // A substituted row whose multiplier exceeds its weight is not zero at the optimum: finish
    // on the full block, from the reduced answer.
    polish_l1(block, x);
    const FinishReport finish =
        finish_l1(block, x, 20 * static_cast<int>(block.variables.size() + block.rows.size()) + 100);
    out.finish_steps += finish.steps;
    out.local_lps += finish.local_lps;
    if (finish.certified) {
      const std::vector<double> unsnapped = x;
      polish_l1(block, x);
      out.certified = verify_l1_certificate(block, x, finish.multipliers);
      if (!out.certified) {
        x = unsnapped;
        out.certified = verify_l1_certificate(block, x, finish.multipliers);
      }
    }
  }
  if (out.certified) {
    // The multipliers prove the point optimal, whatever the method reported on its way there.
    out.status = BlockReport::Status::Converged;
  } else if (out.status == BlockReport::Status::Converged) {
    // The method stopped, but its point (even polished) is not provably optimal: the best
    // feasible point found, not a converged one.
    out.status = BlockReport::Status::MaxIterations;
  }
  return out;
}

}  // namespace

PropagationSolution solve_l1(const PropagationProblem& problem, const std::vector<double>& weights, double hard_weight,
                             bool polish, const BlockSolver& solver, double* own_before, double* own_after) {
  const auto t0 = std::chrono::steady_clock::now();
  PropagationSolution solution;
  solution.values = propagation_start(problem);
  const L1Problem l1 = make_l1_problem(problem, weights);
  solution.objective_before = propagation_objective(problem, solution.values);

  double before = l1.constant, after = l1.constant, method_after = l1.constant;
  BlockReport::Status status = BlockReport::Status::Converged;
  std::string messages;
  int finish_steps = 0, certified = 0, substituted = 0, local_lps = 0;
  for (const L1Block& block : l1.blocks) {
    std::vector<double> x;
    const double start_objective = block_objective(block, block.start);
    before += start_objective;
    const BlockOutcome outcome = solve_block(block, hard_weight, polish, solver, x, messages);
    solution.iterations += outcome.iterations;
    finish_steps += outcome.finish_steps;
    substituted += outcome.substituted;
    local_lps += outcome.local_lps;
    certified += outcome.certified ? 1 : 0;
    method_after += outcome.method_objective;
    // The answer is never worse than where the block started (the start is feasible).
    bool finite = true;
    for (double v : x) finite = finite && std::isfinite(v);
    if (!finite || !(block_objective(block, x) <= start_objective)) x = block.start;
    if (static_cast<int>(outcome.status) > static_cast<int>(status)) status = outcome.status;
    after += block_objective(block, x);
    for (std::size_t j = 0; j < x.size(); ++j) solution.values[static_cast<std::size_t>(block.variables[j])] = x[j];
  }
  for (std::size_t i = 0; i < problem.variables.size(); ++i) {
    if (problem.variables[i].fixed) solution.values[i] = problem.variables[i].fixed_value;
  }
  solution.status = to_string(status);
  solution.objective_after = propagation_objective(problem, solution.values);
  solution.iterations += finish_steps;
  solution.message = std::to_string(l1.blocks.size()) + (l1.blocks.size() == 1 ? " block" : " blocks");
  if (polish) solution.message += ", " + std::to_string(certified) + " certified optimal";
  solution.message += ", " + std::to_string(substituted) + (substituted == 1 ? " identity" : " identities") +
                      " substituted as equalities";
  if (polish) {
    char work[200];
    std::snprintf(work, sizeof work,
                  "; the method alone reached %.10g (%.3g above the final %.10g), the finish took %d steps (%d from "
                  "its local LP)",
                  method_after, method_after - after, after, finish_steps, local_lps);
    solution.message += work;
  }
  if (!messages.empty()) solution.message += "; " + messages;
  if (own_before) *own_before = before;
  if (own_after) *own_after = after;
  solution.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return solution;
}

PropagationSolution solve_l1_yk14(const PropagationProblem& problem, bool polish, const BlockSolver& solver,
                                  const std::string& method) {
  std::vector<double> weights;
  weights.reserve(problem.terms.size());
  for (const PropagationTerm& term : problem.terms) weights.push_back(term.weight);  // YK14 Eq. 4: 1/sigma
  PropagationSolution s = solve_l1(problem, weights, 1.0 / kEqualitySigma, polish, solver);
  s.message = method + " (YK14 weights), " + s.message;
  return s;
}

}  // namespace cohandle::solvers
