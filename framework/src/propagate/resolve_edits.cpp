// A task's edits against one model: matching, DOF checks, constraint modes, later-wins.
#include "cohandle/propagate/resolve_edits.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fnmatch.h>

#include "cohandle/core/format_number.h"
#include "cohandle/deform/silhouette.h"
#include "cohandle/error.h"
#include "cohandle/params/resolve_params.h"
#include "cohandle/propagate/dof_value.h"

namespace cohandle {

namespace {

std::string list_names(const std::vector<std::string>& names, std::size_t at_most) {
  std::string text;
  for (std::size_t i = 0; i < names.size() && i < at_most; ++i) text += (text.empty() ? "" : ", ") + names[i];
  if (names.size() > at_most) text += ", ...";
  return text;
}

const DofStatistics* statistics_of(const Handle& handle, Dof dof) {
  for (const DofStatistics& d : handle.dofs) {
    if (d.dof == dof) return &d;
  }
  return nullptr;
}

// The physical bounds every mode keeps: radii and lengths positive, extents not negative.
bool outside_hard_bound(Dof dof, double value, std::string* bound) {
  if ((dof == Dof::R || dof == Dof::L) && !(value > 0)) {
    *bound = to_string(dof) + " > 0";
    return true;
  }
  if ((dof == Dof::Sx || dof == Dof::Sy || dof == Dof::Sz) && !(value >= 0)) {
    *bound = to_string(dof) + " >= 0";
    return true;
  }
  return false;
}

bool adjacent(const std::vector<std::vector<int>>& adjacency, int a, int b) {
  const auto& n = adjacency[static_cast<std::size_t>(a)];
  return std::binary_search(n.begin(), n.end(), b);
}

}  // namespace

std::vector<int> match_handles(const HandleModel& model, const std::string& pattern, const std::string& where) {
  std::vector<int> out;
  std::vector<std::string> names;
  for (std::size_t h = 0; h < model.handles.size(); ++h) {
    const std::string& name = model.handles[h].name;
    names.push_back(name);
    if (name == pattern || fnmatch(pattern.c_str(), name.c_str(), 0) == 0) out.push_back(static_cast<int>(h));
  }
  if (out.empty()) {
    std::vector<std::string> distinct = names;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    throw InputError(where + ": unknown handle '" + pattern + "'" + did_you_mean(pattern, distinct) +
                     "; the learned handles are " + (distinct.empty() ? "none" : list_names(distinct, 12)) +
                     " (cohandle inspect-handles RUN_DIR lists them)");
  }
  return out;
}

std::vector<int> handles_on_model(const HandleModel& model, const HandleConfiguration& configuration,
                                  const std::string& pattern, const std::vector<int>& matched) {
  const auto on_model = [&](std::size_t h) { return h < configuration.size() && !configuration[h].empty(); };
  std::vector<int> out;
  for (int h : matched) {
    if (on_model(static_cast<std::size_t>(h))) out.push_back(h);
  }
  if (!out.empty() || pattern.empty() || matched.size() != 1 ||
      model.handles[static_cast<std::size_t>(matched[0])].name != pattern) {
    return out;
  }
  for (std::size_t h = 0; h < model.handles.size(); ++h) {
    if (on_model(h) && numbered_handle_base(model.handles[h].name) == pattern) out.push_back(static_cast<int>(h));
  }
  return out;
}

std::vector<std::vector<int>> handle_adjacency(const HandleModel& model) {
  std::vector<std::vector<int>> adjacency(model.handles.size());
  const int n = static_cast<int>(model.handles.size());
  for (const ContactEdge& e : model.contacts) {
    if (!e.same_segment || e.a == e.b || e.a < 0 || e.b < 0 || e.a >= n || e.b >= n) continue;
    adjacency[static_cast<std::size_t>(e.a)].push_back(e.b);
    adjacency[static_cast<std::size_t>(e.b)].push_back(e.a);
  }
  for (auto& list : adjacency) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return adjacency;
}

ResolvedEdits resolve_edits(const HandleModel& model, const HandleConfiguration& configuration,
                            const std::string& shape_id, const std::vector<Edit>& edits, ConstraintsMode mode,
                            const std::string& where) {
  if (configuration.size() != model.handles.size()) {
    throw InputError(where + ": the configuration does not match the handle model");
  }
  const auto adjacency = handle_adjacency(model);
  // Per edit, its values (one per matched handle and DOF).
  std::vector<std::vector<ResolvedDofValue>> per_edit(edits.size());
  std::vector<std::vector<SilhouetteEdit>> per_edit_silhouettes(edits.size());
  std::vector<std::string> sibling_notes;
  for (std::size_t e = 0; e < edits.size(); ++e) {
    const Edit& edit = edits[e];
    const std::string at = where + " edit " + std::to_string(e) + " ('" + edit.handle + "')";
    if (edit.targets.empty() && !edit.silhouette) {
      throw InputError(at + ": it sets no DOF and draws no silhouette; add e.g. 'set: { r: \"+20%\" }'");
    }
    if (edit.silhouette) {
      try {
        check_silhouette(*edit.silhouette);
      } catch (const InputError& error) {
        throw InputError(at + ": silhouette: " + error.message());
      }
    }
    std::vector<int> matched = match_handles(model, edit.handle, at);
    const std::vector<int> present = handles_on_model(model, configuration, edit.handle, matched);
    if (present.empty()) {
      std::string names;
      for (int h : matched) names += (names.empty() ? "'" : ", '") + model.handles[static_cast<std::size_t>(h)].name + "'";
      throw InputError(at + ": handle " + names + " is not on model '" + shape_id +
                       "' (no surface of that model is in its cluster); edit it on a model that has it");
    }
    if (std::find(matched.begin(), matched.end(), present.front()) == matched.end()) {
      sibling_notes.push_back("edit " + std::to_string(e) + ": '" + edit.handle + "' is not on model '" + shape_id +
                              "'; its surface there is in '" + model.handles[static_cast<std::size_t>(present.front())].name +
                              "' (a cluster split from it), which the edit sets");
    }
    for (std::size_t i = 0; i < present.size(); ++i) {
      for (std::size_t j = i + 1; j < present.size(); ++j) {
        if (adjacent(adjacency, present[i], present[j])) {
          throw InputError(at + ": it matches the adjacent handles '" +
                           model.handles[static_cast<std::size_t>(present[i])].name + "' and '" +
                           model.handles[static_cast<std::size_t>(present[j])].name +
                           "'; setting both would make their shared edges ill-conditioned (YK14 §4.4); edit one of "
                           "them, or each in its own edit (the later one wins)");
        }
      }
    }
    for (int h : present) {
      const Handle& handle = model.handles[static_cast<std::size_t>(h)];
      if (edit.silhouette) per_edit_silhouettes[e].push_back({static_cast<int>(e), h, handle.name, *edit.silhouette});
      for (const DofTarget& target : edit.targets) {
        const std::string dof = to_string(target.dof);
        const DofStatistics* stats = statistics_of(handle, target.dof);
        const auto& values = configuration[static_cast<std::size_t>(h)];
        const auto current = values.find(target.dof);
        if (stats == nullptr || current == values.end()) {
          std::string has;
          for (const auto& [d, v] : values) has += (has.empty() ? "" : " ") + to_string(d);
          throw InputError(at + ": handle '" + handle.name + "' (" + to_string(handle.family) + ") has no DOF '" + dof +
                           "'" + (stats == nullptr ? "" : " on model '" + shape_id + "'") + "; its DOFs there: " + has);
        }
        const double value = resolve_dof_target(target, current->second);
        std::string bound;
        if (outside_hard_bound(target.dof, value, &bound)) {
          throw InputError(at + ": " + format_dof_target(target) + " sets " + dof + " of '" + handle.name + "' to " +
                           format_number(value) + ", outside the hard bound " + bound + "; the edit is infeasible");
        }
        const bool beyond = value < stats->range_min || value > stats->range_max;
        const std::string range = "[" + format_number(stats->range_min) + ", " + format_number(stats->range_max) + "]";
        if (mode == ConstraintsMode::On && stats->state == DofState::Fixed) {
          throw InputError(at + ": DOF '" + dof + "' of handle '" + handle.name + "' is fixed: its std " +
                           format_number(stats->std) + " over " + std::to_string(stats->count) +
                           " instances is below the threshold " + format_number(stats->threshold) +
                           " (stages.learn); with 'constraints: on' it cannot be edited. Set "
                           "stages.propagation.constraints to 'ranges' or 'off' to edit it anyway");
        }
        if (mode == ConstraintsMode::On && stats->state == DofState::Ranged && beyond) {
          throw InputError(at + ": " + format_dof_target(target) + " sets the ranged DOF '" + dof + "' of '" +
                           handle.name + "' to " + format_number(value) + ", outside its range " + range +
                           " (mean ± range_sigmas std); with 'constraints: on' it must stay inside. Set "
                           "stages.propagation.constraints to 'ranges' or 'off' to go beyond");
        }
        ResolvedDofValue r;
        r.edit = static_cast<int>(e);
        r.handle = h;
        r.handle_name = handle.name;
        r.dof = target.dof;
        r.requested = format_dof_target(target);
        r.before = current->second;
        r.value = value;
        r.beyond_range = mode != ConstraintsMode::Off && beyond;
        per_edit[e].push_back(r);
      }
    }
  }

  // YK14 §4.4: the latest edited surface overrides an earlier adjacent one. Walk from the last
  // edit back; an edit's handle that is adjacent to a handle a later edit keeps is dropped.
  ResolvedEdits out;
  out.notes = sibling_notes;
  std::set<int> kept;
  std::vector<std::vector<ResolvedDofValue>> kept_values(edits.size());
  std::vector<std::vector<SilhouetteEdit>> kept_silhouettes(edits.size());
  for (std::size_t e = edits.size(); e-- > 0;) {
    std::set<int> handles_of_edit;
    for (const ResolvedDofValue& r : per_edit[e]) handles_of_edit.insert(r.handle);
    for (const SilhouetteEdit& r : per_edit_silhouettes[e]) handles_of_edit.insert(r.handle);
    for (int h : handles_of_edit) {
      int winner = -1;
      if (kept.count(h) == 0) {
        for (int k : kept) {
          if (adjacent(adjacency, h, k)) {
            winner = k;
            break;
          }
        }
      }
      if (winner >= 0) {
        int later_edit = -1;
        for (std::size_t l = e + 1; l < edits.size() && later_edit < 0; ++l) {
          for (const ResolvedDofValue& r : kept_values[l]) {
            if (r.handle == winner) later_edit = static_cast<int>(l);
          }
          for (const SilhouetteEdit& r : kept_silhouettes[l]) {
            if (r.handle == winner && later_edit < 0) later_edit = static_cast<int>(l);
          }
        }
        out.notes.push_back("edit " + std::to_string(e) + " on '" + model.handles[static_cast<std::size_t>(h)].name +
                            "' is overridden by edit " + std::to_string(later_edit) + " on '" +
                            model.handles[static_cast<std::size_t>(winner)].name +
                            "': the two handles are adjacent, and constraining both would make their shared edges "
                            "ill-conditioned (YK14 §4.4); the later edit wins");
        continue;
      }
      for (const ResolvedDofValue& r : per_edit[e]) {
        if (r.handle == h) kept_values[e].push_back(r);
      }
      for (const SilhouetteEdit& r : per_edit_silhouettes[e]) {
        if (r.handle == h) kept_silhouettes[e].push_back(r);
      }
    }
    for (const ResolvedDofValue& r : kept_values[e]) kept.insert(r.handle);
    for (const SilhouetteEdit& r : kept_silhouettes[e]) kept.insert(r.handle);
  }

  // Two edits that keep the same DOF must agree.
  for (std::size_t e = 0; e < edits.size(); ++e) {
    for (const SilhouetteEdit& r : kept_silhouettes[e]) {
      out.silhouettes.push_back(r);
      if (std::find(out.user_handles.begin(), out.user_handles.end(), r.handle) == out.user_handles.end()) {
        out.user_handles.push_back(r.handle);
      }
    }
    for (const ResolvedDofValue& r : kept_values[e]) {
      bool duplicate = false;
      for (const ResolvedDofValue& earlier : out.values) {
        if (earlier.handle != r.handle || earlier.dof != r.dof) continue;
        const double tolerance = 1e-12 * std::max(1.0, std::abs(r.value));
        if (std::abs(earlier.value - r.value) > tolerance) {
          throw InputError(where + ": edits " + std::to_string(earlier.edit) + " and " + std::to_string(r.edit) +
                           " set " + to_string(r.dof) + " of '" + r.handle_name + "' to different values (" +
                           format_number(earlier.value) + " and " + format_number(r.value) +
                           "); the combination is infeasible. Keep one of them");
        }
        duplicate = true;
      }
      if (duplicate) continue;
      out.values.push_back(r);
      if (std::find(out.user_handles.begin(), out.user_handles.end(), r.handle) == out.user_handles.end()) {
        out.user_handles.push_back(r.handle);
      }
      if (r.beyond_range) {
        const DofStatistics* stats = statistics_of(model.handles[static_cast<std::size_t>(r.handle)], r.dof);
        out.notes.push_back("edit " + std::to_string(r.edit) + " sets " + to_string(r.dof) + " of '" + r.handle_name +
                            "' to " + format_number(r.value) + ", beyond its range [" + format_number(stats->range_min) +
                            ", " + format_number(stats->range_max) + "] (mean ± range_sigmas std of the collection)");
      }
    }
  }
  return out;
}

}  // namespace cohandle
