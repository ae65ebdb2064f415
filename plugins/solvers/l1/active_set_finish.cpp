#include "l1/active_set_finish.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <glpk.h>

namespace cohandle::solvers {
namespace {

// A working-set member: a row held at zero residual or a variable held at a bound.
struct Held {
  bool is_row = true;
  int index = 0;
  int side = 0;  // variables: -1 at lower, +1 at upper
};

// What the local LP found at a point.
struct LocalStep {
  bool certified = false;  // the point is optimal; `multipliers` prove it
  bool found = false;      // else: `direction` descends
  Eigen::VectorXd direction;
  L1Multipliers multipliers;
};

// Owns a GLPK problem object and keeps GLPK's terminal output off while it lives.
class GlpkLocal {
 public:
  GlpkLocal() : terminal_(glp_term_out(GLP_OFF)), lp_(glp_create_prob()) {}
  ~GlpkLocal() {
    glp_delete_prob(lp_);
    glp_term_out(terminal_);
  }
  GlpkLocal(const GlpkLocal&) = delete;
  GlpkLocal& operator=(const GlpkLocal&) = delete;
  glp_prob* get() const { return lp_; }

 private:
  int terminal_;
  glp_prob* lp_;
};

// The steepest descent at x of the piecewise-linear objective over the box |d|_inf <= 1 (d_j >= 0
// at a lower bound, <= 0 at an upper one):
//   minimise g.d + sum_{held rows} w_i |a_i.d|,
// the rows split as a_i.d = p_i - q_i, p, q >= 0. Its value is the directional derivative along
// the best d; 0 (to rounding) proves x optimal, and the LP's duals are then the multipliers: a
// held row's -pi_i lies in [-w_i, w_i] and a bound variable's -(reduced cost) has the sign of its
// bound. This is exact at degenerate vertices, where the least-squares multipliers of a dependent
// working set are only one choice among many.
LocalStep local_descent(const Eigen::MatrixXd& A, const Eigen::VectorXd& w, const Eigen::VectorXd& g,
                        const Eigen::VectorXd& r, const std::vector<char>& row_held, const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& lo, const Eigen::Ref<const Eigen::VectorXd>& hi) {
  const int n = static_cast<int>(A.cols()), m = static_cast<int>(A.rows());
  LocalStep step;
  GlpkLocal holder;
  glp_prob* lp = holder.get();
  glp_set_obj_dir(lp, GLP_MIN);
  std::vector<int> held;
  for (int i = 0; i < m; ++i) {
    if (row_held[static_cast<std::size_t>(i)]) held.push_back(i);
  }
  const int k = static_cast<int>(held.size());
  glp_add_cols(lp, n + 2 * k);
  for (int j = 0; j < n; ++j) {
    const bool at_lower = std::isfinite(lo[j]) && x[j] <= lo[j];
    const bool at_upper = std::isfinite(hi[j]) && x[j] >= hi[j];
    if (at_lower && at_upper) {
      glp_set_col_bnds(lp, j + 1, GLP_FX, 0.0, 0.0);
    } else {
      glp_set_col_bnds(lp, j + 1, GLP_DB, at_lower ? 0.0 : -1.0, at_upper ? 0.0 : 1.0);
    }
    glp_set_obj_coef(lp, j + 1, g[j]);
  }
  for (int h = 0; h < k; ++h) {
    for (int side = 0; side < 2; ++side) {
      glp_set_col_bnds(lp, n + 2 * h + side + 1, GLP_LO, 0.0, 0.0);
      glp_set_obj_coef(lp, n + 2 * h + side + 1, w[held[static_cast<std::size_t>(h)]]);
    }
  }
  if (k > 0) glp_add_rows(lp, k);
  std::vector<int> index;
  std::vector<double> value;
  for (int h = 0; h < k; ++h) {
    const int i = held[static_cast<std::size_t>(h)];
    index.assign(1, 0);
    value.assign(1, 0.0);
    for (int j = 0; j < n; ++j) {
      if (A(i, j) != 0.0) {
        index.push_back(j + 1);
        value.push_back(A(i, j));
      }
    }
    index.push_back(n + 2 * h + 1);
    value.push_back(-1.0);
    index.push_back(n + 2 * h + 2);
    value.push_back(1.0);
    glp_set_row_bnds(lp, h + 1, GLP_FX, 0.0, 0.0);
    glp_set_mat_row(lp, h + 1, static_cast<int>(index.size()) - 1, index.data(), value.data());
  }
  glp_smcp parameters;
  glp_init_smcp(&parameters);
  parameters.msg_lev = GLP_MSG_OFF;
  if (glp_simplex(lp, &parameters) != 0 || glp_get_status(lp) != GLP_OPT) return step;
  const double scale = std::max(g.cwiseAbs().sum(), w.maxCoeff());
  if (glp_get_obj_val(lp) >= -1e-12 * scale) {
    step.certified = true;
    step.multipliers.rows.assign(static_cast<std::size_t>(m), 0.0);
    step.multipliers.bounds.assign(static_cast<std::size_t>(n), 0.0);
    for (int i = 0; i < m; ++i) {
      if (!row_held[static_cast<std::size_t>(i)]) step.multipliers.rows[static_cast<std::size_t>(i)] = w[i] * (r[i] > 0 ? 1.0 : -1.0);
    }
    for (int h = 0; h < k; ++h) step.multipliers.rows[static_cast<std::size_t>(held[static_cast<std::size_t>(h)])] = -glp_get_row_dual(lp, h + 1);
    for (int j = 0; j < n; ++j) {
      const bool at_bound = (std::isfinite(lo[j]) && x[j] <= lo[j]) || (std::isfinite(hi[j]) && x[j] >= hi[j]);
      if (at_bound) step.multipliers.bounds[static_cast<std::size_t>(j)] = -glp_get_col_dual(lp, j + 1);
    }
    return step;
  }
  step.found = true;
  step.direction.resize(n);
  for (int j = 0; j < n; ++j) step.direction[j] = glp_get_col_prim(lp, j + 1);
  return step;
}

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
        // A variable whose bounds are equal holds with a multiplier of either sign.
        const double excess = e.is_row                      ? (std::abs(nu[h]) - w[e.index]) / w[e.index]
                              : lo[e.index] == hi[e.index] ? 0.0
                                                           : (e.side < 0 ? nu[h] : -nu[h]) / gnorm;
        if (excess > worst_excess) {
          worst_excess = excess;
          worst = h;
        }
      }
      if (worst < 0) {
        report.certified = true;
        report.multipliers.rows.assign(static_cast<std::size_t>(m), 0.0);
        report.multipliers.bounds.assign(static_cast<std::size_t>(n), 0.0);
        for (int i = 0; i < m; ++i) {
          if (!row_held[static_cast<std::size_t>(i)]) report.multipliers.rows[static_cast<std::size_t>(i)] = w[i] * (r[i] > 0 ? 1.0 : -1.0);
        }
        for (int h = 0; h < k; ++h) {
          const Held& e = held[static_cast<std::size_t>(h)];
          (e.is_row ? report.multipliers.rows : report.multipliers.bounds)[static_cast<std::size_t>(e.index)] = nu[h];
        }
        break;
      }
      // d keeps the other members and moves the released one by `sigma`.
      Eigen::VectorXd target = Eigen::VectorXd::Zero(k);
      const Held& e = held[static_cast<std::size_t>(worst)];
      target[worst] = e.is_row ? (nu[worst] > 0 ? 1.0 : -1.0) : -static_cast<double>(e.side);
      Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(C);
      d = cod.solve(target);
      if ((C * d - target).norm() <= 1e-8 * (1.0 + d.norm())) {
        if (e.is_row) row_held[static_cast<std::size_t>(e.index)] = 0;
        released = worst;
      } else {
        // A degenerate vertex: the working set is dependent, so no member can be released alone
        // and the least-squares multipliers are one choice among many. Ask the local LP.
        released = -2;
      }
    }

    if (released >= -1) {
      // Held variables stay exactly on their bound (d is zero there up to rounding).
      for (int h = 0; h < k; ++h) {
        const Held& e = held[static_cast<std::size_t>(h)];
        if (!e.is_row && h != released) d[e.index] = 0.0;
      }
    }
    auto slope_along = [&](const Eigen::VectorXd& direction) {
      const Eigen::VectorXd a_d = A * direction;
      double s = g.dot(direction);
      for (int i = 0; i < m; ++i) {
        if (std::abs(r[i]) <= residual_tolerance(i)) s += w[i] * std::abs(a_d[i]);  // held rows leaving zero
      }
      return s;
    };
    if (released == -2 || !(slope_along(d) < -1e-14 * gnorm * d.norm())) {
      // The local LP: the steepest descent over the box |d| <= 1 with every zero row's kink and
      // every bound; its value 0 certifies the point, its duals being the multipliers.
      const LocalStep local = local_descent(A, w, g, r, row_held, X, lo, hi);
      if (local.certified) {
        report.certified = true;
        report.multipliers = local.multipliers;
        break;
      }
      if (!local.found) break;
      d = local.direction;
      ++report.local_lps;
    }

    // Exact line search along x + alpha d.
    const Eigen::VectorXd ad = A * d;
    double slope = slope_along(d);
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
