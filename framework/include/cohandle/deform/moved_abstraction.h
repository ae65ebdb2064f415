#pragma once
// The handles where an edit puts them: an abstraction's volumes moved by a deform request.
#include "cohandle/model/abstraction.h"
#include "cohandle/stages/deformer.h"

namespace cohandle {

/// `abstraction` with each target of `request` applied to the volume vertices of its surface's
/// faces: a vertex listed in the target's `vertex_targets` goes to that point, the others by
/// `transform`. Targets are applied in order, so a vertex on several targeted surfaces takes the
/// last one's motion, as DeformRequest says a deformer does. Vertices of untargeted surfaces do not
/// move. Positions stay in the frame of the abstraction (the shape's normalised frame). Throws
/// InputError for a target whose segment, surface, face or vertex index is out of range.
COHANDLE_EXPORT Abstraction moved_abstraction(const Abstraction& abstraction, const DeformRequest& request);

}  // namespace cohandle
