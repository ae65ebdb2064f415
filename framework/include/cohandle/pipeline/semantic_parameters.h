#pragma once
// Semantic parameters (HS19 §3) against a learned handle model: the bindings of `semantic:` and
// the models a `semantic` task changes (docs/pipelines.md, "semantic").
#include <vector>

#include "cohandle/model/handle_model.h"
#include "cohandle/pipeline/pipeline.h"

namespace cohandle {

/// Checks every binding of `parameters` against `model`: its handle (name or glob) matches a
/// learned handle and one of the matched handles has the bound DOF. Throws InputError at the
/// binding's place in the pipeline file, naming the parameter, with "did you mean" and the
/// learned handles for an unknown handle, and the DOFs the handles have for a missing DOF.
COHANDLE_EXPORT void check_semantic_parameters(const std::vector<SemanticParameter>& parameters,
                                               const HandleModel& model);

/// Checks that model `shape` (an index into the collection) carries, for every semantic
/// parameter `task` sets, a handle its binding matches that has the bound DOF. Throws InputError
/// at the task's place naming the task, the parameter, its binding and the model. Does nothing
/// for tasks that are not `semantic`.
COHANDLE_EXPORT void check_semantic_task(const TaskSpec& task, const std::vector<SemanticParameter>& parameters,
                                         const HandleModel& model, int shape);

}  // namespace cohandle
