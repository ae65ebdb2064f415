#pragma once
// DOF values as users write them in edits: "0.3", 0.3, "+20%", "-0.05".
#include <string>

#include <nlohmann/json.hpp>

#include "cohandle/model/edit.h"

namespace cohandle {

/// Parses the value of `dof` in an edit: a number (absolute), a string holding a number
/// (absolute, "0.3"), a signed percentage ("+20%", "-5%": relative to the current value), or a
/// signed number ("+0.05", "-0.05": an offset added to the current value). Throws InputError
/// saying which forms are accepted for anything else (non-numeric, "20%" without a sign,
/// non-finite, booleans, lists).
COHANDLE_EXPORT DofTarget parse_dof_target(Dof dof, const nlohmann::json& value);

/// The target as a user would write it: 0.3, "+20%", "-0.05".
COHANDLE_EXPORT std::string format_dof_target(const DofTarget& target);

/// The value `target` sets a DOF to whose current value is `current`.
COHANDLE_EXPORT double resolve_dof_target(const DofTarget& target, double current);

}  // namespace cohandle
