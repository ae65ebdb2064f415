#pragma once
// The propagation problems of YK14 Eq. 4 (an edit) and Eq. 6 (explicit alteration, style
// transfer) over a model's handle DOFs, for any Propagator (cohandle/stages/propagator.h).
#include <vector>

#include "cohandle/model/edit.h"
#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/propagation_options.h"
#include "cohandle/stages/propagator.h"

namespace cohandle {

/// YK14 Eq. 4. Variables: every DOF on the model of the UserEdited and Anchored handles, fixed
/// (user values where given, else the current value); the manipulable DOFs of the SystemSet
/// handles, free (`off`: every DOF; `on`: free and ranged DOFs, ranged ones bounded to
/// [range_min, range_max]; `ranges`: every DOF, bounded to its range), bounds widened to
/// contain the current value and r, l, s bounded below by 0. Terms: each conditional
/// (HandleModel::conditionals) that links a SystemSet handle to a UserEdited, Anchored or
/// SystemSet handle, weight 1/σ with σ = max(residual_std, min_sigma); a DOF that is not a
/// variable enters the target as the constant it is. `roles` has one entry per handle.
/// Throws InputError when `roles` or `configuration` do not match the model.
COHANDLE_EXPORT PropagationProblem build_edit_problem(const HandleModel& model, const HandleConfiguration& configuration,
                                                      const std::vector<HandleRole>& roles,
                                                      const std::vector<ResolvedDofValue>& user_values,
                                                      const PropagationOptions& options);

/// YK14 Eq. 6 over `subset` (largest_non_adjacent_subset): its handles with user values are
/// UserEdited (every DOF fixed, as in Eq. 4), the others SystemSet with variables as in Eq. 4.
/// Terms: every conditional between two handles of the subset; the marginal |x − μ|/σ of each
/// free variable (the P(k_j) of Eq. 3, σ = max(std, min_sigma)); for each free-form handle of
/// the subset, λ-weighted proximity terms standing for D_j: per translation and scale DOF and
/// per other model m that has the handle, (λ / M) |x − v_m|, M the number of such models — the
/// mean L1 distance of the handle's placement and extent to its instances on the other models
/// (docs/propagation.md). No terms when λ = 0. `shape` is the model's collection index.
COHANDLE_EXPORT PropagationProblem build_alter_problem(const HandleModel& model, const HandleConfiguration& configuration,
                                                       int shape, const std::vector<int>& subset,
                                                       const std::vector<ResolvedDofValue>& user_values,
                                                       const PropagationOptions& options);

}  // namespace cohandle
