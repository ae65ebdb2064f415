#pragma once
// HandleConfiguration: the DOF values of every handle on one model of the collection.
#include <map>
#include <string>
#include <vector>

#include "cohandle/model/handle_model.h"

namespace cohandle {

/// Per handle (index into HandleModel::handles), its DOF values on the model: for each DOF the
/// mean over the handle's instances on that model that define it, which is the value the Eq. 3
/// conditionals are learned on. An empty map: the handle is absent from the model.
using HandleConfiguration = std::vector<std::map<Dof, double>>;

/// The configuration of the model with Collection index `shape` (HandleInstance::shape).
COHANDLE_EXPORT HandleConfiguration handle_configuration(const HandleModel& model, int shape);

/// The index of `shape_id` among the models the handle model was learned on (the
/// HandleInstance::shape that carries that shape_id), looked up in `shape_ids` (the
/// collection's ids, in order). Throws InputError naming the id, with "did you mean" and the
/// first ids, when it is not there.
COHANDLE_EXPORT int shape_index(const std::vector<std::string>& shape_ids, const std::string& shape_id);

}  // namespace cohandle
