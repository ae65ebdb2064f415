#pragma once
// Internal to plugins/solvers: the exact finish of an L1 block from a feasible point.
//
// min sum_i w_i |a_i.x - b_i| subject to lower <= x <= upper is a linear programme; its optimum is
// certified by multipliers: with g = sum over rows with r_i != 0 of w_i sign(r_i) a_i, the point is
// optimal when g + sum_{r_i = 0} s_i a_i + n = 0 for some s_i in [-w_i, w_i] and n_j <= 0 (>= 0) for
// variables at their lower (upper) bound, n_j = 0 otherwise. The finish is a primal active-set
// descent on that condition, a simplex-type method on the L1 form:
//   1. the working set is the rows at zero residual and the variables at a bound;
//   2. the gradient g is projected onto the directions that keep the working set; if the
//      projection is non-zero it is a descent direction;
//   3. otherwise the least-squares multipliers are checked; all within their ranges certify
//      optimality; else the most violated one is released (the direction keeps the rest of the
//      working set and moves the released row or variable the way its multiplier asks);
//   4. at a degenerate vertex (a dependent working set: more zero rows and bounds than the
//      variables they determine, so that no member can be released alone and the least-squares
//      multipliers are only one choice among many), or when that direction does not descend, a
//      small LP over the working set (GLPK) gives the steepest descent over the box |d| <= 1, or,
//      when no direction descends, the multipliers that certify the point;
//   5. an exact line search along the piecewise-linear objective stops at the breakpoint (a row
//      crossing zero, a variable reaching a bound) where the slope turns non-negative.
// Every step lowers the objective. It is meant to start near the optimum (after sqp's SLSQP or
// ceres' continuation, and polish_l1), where it needs few steps.
#include <vector>

#include "l1/l1_problem.h"

namespace cohandle::solvers {

struct FinishReport {
  bool certified = false;  ///< the multipliers certify the returned point as optimal
  int steps = 0;           ///< line searches taken
  int local_lps = 0;       ///< of which along a direction from the local LP (degenerate vertices)
  double objective_before = 0.0, objective_after = 0.0;
  /// With a certificate: the multipliers it found (l1_problem.h, L1Multipliers), for
  /// verify_l1_certificate and for the driver to map back through a reduction; else empty.
  L1Multipliers multipliers;
};

/// Runs the active-set finish on `block` from the feasible point `x`, at most `max_steps` line
/// searches (and it stops without a certificate after 50 consecutive steps that do not lower the
/// objective, as degenerate vertices allow); `x` is replaced by a point whose objective is not
/// higher.
FinishReport finish_l1(const L1Block& block, std::vector<double>& x, int max_steps);

}  // namespace cohandle::solvers
