#pragma once
// From the handles an edit moves to the targets a deformer receives.
#include <map>
#include <vector>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/edit.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/stages/deformer.h"

namespace cohandle {

/// One handle's change on the edited model: its per-model DOF values (HandleInstance values
/// averaged over the model's instances, as the statistics are) before and after.
struct HandleMotion {
  int handle = -1;  ///< index into HandleModel::handles
  HandleRole role = HandleRole::SystemSet;
  std::map<Dof, double> before;
  std::map<Dof, double> after;
  /// Free-form edits of the handle's surface, applied in order after the DOF change.
  std::vector<Silhouette> silhouettes;
};

/// The deformer's targets for shape `shape` (index into the collection) of `model`: one
/// SurfaceTarget per instance of every moved or anchored handle on that shape, in `motions` order
/// (so a later motion wins on shared vertices). Each instance moves by its handle's change:
/// translations and angles by after − before, spans, r and l by after / before, applied to the
/// instance's own values, through handle_transform on the instance's surface in `abstraction`
/// (the abstraction the instances index: the co-constrained one) with HandleModel::shape_scale.
/// Untouched handles give identity targets (held in place); an anchored handle's pose DOFs do
/// not change (the propagation holds them), so its target moves it only by its size changes.
/// A motion with silhouettes (free-form edits) gives its targets explicit vertex_targets: every
/// volume vertex of the instance's surface goes where apply_silhouette sends it, the silhouettes
/// applied one after the other to the surface moved by the DOF change. Throws InputError
/// for a handle index out of range, a shape outside the model, an instance naming a segment or
/// surface `abstraction` does not have, or a silhouette apply_silhouette rejects (the message
/// names the handle).
COHANDLE_EXPORT DeformRequest deform_request(const HandleModel& model, int shape, const Abstraction& abstraction,
                                             const std::vector<HandleMotion>& motions);

}  // namespace cohandle
