#pragma once
// resolve_params: checks parameter values against a schema and fills in the defaults.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/params/param_schema.h"

namespace cohandle {

/// One problem with a parameter value. `key` is the parameter's name, with "[i]" appended for
/// an element of a list or vector ("weights[2]"), or empty for a problem with the whole object.
struct ParamIssue {
  std::string key;
  std::string message;
};

/// Checks `values` (a JSON object, or null for "no parameters given") against `schema`:
/// unknown keys (with a "did you mean" suggestion), wrong types, values out of range, enum
/// values that are not among the choices. Returns the values with every default filled in and
/// numbers converted to their declared type (an Int given as 3.0 stays an error; a Double given
/// as 3 becomes 3.0). Problems are appended to `issues`; the result is meaningful only when none
/// were added.
COHANDLE_EXPORT nlohmann::json resolve_params(const ParamSchema& schema, const nlohmann::json& values,
                                              std::vector<ParamIssue>* issues);

/// The closest of `candidates` to `word` by edit distance, or empty when none is close
/// (more than a third of the word's length, and at least 2, away).
COHANDLE_EXPORT std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

/// " (did you mean 'x'?)" when closest_match finds one, else "".
COHANDLE_EXPORT std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace cohandle
