#pragma once
// Edit: what a user asks; EditPlan: what the solver decided.
#include <map>
#include <string>
#include <vector>

#include "cohandle/model/handle_model.h"

namespace cohandle {

/// A DOF target: absolute value, or relative to the rest value when `relative` (then `value`
/// is a fraction, 0.2 meaning +20%).
struct DofTarget {
  Dof dof = Dof::Tx;
  double value = 0.0;
  bool relative = false;
};

struct Edit {
  std::string shape_id;
  std::string handle;  ///< handle name
  std::vector<DofTarget> targets;
};

enum class HandleRole { UserEdited, Anchored, SystemSet, Untouched };

COHANDLE_EXPORT std::string to_string(HandleRole role);
COHANDLE_EXPORT HandleRole handle_role_from_string(const std::string& name);

struct PlannedHandle {
  int handle = -1;
  HandleRole role = HandleRole::Untouched;
  std::map<std::string, double> values;  ///< DOF name -> value decided
  std::string reason;                    ///< the statistics or constraint behind it
};

struct EditPlan {
  std::string shape_id;
  std::vector<PlannedHandle> handles;
  bool converged = false;
  int iterations = 0;
  double objective = 0.0;
  std::string message;
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const DofTarget& t);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, DofTarget& t);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Edit& e);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Edit& e);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const PlannedHandle& p);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, PlannedHandle& p);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const EditPlan& p);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, EditPlan& p);

}  // namespace cohandle
