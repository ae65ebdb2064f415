#pragma once
// Internal to plugins/solvers: one L1 block solved by NLopt's SLSQP (sequential quadratic
// programming, Kraft 1988) on the smooth slack form of the L1 objective:
//
//   minimise_{x, t}  sum_i w_i t_i   subject to  t_i >= a_i.x - b_i,  t_i >= -(a_i.x - b_i),
//                                                lower <= x <= upper,  t >= 0.
#include <string>
#include <vector>

#include "l1/l1_problem.h"

namespace cohandle::solvers {

struct SlsqpOptions {
  double tolerance = 1e-12;   ///< NLopt ftol_rel: stop when an iteration changes the objective by less (relative); > 0
  double x_tolerance = 1e-12; ///< NLopt xtol_rel on (x, t); > 0
  int max_iterations = 2000;  ///< NLopt maxeval (SLSQP evaluates objective and constraints once per call); >= 1

  /// False, naming the option, its value and its bound in `why`, when an option is out of range.
  bool is_valid(std::string* why) const;
};

/// Runs SLSQP on `block` from `x` (the block's start) and leaves its answer in `x`. The report's
/// iterations are NLopt's evaluation count; the status is Converged for NLopt's success codes,
/// MaxIterations when maxeval was reached, Failed (with NLopt's reason) otherwise.
BlockReport solve_block_slsqp(const L1Block& block, std::vector<double>& x, const SlsqpOptions& options);

}  // namespace cohandle::solvers
