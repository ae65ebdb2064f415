#pragma once
// Which handles the system sets: anchors and BFS over the contact graph (YK14 §4.4, Fig. 10),
// and the largest non-adjacent subset of Eq. 6.
#include <string>
#include <vector>

#include "cohandle/model/edit.h"
#include "cohandle/propagate/handle_configuration.h"

namespace cohandle {

struct RoleSelection {
  std::vector<HandleRole> roles;     ///< per handle; handles absent from the model are Untouched
  std::vector<std::string> reasons;  ///< per handle, why it has its role
  std::vector<std::string> notes;    ///< anchors that could not be held, random segment entries
};

/// YK14 §4.4 constraint propagation. `user_handles` are UserEdited; the anchor
/// (HandleModel::anchors) of each is Anchored unless it is edited, absent from the model or
/// adjacent to an edited handle (then a note says so). From the edited and anchored handles a
/// breadth-first search over handle_adjacency (neighbours in index order) visits the model's
/// handles; a visited handle becomes SystemSet when none of its neighbours is constrained
/// (user, anchor or system), else it stays Untouched, so no two constrained handles are
/// adjacent. Handles the search has not reached are then entered one at a time, each entry
/// searched the same way:
/// - `correlated_entry` (default): the unvisited handle with the strongest learned conditional
///   (largest |ρ|) to a user-edited handle, else to another constrained handle, is entered first,
///   so that what the edit is coupled to is constrained before unrelated neighbours can block it
///   (a mirrored wheel's radius before the housing next to it);
/// - otherwise, or when no unvisited handle has a conditional to a constrained one: a segment of
///   the model (HandleInstance::segment on `shape`) with no handle visited yet is entered from a
///   random handle of it (YK14 §4.4), drawn with a std::mt19937_64 seeded by `seed`, so the same
///   seed gives the same roles.
COHANDLE_EXPORT RoleSelection select_edit_roles(const HandleModel& model, const HandleConfiguration& configuration,
                                                int shape, const std::vector<int>& user_handles,
                                                unsigned long long seed, bool correlated_entry = true);

/// YK14 Eq. 6: a large set of handles present on the model, no two adjacent, containing
/// `required` (which must not be adjacent to each other). Greedy maximum-independent-set
/// heuristic: after the required handles, repeatedly the present handle with the fewest
/// remaining neighbours (ties: lower index) joins and its neighbours leave. Deterministic.
/// In handle order.
COHANDLE_EXPORT std::vector<int> largest_non_adjacent_subset(const HandleModel& model,
                                                             const HandleConfiguration& configuration,
                                                             const std::vector<int>& required);

}  // namespace cohandle
