// lp: YK14 Eq. 4 / Eq. 6 is a linear programme; this propagator solves it as one, exactly, with
// GLPK's simplex method. Per block of free variables: minimise sum_i w_i (p_i + n_i) subject to
// a_i.x - b_i = p_i - n_i, p_i, n_i >= 0, and the variables' bounds (the split form of |r|).
#include <cmath>
#include <string>

#include <glpk.h>

#include "cohandle/error.h"
#include "cohandle/plugin/manifest.h"
#include "l1/l1_problem.h"

namespace {

struct LpOptions {
  int max_iterations = 100000;  ///< simplex iterations per block
  bool dual = true;             ///< dual simplex (default) or the primal one
};

// GLPK keeps an environment per thread (its memory pool), made by the first call on that thread
// and kept until glp_free_env; a thread that solved with lp frees it when it ends, so that the
// editor's and the parallel loops' worker threads do not leak it.
struct GlpkThreadEnvironment {
  ~GlpkThreadEnvironment() { glp_free_env(); }
};

// GLPK holds its problem object for the duration of one block's solve, with its terminal output
// off (glp_scale_prob prints whatever msg_lev says).
class GlpkProblem {
 public:
  GlpkProblem() : terminal_(glp_term_out(GLP_OFF)), lp_(glp_create_prob()) {
    thread_local GlpkThreadEnvironment environment;  // constructed once per thread, after GLPK's
    (void)environment;
  }
  ~GlpkProblem() {
    glp_delete_prob(lp_);
    glp_term_out(terminal_);
  }
  GlpkProblem(const GlpkProblem&) = delete;
  GlpkProblem& operator=(const GlpkProblem&) = delete;
  glp_prob* get() const { return lp_; }

 private:
  int terminal_;
  glp_prob* lp_;
};

// GLPK's column bounds for a variable with the given (possibly infinite) bounds.
void set_column_bounds(glp_prob* lp, int column, double lower, double upper) {
  const bool has_lower = std::isfinite(lower), has_upper = std::isfinite(upper);
  if (has_lower && has_upper) {
    glp_set_col_bnds(lp, column, lower == upper ? GLP_FX : GLP_DB, lower, upper);
  } else if (has_lower) {
    glp_set_col_bnds(lp, column, GLP_LO, lower, 0.0);
  } else if (has_upper) {
    glp_set_col_bnds(lp, column, GLP_UP, 0.0, upper);
  } else {
    glp_set_col_bnds(lp, column, GLP_FR, 0.0, 0.0);
  }
}

cohandle::solvers::BlockReport solve_block_glpk(const cohandle::solvers::L1Block& block, std::vector<double>& x,
                                                const LpOptions& options) {
  using cohandle::solvers::BlockReport;
  const int n = static_cast<int>(block.variables.size());
  const int m = static_cast<int>(block.rows.size());
  BlockReport report;
  if (m == 0) return report;  // nothing pulls the variables: they stay at the start
  GlpkProblem holder;
  glp_prob* lp = holder.get();
  glp_set_obj_dir(lp, GLP_MIN);
  // Columns: x_0..x_{n-1}, then p_i, n_i per row. Rows: a_i.x - p_i + n_i = b_i.
  glp_add_cols(lp, n + 2 * m);
  for (int j = 0; j < n; ++j) set_column_bounds(lp, j + 1, block.lower[j], block.upper[j]);
  for (int i = 0; i < m; ++i) {
    for (int s = 0; s < 2; ++s) {
      const int column = n + 2 * i + s + 1;
      glp_set_col_bnds(lp, column, GLP_LO, 0.0, 0.0);
      glp_set_obj_coef(lp, column, block.rows[static_cast<std::size_t>(i)].weight);
    }
  }
  glp_add_rows(lp, m);
  std::vector<int> index(1);
  std::vector<double> value(1);
  for (int i = 0; i < m; ++i) {
    const cohandle::solvers::L1Row& row = block.rows[static_cast<std::size_t>(i)];
    glp_set_row_bnds(lp, i + 1, GLP_FX, row.target, row.target);
    index.assign(1, 0);
    value.assign(1, 0.0);
    for (const auto& [j, c] : row.coefficients) {
      index.push_back(j + 1);
      value.push_back(c);
    }
    index.push_back(n + 2 * i + 1);
    value.push_back(-1.0);
    index.push_back(n + 2 * i + 2);
    value.push_back(1.0);
    glp_set_mat_row(lp, i + 1, static_cast<int>(index.size()) - 1, index.data(), value.data());
  }
  glp_smcp parameters;
  glp_init_smcp(&parameters);
  parameters.msg_lev = GLP_MSG_OFF;
  parameters.meth = options.dual ? GLP_DUALP : GLP_PRIMAL;
  parameters.it_lim = options.max_iterations;
  parameters.presolve = GLP_OFF;  // keep the basis information for the status below
  // glp_scale_prob prints its scaling report whatever msg_lev says; a run's output is not the place.
  const int terminal = glp_term_out(GLP_OFF);
  glp_scale_prob(lp, GLP_SF_AUTO);
  glp_term_out(terminal);
  const int code = glp_simplex(lp, &parameters);
  report.iterations = glp_get_it_cnt(lp);
  const int status = glp_get_status(lp);
  if (code == GLP_EITLIM) {
    report.status = BlockReport::Status::MaxIterations;
    report.message = "GLPK reached max_iterations = " + std::to_string(options.max_iterations);
  } else if (code != 0 || (status != GLP_OPT && status != GLP_FEAS)) {
    report.status = BlockReport::Status::Failed;
    report.message = "GLPK simplex stopped with code " + std::to_string(code) + ", status " + std::to_string(status);
    return report;  // x stays at the start
  } else if (status != GLP_OPT) {
    report.status = BlockReport::Status::MaxIterations;
  }
  if (status == GLP_OPT || status == GLP_FEAS) {
    for (int j = 0; j < n; ++j) x[static_cast<std::size_t>(j)] = glp_get_col_prim(lp, j + 1);
  }
  if (status == GLP_OPT) {
    // GLPK's duals as the L1 multipliers (l1_problem.h): row i's dual pi_i has |pi_i| <= w_i (the
    // reduced costs w_i -+ pi_i of p_i, n_i are >= 0), s_i = -pi_i; a variable at a bound has
    // multiplier -(its reduced cost). The driver verifies them before it trusts them.
    report.multipliers.rows.resize(static_cast<std::size_t>(m));
    report.multipliers.bounds.assign(static_cast<std::size_t>(n), 0.0);
    for (int i = 0; i < m; ++i) report.multipliers.rows[static_cast<std::size_t>(i)] = -glp_get_row_dual(lp, i + 1);
    for (int j = 0; j < n; ++j) {
      if (glp_get_col_stat(lp, j + 1) != GLP_BS) report.multipliers.bounds[static_cast<std::size_t>(j)] = -glp_get_col_dual(lp, j + 1);
    }
  }
  return report;
}

class Lp : public cohandle::Propagator {
 public:
  explicit Lp(const nlohmann::json& params) {
    options_.max_iterations = params.value("max_iterations", options_.max_iterations);
    options_.dual = params.value("method", std::string("dual")) == "dual";
    polish_ = params.value("polish", polish_);
    if (options_.max_iterations < 1) {
      throw cohandle::InputError("lp: max_iterations = " + std::to_string(options_.max_iterations) + ", must be >= 1");
    }
  }

  cohandle::PropagationSolution solve(const cohandle::PropagationProblem& problem,
                                      const cohandle::StageContext&) override {
    return cohandle::solvers::solve_l1_yk14(
        problem, polish_,
        [this](const cohandle::solvers::L1Block& block, std::vector<double>& x) {
          return solve_block_glpk(block, x, options_);
        },
        "GLPK simplex");
  }

 private:
  LpOptions options_;
  bool polish_ = true;
};

}  // namespace

COHANDLE_PLUGIN("lp", "1.0.0", "YK14 constraint propagation as the linear programme it is (GLPK simplex)") {
  const LpOptions d;
  cohandle::ParamSchema schema;
  schema.add_int("max_iterations", d.max_iterations, "simplex iterations per independent block of variables", 1);
  schema.add_enum("method", "dual", {"dual", "primal"}, "GLPK's dual or primal simplex");
  schema.add_bool("polish", true, "snap onto the optimal vertex exactly and certify it with the shared active-set finish");
  registrar.add<Lp>("lp", "min sum w|a.x-b| (YK14 Eq. 4/6) as a linear programme, solved exactly by the simplex method",
                    schema);
}
