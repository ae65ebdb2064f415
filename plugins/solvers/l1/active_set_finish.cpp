#include "l1/active_set_finish.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace cohandle::solvers {
namespace {

// A working-set member: a row held at zero residual or a variable held at a bound.
struct Held {
  bool is_row = true;
  int index = 0;
  int side = 0;  // variables: -1 at lower, +1 at upper
};

}  // namespace

FinishReport finish_l1(const L1Block& block, std::vector<double>& x, int max_steps) {
  const int n = static_cast<int>(block.variables.size());
  const int m = static_cast<int>(block.rows.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, n);
  Eigen::VectorXd b(m), w(m), scale(m);
  for (int i = 0; i < m; ++i) {
    const L1Row& row = block.rows[static_cast<std::size_t>(i)];
    for (const auto& [v, c] : row.coefficients) A(i, v) += c;
    b[i] = row.target;
    w[i] = row.weight;
  }
  Eigen::Map<Eigen::VectorXd> X(x.data(), n);
  const Eigen::Map<const Eigen::VectorXd> lo(block.lower.data(), n), hi(block.upper.data(), n);

  FinishReport report;
  report.objective_before = block_objective(block, x);
  const double tol = 1e-11;
  int stalled = 0;
  auto residual_tolerance = [&](int i) { return tol * (1.0 + std::abs(b[i]) + (A.row(i).cwiseAbs() * X.cwiseAbs()).value()); };

  for (; report.steps < max_steps;) {
    // Variables within the tolerance of a bound are put on it (and held there).
    for (int j = 0; j < n; ++j) {
      if (std::isfinite(lo[j]) && X[j] - lo[j] <= tol * (1.0 + std::abs(lo[j]))) X[j] = lo[j];
      if (std::isfinite(hi[j]) && hi[j] - X[j] <= tol * (1.0 + std::abs(hi[j]))) X[j] = hi[j];
    }
    const Eigen::VectorXd r = A * X - b;
    std::vector<Held> held;
    std::vector<char> row_held(static_cast<std::size_t>(m), 0);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < m; ++i) {
      if (std::abs(r[i]) <= residual_tolerance(i)) {
        held.push_back({true, i, 0});
        row_held[static_cast<std::size_t>(i)] = 1;
      } else {
        g += w[i] * (r[i] > 0 ? 1.0 : -1.0) * A.row(i).transpose();
      }
    }
    for (int j = 0; j < n; ++j) {
      if (std::isfinite(lo[j]) && X[j] <= lo[j]) held.push_back({false, j, -1});
      else if (std::isfinite(hi[j]) && X[j] >= hi[j]) held.push_back({false, j, +1});
    }
    const int k = static_cast<int>(held.size());
    Eigen::MatrixXd C(k, n);
    for (int h = 0; h < k; ++h) {
      if (held[static_cast<std::size_t>(h)].is_row) {
        C.row(h) = A.row(held[static_cast<std::size_t>(h)].index);
      } else {
        C.row(h).setZero();
        C(h, held[static_cast<std::size_t>(h)].index) = 1.0;
      }
    }

    // Least-squares multipliers nu of g + C^T nu = 0; d = -(g + C^T nu) lies in null(C).
    Eigen::VectorXd nu = Eigen::VectorXd::Zero(k);
    Eigen::VectorXd d = -g;
    if (k > 0) {
      Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(C.transpose());
      nu = cod.solve(-g);
      d = -(g + C.transpose() * nu);
    }
    const double gnorm = std::max(g.norm(), w.maxCoeff());
    int released = -1;
    if (d.norm() <= 1e-10 * gnorm) {
      // No descent keeps the working set: check the multipliers, release the most violated.
      int worst = -1;
      double worst_excess = 1e-9;
      for (int h = 0; h < k; ++h) {
        const Held& e = held[static_cast<std::size_t>(h)];
        const double excess = e.is_row ? (std::abs(nu[h]) - w[e.index]) / w[e.index]
                                       : (e.side < 0 ? nu[h] : -nu[h]) / gnorm;
        if (excess > worst_excess) {
          worst_excess = excess;
          worst = h;
        }
      }
      if (worst < 0) {
        report.certified = true;
        break;
      }
      // d keeps the other members and moves the released one by `sigma`.
      Eigen::VectorXd target = Eigen::VectorXd::Zero(k);
      const Held& e = held[static_cast<std::size_t>(worst)];
      target[worst] = e.is_row ? (nu[worst] > 0 ? 1.0 : -1.0) : -static_cast<double>(e.side);
      Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(C);
      d = cod.solve(target);
      if (!((C * d - target).norm() <= 1e-8 * (1.0 + d.norm()))) break;  // dependent working set: stop
      if (e.is_row) row_held[static_cast<std::size_t>(e.index)] = 0;
      released = worst;
    }

    // Held variables stay exactly on their bound (d is zero there up to rounding).
    for (int h = 0; h < k; ++h) {
      const Held& e = held[static_cast<std::size_t>(h)];
      if (!e.is_row && h != released) d[e.index] = 0.0;
    }

    // Exact line search along x + alpha d.
    const Eigen::VectorXd ad = A * d;
    double slope = g.dot(d);
    for (int i = 0; i < m; ++i) {
      if (std::abs(r[i]) <= residual_tolerance(i)) slope += w[i] * std::abs(ad[i]);  // held rows leaving zero
    }
    if (!(slope < -1e-14 * gnorm * d.norm())) break;
    double alpha_max = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (d[j] > 0 && std::isfinite(hi[j])) alpha_max = std::min(alpha_max, (hi[j] - X[j]) / d[j]);
      if (d[j] < 0 && std::isfinite(lo[j])) alpha_max = std::min(alpha_max, (lo[j] - X[j]) / d[j]);
    }
    std::vector<std::pair<double, double>> breaks;  // (alpha, slope increase)
    for (int i = 0; i < m; ++i) {
      if (std::abs(r[i]) <= residual_tolerance(i) || ad[i] == 0.0) continue;
      const double alpha = -r[i] / ad[i];
      if (alpha > 0) breaks.emplace_back(alpha, 2.0 * w[i] * std::abs(ad[i]));
    }
    std::sort(breaks.begin(), breaks.end());
    double alpha = alpha_max;
    for (const auto& [at, increase] : breaks) {
      if (at >= alpha_max) break;
      slope += increase;
      if (slope >= 0) {
        alpha = at;
        break;
      }
    }
    if (!std::isfinite(alpha)) break;  // cannot happen for a bounded-below objective; stay safe
    const std::vector<double> previous = x;
    const double previous_objective = block_objective(block, x);
    X += alpha * d;
    for (int j = 0; j < n; ++j) X[j] = std::min(std::max(X[j], lo[j]), hi[j]);
    ++report.steps;
    const double objective = block_objective(block, x);
    if (!(objective <= previous_objective)) {
      x = previous;
      break;
    }
    // Degenerate vertices can make steps of length zero; give up after a run of them rather than
    // cycle until max_steps.
    stalled = objective < previous_objective * (1.0 - 1e-15) ? 0 : stalled + 1;
    if (stalled > 50) break;
  }
  report.objective_after = block_objective(block, x);
  return report;
}

}  // namespace cohandle::solvers
