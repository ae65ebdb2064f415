#pragma once
// A readable summary of a learned handle model (`cohandle inspect-handles`).
#include <string>

#include "cohandle/model/handle_model.h"

namespace cohandle {

/// Handles (name, family with its probabilities, instances, free and ranged DOFs, anchor,
/// symmetric pair), then the `top_conditionals` strongest conditionals.
COHANDLE_EXPORT std::string format_handle_summary(const HandleModel& model, int top_conditionals = 10);

}  // namespace cohandle
