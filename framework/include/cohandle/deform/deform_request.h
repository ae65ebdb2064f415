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
};

/// The deformer's targets for shape `shape` (index into the collection) of `model`: one
/// SurfaceTarget per instance of every moved or anchored handle on that shape, in `motions` order
/// (so a later motion wins on shared vertices). Each instance moves by its handle's change:
/// translations and angles by after − before, spans, r and l by after / before, applied to the
/// instance's own values, through handle_transform on the instance's surface in `abstraction`
/// (the abstraction the instances index: the co-constrained one) with HandleModel::shape_scale.
/// Untouched handles give identity targets (held in place); an anchored handle's pose DOFs do
/// not change (the propagation holds them), so its target moves it only by its size changes. Throws InputError
/// for a handle index out of range, a shape outside the model, or an instance naming a segment or
/// surface `abstraction` does not have.
COHANDLE_EXPORT DeformRequest deform_request(const HandleModel& model, int shape, const Abstraction& abstraction,
                                             const std::vector<HandleMotion>& motions);

}  // namespace cohandle
