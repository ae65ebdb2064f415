// Semantic parameters against the learned handle model.
#include "cohandle/pipeline/semantic_parameters.h"

#include <algorithm>

#include "cohandle/error.h"
#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/resolve_edits.h"

namespace cohandle {

namespace {

bool has_dof(const Handle& handle, Dof dof) {
  return std::any_of(handle.dofs.begin(), handle.dofs.end(), [&](const DofStatistics& d) { return d.dof == dof; });
}

std::string binding(const SemanticParameter& p) { return "'" + p.name + "' (\"" + p.handle + " " + p.dof + "\")"; }

}  // namespace

void check_semantic_parameters(const std::vector<SemanticParameter>& parameters, const HandleModel& model) {
  for (const SemanticParameter& p : parameters) {
    const std::string where = "semantic parameter " + binding(p);
    std::vector<int> matched;
    try {
      matched = match_handles(model, p.handle, where);
    } catch (const InputError& e) {
      throw InputError(e.message(), p.where);
    }
    const Dof dof = dof_from_string(p.dof);
    if (std::any_of(matched.begin(), matched.end(),
                    [&](int h) { return has_dof(model.handles[static_cast<std::size_t>(h)], dof); })) {
      continue;
    }
    std::vector<std::string> dofs;
    for (int h : matched) {
      for (const DofStatistics& d : model.handles[static_cast<std::size_t>(h)].dofs) {
        if (std::find(dofs.begin(), dofs.end(), to_string(d.dof)) == dofs.end()) dofs.push_back(to_string(d.dof));
      }
    }
    std::string list;
    for (const std::string& d : dofs) list += (list.empty() ? "" : ", ") + d;
    throw InputError(where + ": the handle '" + p.handle + "' has no DOF '" + p.dof + "'; its DOFs: " +
                         (list.empty() ? std::string("none") : list),
                     p.where);
  }
}

void check_semantic_task(const TaskSpec& task, const std::vector<SemanticParameter>& parameters,
                         const HandleModel& model, int shape) {
  if (task.task.kind != TaskKind::Semantic) return;
  const HandleConfiguration configuration = handle_configuration(model, shape);
  const std::string where = "tasks[" + std::to_string(task.task.index) + "] (semantic on '" + task.task.shape_id + "')";
  for (const std::string& name : task.semantic) {
    auto p = std::find_if(parameters.begin(), parameters.end(), [&](const SemanticParameter& s) { return s.name == name; });
    if (p == parameters.end()) throw InputError(where + ": unknown semantic parameter '" + name + "'", task.where);
    std::vector<int> matched;
    try {
      matched = match_handles(model, p->handle, where + " semantic parameter " + binding(*p));
    } catch (const InputError& e) {
      throw InputError(e.message(), task.where);
    }
    const Dof dof = dof_from_string(p->dof);
    matched = handles_on_model(model, configuration, p->handle, matched);
    const bool present = std::any_of(matched.begin(), matched.end(), [&](int h) {
      return configuration[static_cast<std::size_t>(h)].count(dof) > 0;
    });
    if (!present) {
      throw InputError(where + ": semantic parameter " + binding(*p) + " is bound to a handle that model '" +
                           task.task.shape_id + "' lacks (no surface of the model is in the handle's cluster, or it "
                           "has no '" + p->dof + "'); set it on a model that has it, or bind the parameter to a "
                           "handle every model has",
                       task.where);
    }
  }
}

}  // namespace cohandle
