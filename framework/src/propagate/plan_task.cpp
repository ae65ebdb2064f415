// One task -> its edit plan: resolve, select, build, solve, report.
#include "cohandle/propagate/plan_task.h"

#include <algorithm>
#include <cmath>

#include "cohandle/core/format_number.h"
#include "cohandle/error.h"
#include "cohandle/propagate/build_problem.h"
#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/resolve_edits.h"
#include "cohandle/propagate/select_handles.h"
#include "cohandle/propagate/soft_constraints.h"

namespace cohandle {

namespace {

double residual(const PropagationTerm& t, const std::vector<double>& x) {
  double r = -t.target;
  for (const auto& [v, c] : t.coefficients) r += c * x[static_cast<std::size_t>(v)];
  return r;
}

// A propagator's answer is checked before the plan uses it: a plugin bug must not become a
// silently wrong edit.
void check_solution(const PropagationProblem& problem, const PropagationSolution& s, const std::string& plugin) {
  auto fail = [&](const std::string& why) { throw PluginError(plugin, "propagate", "returned a malformed solution: " + why); };
  if (s.values.size() != problem.variables.size()) {
    fail(std::to_string(s.values.size()) + " values for " + std::to_string(problem.variables.size()) + " variables");
  }
  for (std::size_t i = 0; i < s.values.size(); ++i) {
    const PropagationVariable& v = problem.variables[i];
    const double x = s.values[i];
    if (!std::isfinite(x)) fail("value " + std::to_string(i) + " is not finite");
    const double tolerance = 1e-9 * std::max(1.0, std::abs(x));
    if (v.fixed && std::abs(x - v.fixed_value) > tolerance) {
      fail("variable " + std::to_string(i) + " is fixed at " + format_number(v.fixed_value) + " but came back as " +
           format_number(x));
    }
    if (!v.fixed && (x < v.lower - tolerance || x > v.upper + tolerance)) {
      fail("variable " + std::to_string(i) + " = " + format_number(x) + " lies outside its bounds [" +
           format_number(v.lower) + ", " + format_number(v.upper) + "]");
    }
  }
}

std::map<std::string, double> named(const std::map<Dof, double>& values) {
  std::map<std::string, double> out;
  for (const auto& [dof, v] : values) out[to_string(dof)] = v;
  return out;
}

// The soft constraints `before` and `after` violate, each marked untouched when one of its two
// handles is left as it is.
void record_violations(const HandleModel& model, const HandleConfiguration& before, const HandleConfiguration& after,
                       const std::vector<HandleRole>& roles, const PropagationOptions& options, EditPlan* plan) {
  plan->violations_before = soft_constraint_violations(model, before, options.soft_sigmas, options.min_sigma);
  plan->violations_after = soft_constraint_violations(model, after, options.soft_sigmas, options.min_sigma);
  for (auto* list : {&plan->violations_before, &plan->violations_after}) {
    for (SoftConstraintViolation& v : *list) {
      v.untouched = roles[static_cast<std::size_t>(v.dependent_handle)] == HandleRole::Untouched ||
                    roles[static_cast<std::size_t>(v.source_handle)] == HandleRole::Untouched;
    }
  }
}

}  // namespace

std::string to_string(TaskKind kind) {
  switch (kind) {
    case TaskKind::Edit: return "edit";
    case TaskKind::Alter: return "alter";
    case TaskKind::Semantic: return "semantic";
    case TaskKind::CoDeform: return "co-deform";
    case TaskKind::StyleTransfer: return "style-transfer";
    case TaskKind::Reconstruct: return "reconstruct";
  }
  return "edit";
}

bool is_edit_kind(TaskKind kind) {
  return kind == TaskKind::Edit || kind == TaskKind::Semantic || kind == TaskKind::CoDeform;
}

EditPlan plan_task(const HandleModel& model, const std::vector<std::string>& shape_ids, const EditTask& task,
                   const PropagationOptions& options, unsigned long long seed, const SolveFunction& solve,
                   const std::string& plugin) {
  const std::string where = "tasks[" + std::to_string(task.index) + "] (" + to_string(task.kind) + " on '" +
                            task.shape_id + "')";
  int shape = -1;
  try {
    shape = shape_index(shape_ids, task.shape_id);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.message());
  }
  for (const Edit& e : task.edits) {
    if (e.shape_id != task.shape_id) {
      throw InputError(where + ": an edit names model '" + e.shape_id + "'; all edits of a task are on its model");
    }
  }
  if (is_edit_kind(task.kind) && task.edits.empty()) throw InputError(where + ": it has no edit");
  const HandleConfiguration before = handle_configuration(model, shape);
  if (std::all_of(before.begin(), before.end(), [](const auto& m) { return m.empty(); })) {
    throw InputError(where + ": no learned handle is on model '" + task.shape_id + "'");
  }
  const ResolvedEdits resolved = resolve_edits(model, before, task.shape_id, task.edits, options.constraints, where);

  EditPlan plan;
  plan.shape_id = task.shape_id;
  plan.task = task.index;
  plan.kind = to_string(task.kind);
  plan.constraints = to_string(options.constraints);
  plan.plugin = plugin;
  plan.user_values = resolved.values;
  plan.silhouettes = resolved.silhouettes;
  if (!is_edit_kind(task.kind) && !resolved.silhouettes.empty()) {
    throw InputError(where + ": a silhouette is a free-form edit of one handle; use it in an 'edit' task");
  }
  plan.notes = resolved.notes;
  plan.soft_sigmas = options.soft_sigmas;

  const std::size_t n = model.handles.size();
  std::vector<HandleRole> roles(n, HandleRole::Untouched);
  std::vector<std::string> reasons(n, "not on the model");
  if (!task.propagate) {
    if (!is_edit_kind(task.kind)) throw InputError(where + ": 'propagate: false' is for edit tasks");
    // The baseline of no propagation: the user's values, nothing else moves.
    HandleConfiguration after = before;
    for (const ResolvedDofValue& u : resolved.values) after[static_cast<std::size_t>(u.handle)][u.dof] = u.value;
    for (std::size_t h = 0; h < n; ++h) {
      if (before[h].empty()) continue;
      const bool user = std::find(resolved.user_handles.begin(), resolved.user_handles.end(), static_cast<int>(h)) !=
                        resolved.user_handles.end();
      PlannedHandle ph;
      ph.handle = static_cast<int>(h);
      ph.name = model.handles[h].name;
      ph.role = user ? HandleRole::UserEdited : HandleRole::Untouched;
      ph.reason = user ? "set by the user" : "no propagation (propagate: false): only the edited handles move";
      ph.before = named(before[h]);
      ph.values = named(after[h]);
      plan.handles.push_back(ph);
      roles[h] = ph.role;
    }
    plan.status = "not-propagated";
    plan.converged = false;
    plan.notes.push_back("propagate: false: the edited handles alone move (the no-propagation baseline)");
    record_violations(model, before, after, roles, options, &plan);
    return plan;
  }
  PropagationProblem problem;
  if (is_edit_kind(task.kind)) {
    RoleSelection selection = select_edit_roles(model, before, shape, resolved.user_handles, seed, options.entry == "correlated");
    roles = selection.roles;
    reasons = selection.reasons;
    plan.notes.insert(plan.notes.end(), selection.notes.begin(), selection.notes.end());
    problem = build_edit_problem(model, before, roles, resolved.values, options);
  } else {
    const std::vector<int> subset = largest_non_adjacent_subset(model, before, resolved.user_handles);
    for (std::size_t h = 0; h < n; ++h) {
      if (!before[h].empty()) reasons[h] = "adjacent to a handle of the largest non-adjacent subset (YK14 Eq. 6)";
    }
    for (int h : subset) {
      const bool user = std::find(resolved.user_handles.begin(), resolved.user_handles.end(), h) != resolved.user_handles.end();
      roles[static_cast<std::size_t>(h)] = user ? HandleRole::UserEdited : HandleRole::SystemSet;
      reasons[static_cast<std::size_t>(h)] = user ? "set by the user" : "in the largest non-adjacent subset (YK14 Eq. 6)";
    }
    if (task.kind == TaskKind::StyleTransfer) {
      plan.notes.push_back("no user values: the model moves toward the statistics of the target collection (style transfer)");
    } else if (resolved.values.empty()) {
      plan.notes.push_back("no user values: the model moves toward the collection's statistics (style transfer)");
    }
    problem = build_alter_problem(model, before, shape, subset, resolved.values, options);
  }
  check_propagation_problem(problem);
  plan.variables = static_cast<int>(problem.variables.size());
  plan.terms = static_cast<int>(problem.terms.size());

  const std::vector<double> start = propagation_start(problem);
  PropagationSolution solution = solve(problem);
  check_solution(problem, solution, plugin);
  plan.status = solution.status;
  plan.converged = solution.status == "converged";
  plan.iterations = solution.iterations;
  plan.seconds = solution.seconds;
  plan.message = solution.message;
  // Both figures in the YK14 weights, computed here so that every propagator is measured alike.
  plan.objective_before = propagation_objective(problem, start);
  plan.objective = propagation_objective(problem, solution.values);

  HandleConfiguration after = before;
  for (std::size_t i = 0; i < problem.variables.size(); ++i) {
    const PropagationVariable& v = problem.variables[i];
    after[static_cast<std::size_t>(v.handle)][v.dof] = solution.values[i];
  }
  record_violations(model, before, after, roles, options, &plan);

  for (std::size_t h = 0; h < n; ++h) {
    if (before[h].empty()) continue;
    PlannedHandle p;
    p.handle = static_cast<int>(h);
    p.name = model.handles[h].name;
    p.role = roles[h];
    p.reason = reasons[h];
    p.before = named(before[h]);
    p.values = named(after[h]);
    plan.handles.push_back(p);
  }
  // Provenance: every term that acts on a free variable, on that variable's handle and DOF.
  auto planned = [&](int h) -> PlannedHandle& {
    return *std::find_if(plan.handles.begin(), plan.handles.end(), [h](const PlannedHandle& p) { return p.handle == h; });
  };
  for (const PropagationTerm& t : problem.terms) {
    TermProvenance tp;
    tp.kind = to_string(t.kind);
    tp.label = t.label;
    tp.conditional = t.conditional;
    tp.weight = t.weight;
    tp.sigma = t.sigma;
    tp.residual_before = residual(t, start);
    tp.residual_after = residual(t, solution.values);
    for (const auto& [v, c] : t.coefficients) {
      const PropagationVariable& var = problem.variables[static_cast<std::size_t>(v)];
      if (var.fixed) continue;
      planned(var.handle).provenance[to_string(var.dof)].push_back(tp);
    }
  }
  return plan;
}

}  // namespace cohandle
