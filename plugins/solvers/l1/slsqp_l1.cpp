#include "l1/slsqp_l1.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlopt.h>

#include "cohandle/core/format_number.h"

namespace cohandle::solvers {
namespace {

// Variables z = (x_0..x_{n-1}, t_0..t_{m-1}).
struct SlackForm {
  const L1Block* block = nullptr;
  std::size_t n = 0, m = 0;
};

double objective(unsigned dim, const double* z, double* grad, void* data) {
  const SlackForm& f = *static_cast<const SlackForm*>(data);
  double total = 0.0;
  for (std::size_t i = 0; i < f.m; ++i) total += f.block->rows[i].weight * z[f.n + i];
  if (grad) {
    std::fill(grad, grad + dim, 0.0);
    for (std::size_t i = 0; i < f.m; ++i) grad[f.n + i] = f.block->rows[i].weight;
  }
  return total;
}

// Rows 2i and 2i+1: (a_i.x - b_i) - t_i <= 0 and -(a_i.x - b_i) - t_i <= 0; NLopt's Jacobian is
// row-major, grad[c * dim + j] = d constraint_c / d z_j.
void constraints(unsigned m2, double* result, unsigned dim, const double* z, double* grad, void* data) {
  const SlackForm& f = *static_cast<const SlackForm*>(data);
  if (grad) std::fill(grad, grad + static_cast<std::size_t>(m2) * dim, 0.0);
  for (std::size_t i = 0; i < f.m; ++i) {
    const L1Row& row = f.block->rows[i];
    double r = -row.target;
    for (const auto& [v, c] : row.coefficients) r += c * z[v];
    const double t = z[f.n + i];
    result[2 * i] = r - t;
    result[2 * i + 1] = -r - t;
    if (grad) {
      double* g0 = grad + (2 * i) * dim;
      double* g1 = grad + (2 * i + 1) * dim;
      for (const auto& [v, c] : row.coefficients) {
        g0[v] += c;
        g1[v] -= c;
      }
      g0[f.n + i] = -1.0;
      g1[f.n + i] = -1.0;
    }
  }
}

}  // namespace

bool SlsqpOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) return fail("tolerance = " + format_number(tolerance) + " must be > 0");
  if (!(x_tolerance > 0.0) || !std::isfinite(x_tolerance)) {
    return fail("x_tolerance = " + format_number(x_tolerance) + " must be > 0");
  }
  if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + " must be >= 1");
  return true;
}

BlockReport solve_block_slsqp(const L1Block& block, std::vector<double>& x, const SlsqpOptions& options) {
  SlackForm form;
  form.block = &block;
  form.n = block.variables.size();
  form.m = block.rows.size();

  const std::size_t dim = form.n + form.m;
  std::vector<double> z(dim), lower(dim), upper(dim);
  for (std::size_t j = 0; j < form.n; ++j) {
    z[j] = x[j];
    lower[j] = std::isfinite(block.lower[j]) ? block.lower[j] : -HUGE_VAL;
    upper[j] = std::isfinite(block.upper[j]) ? block.upper[j] : HUGE_VAL;
  }
  for (std::size_t i = 0; i < form.m; ++i) {
    z[form.n + i] = std::abs(row_residual(block.rows[i], x));  // the tightest feasible slack
    lower[form.n + i] = 0.0;
    upper[form.n + i] = HUGE_VAL;
  }

  BlockReport report;
  nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(dim));
  if (opt == nullptr) {
    report.status = BlockReport::Status::Failed;
    report.message = "NLopt could not create an SLSQP optimiser";
    return report;
  }
  const std::vector<double> constraint_tolerance(2 * form.m, 0.0);
  nlopt_result result = NLOPT_SUCCESS;
  auto setup = [&](nlopt_result r) {
    if (r < 0 && result >= 0) result = r;
  };
  setup(nlopt_set_lower_bounds(opt, lower.data()));
  setup(nlopt_set_upper_bounds(opt, upper.data()));
  setup(nlopt_set_min_objective(opt, objective, &form));
  setup(nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(2 * form.m), constraints, &form,
                                         constraint_tolerance.data()));
  setup(nlopt_set_ftol_rel(opt, options.tolerance));
  setup(nlopt_set_xtol_rel(opt, options.x_tolerance));
  setup(nlopt_set_maxeval(opt, options.max_iterations));
  double minimum = 0.0;
  if (result >= 0) result = nlopt_optimize(opt, z.data(), &minimum);
  report.iterations = nlopt_get_numevals(opt);
  const char* reason = nlopt_get_errmsg(opt);
  switch (result) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      report.status = BlockReport::Status::Converged;
      break;
    case NLOPT_MAXEVAL_REACHED:
    case NLOPT_MAXTIME_REACHED:
      report.status = BlockReport::Status::MaxIterations;
      report.message = "SLSQP reached max_iterations = " + std::to_string(options.max_iterations);
      break;
    default:
      report.status = BlockReport::Status::Failed;
      report.message = std::string("SLSQP stopped: ") + nlopt_result_to_string(result) +
                       (reason ? std::string(" (") + reason + ")" : std::string());
      break;
  }
  nlopt_destroy(opt);
  for (std::size_t j = 0; j < form.n; ++j) x[j] = z[j];
  return report;
}

}  // namespace cohandle::solvers
