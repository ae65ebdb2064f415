#pragma once
// The generator's ground-truth surface behind each abstraction surface.
#include <map>
#include <vector>

#include "cohandle/export.h"
#include "cohandle/model/abstraction.h"
#include "cohandle/model/clustering.h"
#include "cohandle/model/collection.h"
#include "cohandle/model/handle_model.h"

namespace cohandle {

/// The ground-truth surface id (index into GroundTruth::surface_names) of every entry of `refs`:
/// the most common truth id among the original faces the surface accounts for
/// (`Surface::support_faces`), each face weighted by its area; ties go to the lower id. -1 for a
/// surface without support faces. `abstractions` has one entry per shape of `collection`.
/// Throws InputError when the collection has no truth, a reference names no surface, or a
/// support face has no truth id.
COHANDLE_EXPORT std::vector<int> surface_truth_ids(const Collection& collection,
                                                   const std::vector<Abstraction>& abstractions,
                                                   const std::vector<SurfaceRef>& refs);

/// The class each surface is scored against in `cluster.accuracy` (docs/clustering.md, "Ground
/// truth"): (truth id, the surface's orientation tag), numbered in order of first appearance, so
/// that a box whose faces each take a share of one curved generator surface makes one class per
/// face orientation. -1 (left out) when the surface has no support faces or its label is a coin
/// toss: the runner-up truth id holds within `margin` (a fraction of the support area) of the
/// leader's area, e.g. the thin leading edge of a wing box, half upper and half lower skin.
COHANDLE_EXPORT std::vector<int> surface_truth_classes(const Collection& collection,
                                                       const std::vector<Abstraction>& abstractions,
                                                       const std::vector<SurfaceRef>& refs, double margin = 0.1);

/// The DOFs of ground-truth surface `surface` measured on its own faces of `mesh` (those whose
/// `face_surface` entry is `surface`), in the mesh's frame: t the centre of their vertices'
/// bounding box, s that box's spans, and r and l those of the cylinder the surface's side lies on
/// (its axis the direction its face normals are all perpendicular to, its radius a least-squares
/// circle through the side's vertices, so an arch gives its circle's radius, its length the
/// extent along the axis). No angles. Empty when the surface has fewer than 3 vertices. Throws
/// InputError when `face_surface` does not have one entry per face.
COHANDLE_EXPORT std::map<Dof, double> truth_surface_dofs(const Mesh& mesh, const std::vector<int>& face_surface,
                                                         int surface);

}  // namespace cohandle
