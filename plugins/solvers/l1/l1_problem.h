#pragma once
// Internal to plugins/solvers: a PropagationProblem in the form every solver plugin optimises.
//
// The fixed variables are folded into the targets, terms are given the solver's own weights
// (YK14: the term's weight; HS19: 1/sigma^2), and the free variables are split into independent
// blocks (connected through terms), which are solved one after the other: the optimum of the
// sum is the optimum of every block, and a block is much smaller than the whole problem.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "cohandle/stages/propagator.h"

namespace cohandle::solvers {

/// weight * |sum_k c_k x_k - target| over the free variables of one block (local indices).
struct L1Row {
  std::vector<std::pair<int, double>> coefficients;  ///< (local variable, coefficient), non-zero, one per variable
  double target = 0.0;
  double weight = 1.0;  ///< > 0
  double sigma = 1.0;   ///< the term's sigma: the natural scale of its residual
  int term = -1;        ///< index into PropagationProblem::terms
};

/// Free variables coupled through rows; local variable i is problem variable `variables[i]`.
struct L1Block {
  std::vector<int> variables;  ///< ascending problem variable indices
  std::vector<double> lower, upper, start;
  std::vector<L1Row> rows;
};

struct L1Problem {
  std::vector<L1Block> blocks;  ///< ordered by their first variable
  /// Objective (own weights) of the terms that have no free variable left; the same at every point.
  double constant = 0.0;
};

/// Splits `problem` into blocks. `weights` holds one weight per term: the term's weight in the
/// solver's objective, 0 to leave the term out. Throws InputError when a term names a missing
/// variable or the weights do not match the terms.
L1Problem make_l1_problem(const PropagationProblem& problem, const std::vector<double>& weights);

/// sum_rows weight |a.x - target| at the block-local point `x`.
double block_objective(const L1Block& block, const std::vector<double>& x);

/// The residual a.x - target of `row` at the block-local point `x`.
double row_residual(const L1Row& row, const std::vector<double>& x);

/// Active-set polishing of a near-optimal point of an L1 problem: the rows whose residual is
/// (relatively) below a threshold and the variables at (or within the threshold of) a bound are
/// taken as the active set of the LP optimum, and the point is moved onto it, exactly (the
/// active equalities solved by sparse QR). Several thresholds are tried; `x` is replaced by the
/// candidate with the lowest objective, and only when that is not above the objective at `x`.
/// Returns the number of thresholds whose candidate was accepted.
int polish_l1(const L1Block& block, std::vector<double>& x);

/// What a block solver reports.
struct BlockReport {
  enum class Status { Converged, MaxIterations, Failed } status = Status::Converged;
  int iterations = 0;
  std::string message;  ///< empty, or what went wrong
};

/// Solves one block in place: `x` arrives at the block's start point (feasible) and leaves at the
/// solver's answer.
using BlockSolver = std::function<BlockReport(const L1Block& block, std::vector<double>& x)>;

/// The common driver of the solver plugins: builds the L1 problem with `weights`, runs `solver`
/// on every block and, when `polish`, snaps the answer onto its active set (polish_l1) and runs the
/// active-set finish (finish_l1), whose certificate of optimality makes a block `converged`. It
/// keeps every variable within its bounds, never returns a block whose objective is above its
/// start, and fills in the solution: the YK14 objective before and after, the worst block status,
/// iterations (the method's plus the finish steps, summed over blocks), seconds, and a message
/// naming the blocks, how many were certified and what the method reported.
/// `own_before` / `own_after`, when non-null, receive the objective with `weights`.
PropagationSolution solve_l1(const PropagationProblem& problem, const std::vector<double>& weights, bool polish,
                             const BlockSolver& solver, double* own_before = nullptr, double* own_after = nullptr);

/// solve_l1 with YK14's weights (each term's own weight, 1/σ for statistics), the message prefixed
/// with "<method> (YK14 weights), ": the common body of the YK14 propagators.
PropagationSolution solve_l1_yk14(const PropagationProblem& problem, bool polish, const BlockSolver& solver,
                                  const std::string& method);

/// "converged", "max-iterations" or "failed".
std::string to_string(BlockReport::Status status);

}  // namespace cohandle::solvers
