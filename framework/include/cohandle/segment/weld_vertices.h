#pragma once
// weld_vertices: treats vertices at (nearly) the same position as one vertex.
//
// OBJ files often split a vertex wherever its normal or texture coordinate changes; the
// positions then repeat and a face graph built on indices falls apart at every such seam.
#include <vector>

#include "cohandle/model/mesh.h"

namespace cohandle {

/// For each of the #V vertices of `V` (#V x 3), the index of the vertex it is welded to: the
/// smallest index among the earlier vertices within `tolerance` (absolute, same unit as `V`;
/// 0 welds exact duplicates only), or its own index. Deterministic; not transitive beyond one
/// hop (a chain of vertices each within tolerance of the next may weld to two representatives).
/// Precondition: tolerance >= 0 and finite.
COHANDLE_EXPORT std::vector<int> weld_vertices(const MatrixX3d& V, double tolerance);

/// The length of the axis-aligned bounding-box diagonal of `V` (0 for no vertices).
COHANDLE_EXPORT double bounding_box_diagonal(const MatrixX3d& V);

}  // namespace cohandle
