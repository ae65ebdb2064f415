#pragma once
// A readable summary of an edit plan (`cohandle inspect-edit`).
#include <string>

#include "cohandle/model/edit.h"

namespace cohandle {

/// The task, the solver's figures, the user's values, the notes, every handle that is not
/// untouched with the DOF values it changed and, for system-set values, up to `top_terms` of
/// the statistics behind each, then the soft constraints violated before and after (at most
/// `top_terms` listed). Values are printed with 4 significant digits.
COHANDLE_EXPORT std::string format_edit_plan(const EditPlan& plan, int top_terms = 3);

}  // namespace cohandle
