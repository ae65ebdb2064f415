#pragma once
// symmetry_figures: whether a deformation keeps a symmetric model symmetric (the plausibility
// figure deform.symmetry_change, docs/applications.md).
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/model/mesh.h"

namespace cohandle {

/// How far the segment pairs that the segmentation found mirrored into each other (left and
/// right wheels) are from mirror images under the reflection x -> -x of the normalised frame
/// (bounding box centred, diagonal 1), with the vertex positions `V` of `mesh` (the model's
/// rest or deformed vertices, normalised frame). Per pair (a, b) with faces on the model: the
/// larger of the distance between b's vertex centroid and a's mirrored centroid and the largest
/// difference of their bounding-box extents along x, y, z. A segment in no pair whose vertex
/// centroid and bounding-box centre lie within 0.005 of the plane x = 0 on the rest mesh
/// (`mesh.V`: a scooter's wheel, a car's body) is its own mirror image: its error is how far its
/// centroid or box centre is from the plane with `V`. Returns the largest over pairs and such
/// segments, 0 when there is neither; units: the normalised frame (fractions of the
/// bounding-box diagonal). Throws
/// InputError when `face_segment` does not have one entry per face or V one row per vertex.
COHANDLE_EXPORT double symmetry_error(const Mesh& mesh, const std::vector<int>& face_segment,
                                      const std::vector<std::pair<int, int>>& symmetric_pairs, const MatrixX3d& V);

/// Adds symmetry_error_before (rest vertices), symmetry_error_after (`deformed`) and
/// symmetry_change (after − before) to `figures` and returns symmetry_change.
COHANDLE_EXPORT double add_symmetry_figures(const Mesh& rest, const std::vector<int>& face_segment,
                                            const std::vector<std::pair<int, int>>& symmetric_pairs,
                                            const MatrixX3d& deformed, nlohmann::json& figures);

}  // namespace cohandle
