#pragma once
// Pairwise conditional statistics among handles (YK14 §4.4, Eq. 3).
#include <vector>

#include "cohandle/learn/learn_handles.h"

namespace cohandle {

/// For every ordered pair of distinct handles (i, j) present together in at least
/// options.min_shared_models models and every pair of DOFs that vary on both (std at or above
/// the DOF's fixing threshold in `Handle::dofs`, whatever dof_mode says), a bivariate Gaussian
/// of (k_i, k_j) over those models (a handle with several instances in a model contributes their
/// mean) gives P(k_i | k_j): mean μ_i + ρ σ_i/σ_j (x - μ_j), variance σ_i²(1 - ρ²). Pairs with zero
/// variance on either side are skipped. Kept: |ρ| >= min_correlation, at most
/// max_conditionals_per_handle per dependent handle; sorted by 1 - ρ² (strongest first), ties by
/// (dependent, dependent dof, source, source dof).
COHANDLE_EXPORT std::vector<Conditional> learn_conditionals(const std::vector<Handle>& handles,
                                                            const LearnOptions& options, int threads);

}  // namespace cohandle
