#pragma once
// Pairwise conditional statistics among handles (YK14 §4.4, Eq. 3).
#include <vector>

#include "cohandle/learn/learn_handles.h"

namespace cohandle {

/// The relation forest of `conditionals` (sorted strongest first): Kruskal's maximum spanning
/// forest over the DOF variables (handle, DOF) with edges weighted by ρ² — for Gaussians the
/// Chow–Liu forest, the tree-shaped joint that keeps the most mutual information. A conditional
/// enters when it links two variables not yet connected by stronger ones, so statistics implied by
/// stronger ones (the twelve pairs among four equal wheel radii) are left out. Forest edges with
/// 1 − ρ² ≤ identity_tolerance go to `identities` (two measurements of one quantity), the others
/// to `significant`; both are indices into `conditionals`, strongest first. Of the two directions
/// of a pair the first in `conditionals` is taken. identity_tolerance in [0, 1).
struct RelationForest {
  std::vector<int> significant;
  std::vector<int> identities;
};
COHANDLE_EXPORT RelationForest relation_forest(const std::vector<Conditional>& conditionals, double identity_tolerance);

/// For every ordered pair of distinct handles (i, j) present together in at least
/// options.min_shared_models models and every pair of DOFs with variance on both (with
/// condition_on "varying", only DOFs at or above their fixing threshold), a bivariate Gaussian
/// of (k_i, k_j) over those models (a handle with several instances in a model contributes their
/// mean) gives P(k_i | k_j): mean μ_i + ρ σ_i/σ_j (x - μ_j), variance σ_i²(1 - ρ²). Pairs with zero
/// variance on either side are skipped. Kept: |ρ| >= min_correlation and significant (Bonferroni),
/// then per dependent (handle, DOF) its max_conditionals_per_dof strongest, its conditional on the
/// same DOF of its symmetric pair (Handle::symmetric_pair) and every edge of the
/// relation forest of all kept ones (so relation_forest of the result is that forest); sorted by
/// 1 - ρ² (strongest first), ties by (dependent, dependent dof, source, source dof).
COHANDLE_EXPORT std::vector<Conditional> learn_conditionals(const std::vector<Handle>& handles,
                                                            const LearnOptions& options, int threads);

}  // namespace cohandle
