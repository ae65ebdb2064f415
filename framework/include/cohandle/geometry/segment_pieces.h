#pragma once
// segment_pieces: a segment's faces split into its substantial connected pieces, so that an
// abstractor can give each piece a primitive of its own (a car body made of a lower body and a
// cabin, two separate closed meshes under one label).
#include <vector>

#include "cohandle/export.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

/// The connected components of `faces` (indices into F, each naming three rows of V): two faces
/// are connected when they share a vertex index or a vertex position (exactly equal
/// coordinates, so that meshes with split vertices along creases stay one piece). Components with
/// at least `min_area_share` (in (0, 1]) of the faces' total area are pieces; every smaller
/// component joins the piece whose area-weighted centroid is nearest its own (ties to the larger
/// piece). Returns the pieces' face lists, each in increasing face order, larger area first (ties
/// by lowest face). When no component reaches the share, or the faces have no area, the result is
/// one piece holding every face. Throws std::invalid_argument for min_area_share outside (0, 1] or
/// empty `faces`. The caller checks the indices.
COHANDLE_EXPORT std::vector<std::vector<int>> segment_pieces(const MatrixX3d& V, const MatrixX3i& F,
                                                             const std::vector<int>& faces, double min_area_share);

}  // namespace cohandle
