#pragma once
// Propagator: a constraint-propagation problem over handle DOFs -> the values the system sets
// (YK14 §4.4 Eq. 4 and Eq. 6, HS19 §5.1 Eq. 6).
//
// The host builds the problem from the learned handle model, the edited model's handle
// configuration and the user's edits (cohandle/propagate/); a propagator only solves it. All
// terms are linear inside an absolute value, so every propagator sees the same, fully explicit
// objective and two propagators can be compared on it.
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cohandle/model/edit.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/stages/stage.h"

namespace cohandle {

/// One unknown: one DOF of one handle of the edited model (the mean over the handle's instances
/// on that model, the value Eq. 3's statistics are learned on). Angles in degrees, lengths in
/// units of the unit-diagonal frame.
struct PropagationVariable {
  int handle = -1;  ///< index into HandleModel::handles
  Dof dof = Dof::Tx;
  HandleRole role = HandleRole::SystemSet;  ///< UserEdited and Anchored variables are fixed
  double current = 0.0;                     ///< s: its value on the model before the edit
  bool fixed = false;                       ///< held at `fixed_value` (a user value or an anchor)
  double fixed_value = 0.0;
  /// Bounds on a free variable (ranged DOFs in `ranges` mode); infinite when unbounded.
  /// Always lower <= current <= upper for a free variable, so `current` is feasible.
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

/// What a term stands for.
enum class TermKind {
  Conditional,  ///< an Eq. 3 conditional: x_dep - slope x_src - (μ_dep - slope μ_src), σ = residual std
  Marginal,     ///< a DOF's collection statistic: x - μ, σ = its std
  Proximity     ///< Eq. 6's λ-weighted free-form proximity: a handle DOF against the collection's
};

COHANDLE_EXPORT std::string to_string(TermKind kind);

/// weight · |Σ_k c_k x_{v_k} - target|. `weight` is the YK14 weight (1/σ for statistics, λ/scale
/// for proximity); `sigma` is kept so that a propagator with other weights (HS19: 1/σ²) can
/// rebuild its own.
struct PropagationTerm {
  TermKind kind = TermKind::Conditional;
  std::vector<std::pair<int, double>> coefficients;  ///< (variable index, coefficient), non-empty
  double target = 0.0;
  double weight = 1.0;  ///< > 0, finite
  double sigma = 1.0;   ///< > 0, finite
  int conditional = -1; ///< index into HandleModel::conditionals for a Conditional term, else -1
  std::string label;    ///< readable provenance, e.g. "P(wheel-front-left:radial r | body:+x sz)"
};

struct PropagationProblem {
  std::vector<PropagationVariable> variables;
  std::vector<PropagationTerm> terms;
};

/// Σ_i weight_i |Σ_k c_k x_{v_k} - target_i| at `values` (one per variable; fixed variables
/// are read from `values` too).
COHANDLE_EXPORT double propagation_objective(const PropagationProblem& problem, const std::vector<double>& values);

/// The starting point: `current`, with fixed variables at their fixed value.
COHANDLE_EXPORT std::vector<double> propagation_start(const PropagationProblem& problem);

/// Throws InputError naming the first problem found: a term indexing a missing variable, an
/// empty term, a non-finite or non-positive weight or sigma, non-finite values, a free
/// variable with lower > upper or its current value outside its bounds.
COHANDLE_EXPORT void check_propagation_problem(const PropagationProblem& problem);

struct PropagationSolution {
  std::vector<double> values;  ///< one per variable; fixed ones equal fixed_value
  /// "converged", "max-iterations" (values are the best feasible point found) or "failed".
  std::string status;
  double objective_before = 0.0;  ///< propagation_objective at propagation_start
  double objective_after = 0.0;   ///< propagation_objective at `values` (YK14 weights)
  int iterations = 0;
  double seconds = 0.0;
  std::string message;  ///< what the solver said, for the edit plan
};

class COHANDLE_EXPORT Propagator : public Stage {
 public:
  ~Propagator() override;
  StageKind kind() const final { return StageKind::Propagate; }

  /// Solves `problem` (checked by the host with check_propagation_problem). Minimises its own
  /// objective (the YK14 one for `sqp` and `ceres`) subject to the fixed variables and the
  /// bounds, starting from propagation_start. The returned values respect the fixed values
  /// exactly and the bounds. Deterministic for a given context.seed whatever context.threads.
  virtual PropagationSolution solve(const PropagationProblem& problem, const StageContext& context) = 0;
};

}  // namespace cohandle
