// Anchors and BFS selection of system-set handles (YK14 §4.4, Fig. 10); the non-adjacent subset of Eq. 6.
#include "cohandle/propagate/select_handles.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <random>
#include <set>

#include "cohandle/error.h"
#include "cohandle/propagate/resolve_edits.h"

namespace cohandle {

namespace {

const std::string& name_of(const HandleModel& model, int h) { return model.handles[static_cast<std::size_t>(h)].name; }

}  // namespace

RoleSelection select_edit_roles(const HandleModel& model, const HandleConfiguration& configuration, int shape,
                                const std::vector<int>& user_handles, unsigned long long seed,
                                bool correlated_entry) {
  const std::size_t n = model.handles.size();
  if (configuration.size() != n) throw InputError("select handles: the configuration does not match the handle model");
  const auto adjacency = handle_adjacency(model);
  RoleSelection out;
  out.roles.assign(n, HandleRole::Untouched);
  out.reasons.assign(n, "not on the model");
  std::vector<bool> present(n), constrained(n, false), visited(n, false);
  for (std::size_t h = 0; h < n; ++h) {
    present[h] = !configuration[h].empty();
    if (present[h]) out.reasons[h] = "not reached by the search";
  }
  auto next_to_constrained = [&](int h, int* which) {
    for (int k : adjacency[static_cast<std::size_t>(h)]) {
      if (constrained[static_cast<std::size_t>(k)]) {
        *which = k;
        return true;
      }
    }
    return false;
  };
  std::deque<int> queue;
  auto constrain = [&](int h, HandleRole role, const std::string& reason) {
    out.roles[static_cast<std::size_t>(h)] = role;
    out.reasons[static_cast<std::size_t>(h)] = reason;
    constrained[static_cast<std::size_t>(h)] = true;
    visited[static_cast<std::size_t>(h)] = true;
    queue.push_back(h);
  };

  for (int h : user_handles) {
    if (h < 0 || static_cast<std::size_t>(h) >= n || !present[static_cast<std::size_t>(h)]) {
      throw InputError("select handles: edited handle " + std::to_string(h) + " is not on the model");
    }
    constrain(h, HandleRole::UserEdited, "set by the user");
  }
  // YK14 §4.4 handle anchoring: the anchor of each edited handle is held fixed.
  for (int h : user_handles) {
    const int a = static_cast<std::size_t>(h) < model.anchors.size() ? model.anchors[static_cast<std::size_t>(h)] : -1;
    if (a < 0 || static_cast<std::size_t>(a) >= n) {
      out.notes.push_back("'" + name_of(model, h) + "' has no anchor");
      continue;
    }
    const HandleRole role = out.roles[static_cast<std::size_t>(a)];
    if (role == HandleRole::UserEdited || role == HandleRole::Anchored) continue;
    if (!present[static_cast<std::size_t>(a)]) {
      out.notes.push_back("the anchor '" + name_of(model, a) + "' of '" + name_of(model, h) + "' is not on the model");
      continue;
    }
    int neighbour = -1;
    if (next_to_constrained(a, &neighbour)) {
      out.notes.push_back("the anchor '" + name_of(model, a) + "' of '" + name_of(model, h) +
                          "' is not held: it is adjacent to the constrained '" + name_of(model, neighbour) + "'");
      continue;
    }
    const bool pair = model.handles[static_cast<std::size_t>(h)].symmetric_pair == a;
    constrain(a, HandleRole::Anchored,
              "anchor of '" + name_of(model, h) + "' (" + (pair ? "its symmetric pair" : "the handle farthest in [g, n]") + ")");
  }

  // A visited handle is system-set for `reason` unless a neighbour is constrained; the search
  // goes on through it either way.
  auto visit = [&](int h, const std::string& reason) {
    const auto hs = static_cast<std::size_t>(h);
    visited[hs] = true;
    int neighbour = -1;
    if (next_to_constrained(h, &neighbour)) {
      out.reasons[hs] = "adjacent to the constrained '" + name_of(model, neighbour) + "'";
    } else {
      out.roles[hs] = HandleRole::SystemSet;
      out.reasons[hs] = reason;
      constrained[hs] = true;
    }
    queue.push_back(h);
  };
  auto search = [&]() {
    while (!queue.empty()) {
      const int h = queue.front();
      queue.pop_front();
      for (int k : adjacency[static_cast<std::size_t>(h)]) {
        const auto ks = static_cast<std::size_t>(k);
        if (!present[ks] || visited[ks]) continue;
        visit(k, "chosen by the breadth-first search from '" + name_of(model, h) + "'");
      }
    }
  };
  search();

  // Handles coupled to the constrained ones are entered first, strongest conditional first.
  auto enter = [&](int h, const std::string& reason) {
    visit(h, reason);
    search();
  };
  auto enter_correlated = [&]() {
    while (correlated_entry) {
      // (tier, |ρ|): tier 2 for a conditional to a user-edited handle, 1 to another constrained one.
      int best = -1, best_other = -1, best_tier = 0;
      double best_rho = 0.0;
      for (const Conditional& c : model.conditionals) {
        const double rho = std::abs(c.correlation);
        if (!(rho > 0)) continue;
        for (const auto& [open, other] : {std::pair{c.dependent_handle, c.source_handle}, std::pair{c.source_handle, c.dependent_handle}}) {
          if (open < 0 || other < 0 || static_cast<std::size_t>(open) >= n || static_cast<std::size_t>(other) >= n) continue;
          const auto os = static_cast<std::size_t>(open);
          if (!present[os] || visited[os] || !constrained[static_cast<std::size_t>(other)]) continue;
          const int tier = out.roles[static_cast<std::size_t>(other)] == HandleRole::UserEdited ? 2 : 1;
          if (tier > best_tier || (tier == best_tier && (rho > best_rho || (rho == best_rho && open < best)))) {
            best = open;
            best_other = other;
            best_tier = tier;
            best_rho = rho;
          }
        }
      }
      if (best < 0) break;
      char rho_text[32];
      std::snprintf(rho_text, sizeof rho_text, "%.3f", best_rho);
      enter(best, std::string("entered for its conditional with the constrained '") + name_of(model, best_other) +
                      "' (|rho| " + rho_text + ")");
    }
  };
  enter_correlated();

  // Segments of this model not reached yet are entered from a random handle (YK14 §4.4).
  std::map<int, std::vector<int>> segment_handles;
  for (std::size_t h = 0; h < n; ++h) {
    if (!present[h]) continue;
    for (const HandleInstance& inst : model.handles[h].instances) {
      if (inst.shape == shape) segment_handles[inst.segment].push_back(static_cast<int>(h));
    }
  }
  std::mt19937_64 rng(seed);
  for (auto& [segment, handles] : segment_handles) {
    std::sort(handles.begin(), handles.end());
    handles.erase(std::unique(handles.begin(), handles.end()), handles.end());
    while (true) {
      std::vector<int> open;
      for (int h : handles) {
        if (!visited[static_cast<std::size_t>(h)]) open.push_back(h);
      }
      if (open.empty()) break;
      // rng() % size rather than a distribution: its values are fixed by the standard.
      const int h = open[static_cast<std::size_t>(rng() % open.size())];
      out.notes.push_back("segment " + std::to_string(segment) + " entered from '" + name_of(model, h) + "' (random, seed " +
                          std::to_string(seed) + ")");
      enter(h, "random entry of segment " + std::to_string(segment) + ", which had no edited handle");
      enter_correlated();  // what is coupled to the entered handle comes next
    }
  }
  return out;
}

std::vector<int> largest_non_adjacent_subset(const HandleModel& model, const HandleConfiguration& configuration,
                                             const std::vector<int>& required) {
  const std::size_t n = model.handles.size();
  if (configuration.size() != n) throw InputError("non-adjacent subset: the configuration does not match the handle model");
  const auto adjacency = handle_adjacency(model);
  std::vector<bool> open(n), chosen(n, false);
  for (std::size_t h = 0; h < n; ++h) open[h] = !configuration[h].empty();
  auto take = [&](int h) {
    chosen[static_cast<std::size_t>(h)] = true;
    open[static_cast<std::size_t>(h)] = false;
    for (int k : adjacency[static_cast<std::size_t>(h)]) open[static_cast<std::size_t>(k)] = false;
  };
  for (int h : required) {
    if (h < 0 || static_cast<std::size_t>(h) >= n || configuration[static_cast<std::size_t>(h)].empty()) {
      throw InputError("non-adjacent subset: required handle " + std::to_string(h) + " is not on the model");
    }
    for (int k : adjacency[static_cast<std::size_t>(h)]) {
      if (chosen[static_cast<std::size_t>(k)]) {
        throw InputError("non-adjacent subset: the required handles '" + name_of(model, h) + "' and '" +
                         name_of(model, k) + "' are adjacent");
      }
    }
    take(h);
  }
  // Greedy minimum-degree heuristic for a maximum independent set.
  while (true) {
    int best = -1;
    std::size_t best_degree = 0;
    for (std::size_t h = 0; h < n; ++h) {
      if (!open[h]) continue;
      std::size_t degree = 0;
      for (int k : adjacency[h]) degree += open[static_cast<std::size_t>(k)] ? 1 : 0;
      if (best < 0 || degree < best_degree) {
        best = static_cast<int>(h);
        best_degree = degree;
      }
    }
    if (best < 0) break;
    take(best);
  }
  std::vector<int> out;
  for (std::size_t h = 0; h < n; ++h) {
    if (chosen[h]) out.push_back(static_cast<int>(h));
  }
  return out;
}

}  // namespace cohandle
