// The YK14 Eq. 4 and Eq. 6 problems over a model's handle DOFs.
#include "cohandle/propagate/build_problem.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "cohandle/error.h"
#include "cohandle/propagate/soft_constraints.h"

namespace cohandle {

namespace {

const DofStatistics* statistics_of(const Handle& handle, Dof dof) {
  for (const DofStatistics& d : handle.dofs) {
    if (d.dof == dof) return &d;
  }
  return nullptr;
}

bool is_length(Dof d) { return d == Dof::R || d == Dof::L || d == Dof::Sx || d == Dof::Sy || d == Dof::Sz; }

class ProblemBuilder {
 public:
  ProblemBuilder(const HandleModel& model, const HandleConfiguration& configuration, const PropagationOptions& options)
      : model_(model), configuration_(configuration), options_(options) {
    if (configuration.size() != model.handles.size()) {
      throw InputError("propagation problem: the configuration does not match the handle model");
    }
  }

  // Every DOF of a user or anchored handle, fixed at the user's value or its current one.
  // `only`: which DOFs to add (all when empty).
  using DofFilter = std::function<bool(Dof)>;
  void add_fixed_handle(int h, HandleRole role, const std::vector<ResolvedDofValue>& user_values,
                        DofFilter only = nullptr) {
    for (const auto& [dof, current] : configuration_[static_cast<std::size_t>(h)]) {
      if (only != nullptr && !only(dof)) continue;
      PropagationVariable v;
      v.handle = h;
      v.dof = dof;
      v.role = role;
      v.current = current;
      v.fixed = true;
      v.fixed_value = current;
      for (const ResolvedDofValue& u : user_values) {
        if (u.handle == h && u.dof == dof) v.fixed_value = u.value;
      }
      add(v);
    }
  }

  // The manipulable DOFs of a system-set handle, free within their bounds.
  void add_system_handle(int h, DofFilter only = nullptr) {
    const Handle& handle = model_.handles[static_cast<std::size_t>(h)];
    for (const auto& [dof, current] : configuration_[static_cast<std::size_t>(h)]) {
      if (only != nullptr && !only(dof)) continue;
      const DofStatistics* stats = statistics_of(handle, dof);
      bool bounded = false;
      switch (options_.constraints) {
        case ConstraintsMode::Off: break;
        case ConstraintsMode::On:
          if (stats != nullptr && stats->state == DofState::Fixed) continue;  // stays, enters terms as a constant
          bounded = stats != nullptr && stats->state == DofState::Ranged;
          break;
        case ConstraintsMode::Ranges: bounded = stats != nullptr; break;
      }
      PropagationVariable v;
      v.handle = h;
      v.dof = dof;
      v.role = HandleRole::SystemSet;
      v.current = current;
      if (bounded) {
        v.lower = std::min(stats->range_min, current);
        v.upper = std::max(stats->range_max, current);
      }
      if (is_length(dof)) v.lower = std::min(std::max(v.lower, 0.0), current);
      add(v);
    }
  }

  // weight |x_dep − slope x_src − target|, the target by PropagationOptions::targets (the
  // conditional mean's μ_dep − slope μ_src, or the values before the edit), constants folded into
  // it. False when a DOF is missing on the model or no free variable is involved.
  bool add_conditional(int index) {
    const Conditional& c = model_.conditionals[static_cast<std::size_t>(index)];
    const auto& dep = configuration_[static_cast<std::size_t>(c.dependent_handle)];
    const auto& src = configuration_[static_cast<std::size_t>(c.source_handle)];
    if (dep.count(c.dependent_dof) == 0 || src.count(c.source_dof) == 0) return false;
    PropagationTerm t;
    t.kind = TermKind::Conditional;
    t.conditional = index;
    const int vd = find(c.dependent_handle, c.dependent_dof);
    const int vs = find(c.source_handle, c.source_dof);
    // A DOF the edit sets: fixed at a value other than its current one.
    const auto edited = [&](int v) {
      if (v < 0) return false;
      const PropagationVariable& x = problem_.variables[static_cast<std::size_t>(v)];
      return x.fixed && x.fixed_value != x.current;
    };
    const bool change = targets_ == "change" || (targets_ == "edit-mean" && !edited(vd) && !edited(vs));
    if (change) {
      t.target = dep.at(c.dependent_dof) - c.slope * src.at(c.source_dof);  // Δx_dep = slope Δx_src
    } else {
      t.target = c.mean_dependent - c.slope * c.mean_source;  // YK14 Eq. 3, conditional mean
    }
    bool free = false;
    if (vd >= 0) {
      t.coefficients.emplace_back(vd, 1.0);
      free = free || !problem_.variables[static_cast<std::size_t>(vd)].fixed;
    } else {
      t.target -= dep.at(c.dependent_dof);
    }
    if (vs >= 0 && c.slope != 0.0) {
      t.coefficients.emplace_back(vs, -c.slope);
      free = free || !problem_.variables[static_cast<std::size_t>(vs)].fixed;
    } else {
      t.target += c.slope * src.at(c.source_dof);
    }
    if (!free) return false;
    t.sigma = std::max(c.residual_std, options_.min_sigma);
    t.weight = 1.0 / t.sigma;
    t.label = conditional_label(model_, c);
    problem_.terms.push_back(t);
    return true;
  }

  // |x − μ| / σ for every free variable (Eq. 3's P(k_j)).
  void add_marginals() {
    for (std::size_t i = 0; i < problem_.variables.size(); ++i) {
      const PropagationVariable& v = problem_.variables[i];
      if (v.fixed) continue;
      const Handle& handle = model_.handles[static_cast<std::size_t>(v.handle)];
      const DofStatistics* stats = statistics_of(handle, v.dof);
      if (stats == nullptr) continue;
      PropagationTerm t;
      t.kind = TermKind::Marginal;
      t.coefficients = {{static_cast<int>(i), 1.0}};
      t.target = stats->mean;
      t.sigma = std::max(stats->std, options_.min_sigma);
      t.weight = 1.0 / t.sigma;
      t.label = "P(" + handle.name + " " + to_string(v.dof) + ")";
      problem_.terms.push_back(t);
    }
  }

  // Eq. 6's λ Σ D_j for a free-form handle, read in DOF space: per translation and scale DOF
  // and per other model with the handle, (λ / M) |x − v_m|.
  void add_proximity(int h, int shape) {
    if (!(options_.lambda > 0)) return;
    const Handle& handle = model_.handles[static_cast<std::size_t>(h)];
    std::map<int, std::pair<std::string, std::map<Dof, std::pair<double, int>>>> others;
    for (const HandleInstance& inst : handle.instances) {
      if (inst.shape == shape) continue;
      auto& entry = others[inst.shape];
      entry.first = inst.shape_id;
      for (const auto& [dof, value] : inst.values) {
        entry.second[dof].first += value;
        ++entry.second[dof].second;
      }
    }
    if (others.empty()) return;
    const double weight = options_.lambda / static_cast<double>(others.size());
    for (Dof dof : {Dof::Tx, Dof::Ty, Dof::Tz, Dof::Sx, Dof::Sy, Dof::Sz}) {
      const int v = find(h, dof);
      if (v < 0 || problem_.variables[static_cast<std::size_t>(v)].fixed) continue;
      const DofStatistics* stats = statistics_of(handle, dof);
      for (const auto& [other, entry] : others) {
        const auto it = entry.second.find(dof);
        if (it == entry.second.end()) continue;
        PropagationTerm t;
        t.kind = TermKind::Proximity;
        t.coefficients = {{v, 1.0}};
        t.target = it->second.first / it->second.second;
        t.weight = weight;
        t.sigma = std::max(stats != nullptr ? stats->std : 0.0, options_.min_sigma);
        t.label = "D(" + handle.name + " " + to_string(dof) + ", model " + entry.first + ")";
        problem_.terms.push_back(t);
      }
    }
  }

  // stay / σ · |x − x₀| for every free variable: the tie-break of the edit problem.
  void add_stay() {
    if (!(options_.stay > 0)) return;
    for (std::size_t i = 0; i < problem_.variables.size(); ++i) {
      const PropagationVariable& v = problem_.variables[i];
      if (v.fixed) continue;
      const Handle& handle = model_.handles[static_cast<std::size_t>(v.handle)];
      const DofStatistics* stats = statistics_of(handle, v.dof);
      PropagationTerm t;
      t.kind = TermKind::Proximity;
      t.coefficients = {{static_cast<int>(i), 1.0}};
      t.target = v.current;
      t.sigma = std::max(stats != nullptr ? stats->std : 0.0, options_.min_sigma);
      t.weight = options_.stay / t.sigma;
      t.label = "stay(" + handle.name + " " + to_string(v.dof) + ")";
      problem_.terms.push_back(t);
    }
  }

  /// What conditional terms target (PropagationOptions::targets); "mean" until set.
  void use_targets(const std::string& targets) { targets_ = targets; }

  PropagationProblem take() { return std::move(problem_); }

 private:
  void add(const PropagationVariable& v) {
    index_[{v.handle, v.dof}] = static_cast<int>(problem_.variables.size());
    problem_.variables.push_back(v);
  }
  int find(int h, Dof d) const {
    const auto it = index_.find({h, d});
    return it == index_.end() ? -1 : it->second;
  }

  const HandleModel& model_;
  const HandleConfiguration& configuration_;
  const PropagationOptions& options_;
  PropagationProblem problem_;
  std::map<std::pair<int, Dof>, int> index_;
  std::string targets_ = "mean";
};

bool constrained(HandleRole r) { return r != HandleRole::Untouched; }

bool pose_dof(Dof d) {
  return d == Dof::Tx || d == Dof::Ty || d == Dof::Tz || d == Dof::Rx || d == Dof::Ry || d == Dof::Rz;
}
bool size_dof(Dof d) { return !pose_dof(d); }

}  // namespace

PropagationProblem build_edit_problem(const HandleModel& model, const HandleConfiguration& configuration,
                                      const std::vector<HandleRole>& roles,
                                      const std::vector<ResolvedDofValue>& user_values,
                                      const PropagationOptions& options) {
  if (roles.size() != model.handles.size()) throw InputError("propagation problem: one role per handle expected");
  ProblemBuilder builder(model, configuration, options);
  builder.use_targets(options.targets);
  // Whether the system sets DOF d of handle h (else it is fixed: a user value, or held).
  const auto sets = [&](int h, Dof d) {
    switch (roles[static_cast<std::size_t>(h)]) {
      case HandleRole::SystemSet: return true;
      case HandleRole::Untouched: return false;
      case HandleRole::Anchored:
        // "pose": its sizes are set by the system; "place": its height and sizes; "all": nothing.
        if (options.anchor_holds == "pose") return size_dof(d);
        if (options.anchor_holds == "place") return size_dof(d) || d == Dof::Ty;
        return false;
      case HandleRole::UserEdited:
        // "user-dofs": what the user did not set follows the statistics.
        if (options.edited_handle != "user-dofs") return false;
        return std::none_of(user_values.begin(), user_values.end(),
                            [&](const ResolvedDofValue& u) { return u.handle == h && u.dof == d; });
    }
    return false;
  };
  for (std::size_t h = 0; h < roles.size(); ++h) {
    if (configuration[h].empty() || !constrained(roles[h])) continue;
    const int hi = static_cast<int>(h);
    if (roles[h] == HandleRole::SystemSet) {
      builder.add_system_handle(hi);
      continue;
    }
    builder.add_fixed_handle(hi, roles[h], user_values, [&](Dof d) { return !sets(hi, d); });
    builder.add_system_handle(hi, [&](Dof d) { return sets(hi, d); });
  }
  // YK14 Eq. 4: the statistics pertaining to the user edited and anchored handles, through the
  // system-set handles (and DOFs) that carry the edit on.
  for (std::size_t i = 0; i < model.conditionals.size(); ++i) {
    const Conditional& c = model.conditionals[i];
    const HandleRole rd = roles.at(static_cast<std::size_t>(c.dependent_handle));
    const HandleRole rs = roles.at(static_cast<std::size_t>(c.source_handle));
    const bool links = (sets(c.dependent_handle, c.dependent_dof) && constrained(rs)) ||
                       (sets(c.source_handle, c.source_dof) && constrained(rd));
    if (links) builder.add_conditional(static_cast<int>(i));
  }
  builder.add_stay();
  return builder.take();
}

PropagationProblem build_alter_problem(const HandleModel& model, const HandleConfiguration& configuration, int shape,
                                       const std::vector<int>& subset, const std::vector<ResolvedDofValue>& user_values,
                                       const PropagationOptions& options) {
  ProblemBuilder builder(model, configuration, options);
  std::set<int> in_subset(subset.begin(), subset.end());
  for (int h : subset) {
    if (h < 0 || static_cast<std::size_t>(h) >= model.handles.size() || configuration[static_cast<std::size_t>(h)].empty()) {
      throw InputError("propagation problem: subset handle " + std::to_string(h) + " is not on the model");
    }
    const bool user = std::any_of(user_values.begin(), user_values.end(),
                                  [h](const ResolvedDofValue& u) { return u.handle == h; });
    if (user) {
      builder.add_fixed_handle(h, HandleRole::UserEdited, user_values);
    } else {
      builder.add_system_handle(h);
    }
  }
  for (std::size_t i = 0; i < model.conditionals.size(); ++i) {
    const Conditional& c = model.conditionals[i];
    if (in_subset.count(c.dependent_handle) && in_subset.count(c.source_handle)) builder.add_conditional(static_cast<int>(i));
  }
  builder.add_marginals();
  for (int h : subset) {
    if (model.handles[static_cast<std::size_t>(h)].family == SurfaceFamily::FreeForm) builder.add_proximity(h, shape);
  }
  return builder.take();
}

}  // namespace cohandle
