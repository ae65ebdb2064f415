#pragma once
// Internal to plugins/solvers: the hard rows of an L1 block taken as the equalities they are.
//
// A learned handle model holds many identities: two DOFs that measure one quantity (the four
// wheels' radii, a box face's span and its neighbour's), whose residual std is at the min_sigma
// floor, so that their term weighs 1/sigma = 1e6 next to weights of 1..1e4. In the L1 objective
// such a term is an exact penalty: at the optimum it is zero unless a bound or another identity
// prevents it. Solving with the 1e6 weights as they are makes every method badly conditioned
// (SLSQP's quadratic model and Ceres' Gauss-Newton model are dominated by them) and makes the
// optimal vertex degenerate (chains of identities are linearly dependent), which is where the
// active-set finish used to stall.
//
// The reduction substitutes them instead: every hard row with one or two variables is solved for
// a variable, x_v = scale_v * y_root + offset_v, with one y per group of variables that the hard
// rows tie together (a group may be determined, y fixed, by a hard row over one variable or by a
// variable whose bounds are equal); the bounds of a group are the intersection of its members'.
// A hard row that cannot be substituted (its variables already share a group, the intersection
// would be empty, more than two variables) stays a weighted row. The other rows are rewritten
// over the groups and the groups split into independent blocks, which the methods solve; the
// answer is mapped back exactly. Whether substitution was right is not assumed: expand_multipliers
// recovers the multipliers of the substituted rows from the reduced problem's, and
// verify_l1_certificate (l1_problem.h) accepts the point only when every one is within its weight,
// which is exactly the condition for the equality-constrained optimum to be the L1 optimum.
#include <vector>

#include "l1/l1_problem.h"

namespace cohandle::solvers {

struct EqualityReduction {
  /// Per variable of the full block: x_v = scale[v] * y[root[v]] + offset[v]; root -1 when the
  /// variable is determined (x_v = offset[v]). A root r has root[r] = r, scale 1, offset 0.
  std::vector<int> root;
  std::vector<double> scale, offset;
  /// Per row of the full block: 1 when it was substituted (an equality), else 0.
  std::vector<char> substituted;
  /// Per root: the member whose bound gives the group's lower / upper bound (-1: unbounded).
  std::vector<int> lower_source, upper_source;
  /// The reduced blocks; variable j of block k is the root `roots[k][j]`, row i has `term` = the
  /// index of its row in the full block.
  std::vector<L1Block> blocks;
  std::vector<std::vector<int>> roots;
  /// Every root's value at the start (clamped into its group's bounds); roots in no reduced row
  /// keep it.
  std::vector<double> start;
  int substituted_rows = 0;
};

/// Reduces `block`: rows with weight >= `hard_weight`
/// with one or two variables are the candidates for substitution (processed by decreasing weight,
/// then index). With none substituted the result is one block with `block`'s variables and rows
/// and the identity mapping.
EqualityReduction reduce_equalities(const L1Block& block, double hard_weight);

/// The full block's point for the reduced blocks' points `y` (one vector per reduced block).
std::vector<double> expand_reduced(const EqualityReduction& reduction, const std::vector<std::vector<double>>& y);

/// The full block's multipliers at the full point `x` (expand_reduced of the reduced points),
/// given the reduced blocks' multipliers (one per reduced block, each from a certificate of that
/// block): the reduced ones mapped back, the substituted rows' recovered by back-substitution
/// along the tree of substitutions. The caller verifies them with verify_l1_certificate.
L1Multipliers expand_multipliers(const L1Block& block, const EqualityReduction& reduction, const std::vector<double>& x,
                                 const std::vector<L1Multipliers>& reduced);

}  // namespace cohandle::solvers
