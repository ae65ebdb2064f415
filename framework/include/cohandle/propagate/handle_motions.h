#pragma once
// handle_motions: an edit plan's constrained handles as the motions a deformer takes
// (cohandle/deform/deform_request.h).
#include <vector>

#include "cohandle/deform/deform_request.h"
#include "cohandle/model/edit.h"

namespace cohandle {

/// One HandleMotion per user-edited, anchored and system-set handle of `plan` (untouched handles
/// are left out: the deformation moves them freely with their segments), with the plan's DOF
/// values before and after. Order: system-set, then anchored, then user-edited handles in the
/// order of the user's values, so that on shared vertices (deform_request: a later motion wins)
/// the user's edits win. A user-edited handle's motion carries the plan's silhouettes of that
/// handle (free-form edits), in edit order. Throws InputError for a DOF name that is not one.
COHANDLE_EXPORT std::vector<HandleMotion> handle_motions(const EditPlan& plan);

}  // namespace cohandle
