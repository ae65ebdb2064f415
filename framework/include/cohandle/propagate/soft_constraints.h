#pragma once
// Soft constraints (YK14 §4.4): the pairwise conditionals a configuration violates.
#include <vector>

#include "cohandle/model/edit.h"
#include "cohandle/propagate/handle_configuration.h"

namespace cohandle {

/// The z-score of conditional `c` in `configuration`: (x_dep − E[dep | src = x_src]) /
/// max(residual_std, min_sigma). Sets *defined to false (and returns 0) when either DOF has no
/// value in the configuration.
COHANDLE_EXPORT double conditional_z(const Conditional& c, const HandleConfiguration& configuration, double min_sigma,
                                     bool* defined, double* expected = nullptr);

/// "P(<dependent name> <dof> | <source name> <dof>)".
COHANDLE_EXPORT std::string conditional_label(const HandleModel& model, const Conditional& c);

/// Every conditional of `model` whose |z| in `configuration` exceeds `sigmas`, in the order of
/// HandleModel::conditionals (strongest first). Conditionals with a handle or DOF the
/// configuration lacks are skipped. Throws InputError when `configuration` has not one entry
/// per handle or sigmas <= 0.
COHANDLE_EXPORT std::vector<SoftConstraintViolation> soft_constraint_violations(const HandleModel& model,
                                                                               const HandleConfiguration& configuration,
                                                                               double sigmas, double min_sigma = 1e-6);

}  // namespace cohandle
