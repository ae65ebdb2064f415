#pragma once
// Internal to plugins/solvers: one L1 block solved with Ceres by smoothing and continuation.
//
// Every row becomes a residual r_i = a_i.x - b_i with the loss
//   rho_i(s) = 2 w_i (sqrt(eps_i^2 + s) - eps_i),   s = r_i^2,   eps_i = smoothing * sigma_i,
// so that Ceres' cost 1/2 sum rho_i = sum w_i (sqrt(eps_i^2 + r_i^2) - eps_i) is a smooth,
// convex function within w_i eps_i of w_i |r_i|. The problem is solved for a decreasing sequence
// of smoothings (each stage starting from the previous answer), which drives the point to the L1
// optimum; the exact vertex is then found by polish_l1 in the common driver.
#include <string>
#include <vector>

#include "l1/l1_problem.h"

namespace cohandle::solvers {

struct SmoothedL1Options {
  double smoothing_initial = 1e-1;  ///< eps_i / sigma_i of the first stage; > 0
  double smoothing_final = 1e-9;    ///< eps_i / sigma_i of the last stage; > 0, <= smoothing_initial
  double smoothing_factor = 0.1;    ///< each stage multiplies the smoothing by this; in (0, 1)
  double tolerance = 1e-12;         ///< Ceres function, gradient and parameter tolerance of each stage; > 0
  int max_iterations = 1000;        ///< Ceres iterations summed over all stages; >= 1

  /// False, naming the option, its value and its bound in `why`, when an option is out of range.
  bool is_valid(std::string* why) const;
};

/// Runs the continuation on `block` from `x` and leaves its answer in `x`. The report's iterations
/// are Ceres' steps summed over the stages; the status is MaxIterations when the iteration budget
/// ran out, Failed when Ceres reported a failure, Converged otherwise.
BlockReport solve_block_smoothed_ceres(const L1Block& block, std::vector<double>& x, const SmoothedL1Options& options);

}  // namespace cohandle::solvers
