#pragma once
// resolve_edits: a task's edits against one model's configuration -> the user's DOF values
// (YK14 §4.3 DOF constraints, §4.4 "the latest edited surface overrides the first").
#include <string>
#include <vector>

#include "cohandle/model/edit.h"
#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/propagation_options.h"

namespace cohandle {

/// The handles whose Handle::name matches `pattern` (exact name, or a glob with `*`, `?`,
/// `[...]`), in handle order. Throws InputError "unknown handle" with "did you mean" and the
/// first names when none matches; `where` prefixes the message (e.g. "tasks[0] edit 1").
COHANDLE_EXPORT std::vector<int> match_handles(const HandleModel& model, const std::string& pattern,
                                               const std::string& where);

/// Of the handles `matched` (match_handles of `pattern`), those on the model `configuration`
/// describes. When none is and `pattern` names one handle exactly, its numbered siblings
/// "<pattern>#k" on the model instead: the clusterer split that part's surface into several
/// clusters, and the model's surface is in another one (docs/learning.md, handle names).
COHANDLE_EXPORT std::vector<int> handles_on_model(const HandleModel& model, const HandleConfiguration& configuration,
                                                  const std::string& pattern, const std::vector<int>& matched);

/// Two handles are adjacent when a contact edge with `same_segment` joins them: they share
/// volume edges in a segment, and constraining both independently makes those edges
/// ill-conditioned (YK14 §4.4; the per-segment contact graphs of Fig. 10a). Per handle, its
/// neighbours in increasing order.
COHANDLE_EXPORT std::vector<std::vector<int>> handle_adjacency(const HandleModel& model);

struct ResolvedEdits {
  std::vector<ResolvedDofValue> values;  ///< the values that stand, in edit order
  std::vector<int> user_handles;         ///< distinct handles with values or silhouettes, in order of their first
  std::vector<SilhouetteEdit> silhouettes;  ///< free-form edits that stand, one per matched handle, in edit order
  std::vector<std::string> notes;        ///< overridden edits, values beyond range
};

/// Resolves `edits` (all on the model of `configuration`) in order. Relative and offset values
/// are taken from the configuration before the task. A glob sets every matching handle present
/// on the model. When a later edit sets a handle adjacent to one set by an earlier edit, the
/// later one wins: the earlier handle's values are dropped and a note says so. An edit's
/// silhouette (a free-form edit) makes every matched handle present on the model user-edited
/// (its DOFs are held at their current values unless the edit also sets them) and is subject to
/// the same later-wins rule.
/// Throws InputError, its message starting with `where`, for: an unknown handle (did you
/// mean), a handle absent from the model, a DOF the handle does not have (naming those it
/// has), a fixed DOF in `on` mode (naming the handle, the DOF, its std, count and threshold), a
/// ranged DOF set outside its range in `on` mode, a value outside a hard bound (r, l > 0;
/// sx, sy, sz >= 0), one edit matching two adjacent handles, and two edits setting the same DOF
/// to different values, an edit with neither values nor a silhouette, and a silhouette
/// check_silhouette rejects.
COHANDLE_EXPORT ResolvedEdits resolve_edits(const HandleModel& model, const HandleConfiguration& configuration,
                                            const std::string& shape_id, const std::vector<Edit>& edits,
                                            ConstraintsMode mode, const std::string& where);

}  // namespace cohandle
