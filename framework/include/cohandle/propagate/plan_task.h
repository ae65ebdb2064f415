#pragma once
// plan_task: one pipeline task (an edit, or an Eq. 6 alteration) -> its EditPlan.
#include <functional>
#include <string>
#include <vector>

#include "cohandle/model/edit.h"
#include "cohandle/propagate/propagation_options.h"
#include "cohandle/stages/propagator.h"

namespace cohandle {

enum class TaskKind {
  Edit,  ///< YK14 Eq. 4: user values, anchors, BFS-selected system handles
  Alter,  ///< YK14 Eq. 6: the largest non-adjacent subset; with no edits, style transfer
  /// HS19 §3: semantic parameters changed (edits of the DOFs they are bound to), solved as Edit
  Semantic,
  /// YK14 Fig. 17: an edit of one model carried to every model of the collection; each model's
  /// plan is solved as Edit
  CoDeform,
  /// YK14 Eq. 6, Fig. 18: no user values, the statistics of another collection; solved as Alter
  StyleTransfer,
  /// HS19 §3: a component replaced by the most similar of the collection; no propagation
  Reconstruct
};

COHANDLE_EXPORT std::string to_string(TaskKind kind);

struct EditTask {
  TaskKind kind = TaskKind::Edit;
  int index = 0;             ///< position in the pipeline's `tasks`, for messages and the output folder
  std::string shape_id;
  std::vector<Edit> edits;   ///< all on shape_id; may be empty for Alter
  /// false (an `edit` with `propagate: false`): the baseline of no propagation, only the
  /// user-edited handles move; no problem is built or solved, every other handle is untouched.
  bool propagate = true;
};

/// True for the kinds solved as YK14 Eq. 4 edits (Edit, Semantic, CoDeform); false for the
/// Eq. 6 kinds (Alter, StyleTransfer).
COHANDLE_EXPORT bool is_edit_kind(TaskKind kind);

/// The solver: the propagate stage wrapped by the host (call_stage), given a checked problem.
using SolveFunction = std::function<PropagationSolution(const PropagationProblem&)>;

/// Resolves the task's edits, chooses the roles, builds the Eq. 4 or Eq. 6 problem, solves it
/// with `solve`, and reports every handle of the model with its values before and after, the
/// provenance of each system-set value, the soft constraints violated before and after, and the
/// solver's figures; with `task.propagate` false (edit kinds only) only the user-edited handles
/// change and the plan's status is "not-propagated". `seed` is the entry seed of segments without edits. `plugin` names the
/// solver in the plan. Throws InputError (prefixed "tasks[i]") for bad edits or a model not in
/// `shape_ids`, PluginError naming `plugin` when the solution is malformed (wrong size,
/// non-finite, fixed values or bounds not respected).
COHANDLE_EXPORT EditPlan plan_task(const HandleModel& model, const std::vector<std::string>& shape_ids,
                                   const EditTask& task, const PropagationOptions& options, unsigned long long seed,
                                   const SolveFunction& solve, const std::string& plugin);

}  // namespace cohandle
