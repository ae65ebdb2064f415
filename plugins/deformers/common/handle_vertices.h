#pragma once
// handle_vertices: which vertices of a shape's original mesh a handle surface of its abstraction
// moves, and where a DeformRequest sends them. Shared by the deformer plugins that work on the
// original mesh (arap, influence); private to them.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/model/shape.h"
#include "cohandle/stages/deformer.h"

namespace cohandle::deform {

/// A shape's original mesh with, per abstraction segment, its vertices and the vertices each of
/// its surfaces accounts for. Built once per shape (Deformer::prepare).
struct HandleIndex {
  std::string shape_id;
  Mesh mesh;                 ///< the original mesh, normalised frame
  Abstraction abstraction;   ///< copied: the session keeps no pointer to the caller's data
  /// Per abstraction segment (index into abstraction.segments): the original vertices of the
  /// faces of its segment, increasing.
  std::vector<std::vector<int>> segment_vertices;
  /// [segment][surface]: the original vertices that surface moves, increasing (see index_handles).
  std::vector<std::vector<std::vector<int>>> surface_vertices;
  double match_distance = 0.0;
};

/// Builds the index. A surface moves the original vertices of its segment that are within
/// `match_distance` (normalised-frame units; the shape's bounding box diagonal is 1) of its
/// faces of the segment's volume, among the candidates: the vertices of the surface's
/// support_faces (original faces for which it is the nearest surface of the segment), or, when it
/// lists none, the segment's vertices whose nearest surface of the segment is this one.
/// Throws InputError (naming shape and segment) for a segmentation whose size does not match the
/// mesh, a segment index out of range, a volume face or support face out of range, or an empty
/// mesh.
HandleIndex index_handles(const Shape& shape, const ShapeSegmentation& segmentation,
                          const std::vector<std::string>& segment_names, const Abstraction& abstraction,
                          double match_distance, int threads);

/// Throws InputError for a target naming a missing segment or surface, a vertex target naming a
/// missing volume vertex, or a non-finite transform or vertex target; the message names the
/// target by its position in the request.
void check_request(const HandleIndex& index, const DeformRequest& request);

/// Where the request sends one original vertex.
struct VertexConstraint {
  int vertex = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  int target = -1;  ///< index into DeformRequest::targets of the target that decided it
};

/// The constrained vertices of a (checked) request, ordered by vertex, one entry per vertex: the
/// matched vertices of every target go to target_position(x). Of several
/// targets naming one vertex the last in the request wins (DeformRequest's rule).
std::vector<VertexConstraint> constrain_vertices(const HandleIndex& index, const DeformRequest& request);

/// Whether a target moves its surface by its transform: every role but Untouched (which a
/// propagation does not send). An anchor's transform keeps its pose and carries its size change.
inline bool moves(const SurfaceTarget& target) { return target.role != HandleRole::Untouched; }

/// The position `p` takes under a target's own rule: transform(p); when the target has
/// vertex_targets, p moves by the displacement at its nearest point on the surface's nearest
/// volume triangle, interpolated barycentrically from the triangle's corners (a corner with an
/// explicit target moves to it, the others by the transform), as the fem deformer treats the
/// points of a targeted triangle. Explicit targets of volume vertices off the surface do not
/// act here. Untouched targets: p.
Eigen::Vector3d target_position(const HandleIndex& index, const SurfaceTarget& target, const Eigen::Vector3d& p);

/// Distance from p to the nearest of the listed faces of `volume` (infinity for none).
double distance_to_faces(const Mesh& volume, const std::vector<int>& faces, const Eigen::Vector3d& p);

/// Distance from p to the triangle (a, b, c) (any shape, degenerate too).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);

}  // namespace cohandle::deform
