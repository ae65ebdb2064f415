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
  int term = -1;        ///< index into PropagationProblem::terms (in a reduced block: the full block's row)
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

/// Multipliers of an L1 block's optimality condition at a point x:
///   sum_i rows_i a_i + bounds = 0, rows_i = w_i sign(r_i) when r_i != 0, |rows_i| <= w_i when r_i = 0,
///   bounds_j <= 0 for a variable at its lower bound, >= 0 at its upper bound, 0 otherwise.
struct L1Multipliers {
  std::vector<double> rows;    ///< one per row of the block
  std::vector<double> bounds;  ///< one per variable of the block
};

/// The rows whose residual counts as zero at x: |r_i| <= 1e-11 (1 + |b_i| + sum_k |a_ik x_k|).
bool row_at_zero(const L1Row& row, const std::vector<double>& x);

/// Checks the optimality condition above at `x` directly (no factorisation): each zero row's
/// multiplier within its weight (relative 1e-9), each other row's equal to w sign(r), each bound
/// multiplier of the right sign on a variable at that bound, and the sum zero to 1e-8 relative to
/// the magnitudes summed plus 1e-10 of the block's largest weight. True proves `x` optimal (up to those tolerances).
bool verify_l1_certificate(const L1Block& block, const std::vector<double>& x, const L1Multipliers& multipliers);

/// What a block solver reports.
struct BlockReport {
  enum class Status { Converged, MaxIterations, Failed } status = Status::Converged;
  int iterations = 0;
  std::string message;  ///< empty, or what went wrong
  /// Optional: the method's own multipliers at its answer (GLPK's duals), which the driver
  /// verifies (verify_l1_certificate) before it runs the finish; empty when the method has none.
  L1Multipliers multipliers;
};

/// Solves one block in place: `x` arrives at the block's start point (feasible) and leaves at the
/// solver's answer.
using BlockSolver = std::function<BlockReport(const L1Block& block, std::vector<double>& x)>;

/// Statistics with a sigma at most this (in the units of their DOFs) are identities to the
/// solvers: their rows are substituted as equalities before the method runs (reduce_equalities,
/// l1/equality_reduction.h), and the certificate checks that this was right. The min_sigma floor
/// of the learned statistics (1e-6 by default) is below it; the smallest sigma of a statistic that
/// is not an identity on the generated collections is about 1e-4.
constexpr double kEqualitySigma = 1e-5;

/// The common driver of the solver plugins: builds the L1 problem with `weights` and, per block,
/// substitutes the rows of weight >= `hard_weight` as equalities (reduce_equalities), runs
/// `solver` on every reduced block and maps the answer back. When `polish`, the answer is
/// certified: by the method's own multipliers when it returns them, else after snapping each
/// reduced block onto its active set (polish_l1) and running the active-set finish (finish_l1);
/// the reduced multipliers are mapped back to the full block, the substituted rows' recovered, and
/// the whole checked by verify_l1_certificate. A block whose reduced certificate fails (a
/// substituted row that is not zero at the optimum) is finished on the full block. A certified
/// block is `converged`. The driver keeps every variable within its bounds, never returns a
/// block whose objective is above its start, and fills in the solution: the YK14 objective
/// before and after, the worst block status, iterations (the method's plus the finish steps,
/// summed over blocks), seconds, and a message naming the blocks, how many were certified, how
/// many identities were substituted, the objective the method reached on its own (before the snap
/// and the finish: how much of the work the finish did), the finish steps and what the method
/// reported.
/// `own_before` / `own_after`, when non-null, receive the objective with `weights`.
PropagationSolution solve_l1(const PropagationProblem& problem, const std::vector<double>& weights, double hard_weight,
                             bool polish, const BlockSolver& solver, double* own_before = nullptr,
                             double* own_after = nullptr);

/// solve_l1 with YK14's weights (each term's own weight, 1/σ for statistics), the message prefixed
/// with "<method> (YK14 weights), ": the common body of the YK14 propagators.
PropagationSolution solve_l1_yk14(const PropagationProblem& problem, bool polish, const BlockSolver& solver,
                                  const std::string& method);

/// "converged", "max-iterations" or "failed".
std::string to_string(BlockReport::Status status);

}  // namespace cohandle::solvers
