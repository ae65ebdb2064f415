#pragma once
// primitive_mesh: closed triangle meshes of fitted primitives, split into parts (the surfaces
// a primitive's boundary is made of).
//
// Parts: a box has 6, part 2i is the face whose outward normal is +axes.col(i) and 2i+1 the
// face with -axes.col(i); a cylinder has 3, 0 the cap at center + length/2 · axis, 1 the cap at
// center - length/2 · axis, 2 the radial (side) surface; a sphere has 1.
//
// Every mesh is a closed, consistently oriented 2-manifold, counter-clockwise seen from
// outside (positive signed volume), without degenerate or repeated triangles: valid TetGen
// input.
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"
#include "cohandle/geometry/fit_primitives.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

struct PrimitiveMesh {
  Mesh mesh;                   ///< labels empty
  std::vector<int> face_part;  ///< #F part of each triangle (see the file comment)
};

/// 8 vertices, 12 triangles. Precondition: positive half extents, axes a rotation.
COHANDLE_EXPORT PrimitiveMesh box_mesh(const OrientedBox& box);
/// `segments` (>= 3) vertices around each rim; caps are fans around a centre vertex:
/// 2 * segments + 2 vertices, 4 * segments triangles. Throws std::invalid_argument for
/// segments < 3.
COHANDLE_EXPORT PrimitiveMesh cylinder_mesh(const Cylinder& cylinder, int segments);
/// Icosphere: the icosahedron with every triangle split in four `subdivisions` times (0..7),
/// 20 * 4^subdivisions triangles. Throws std::invalid_argument out of range.
COHANDLE_EXPORT PrimitiveMesh sphere_mesh(const Sphere& sphere, int subdivisions);
/// The mesh of `primitive` (its kind's function above).
COHANDLE_EXPORT PrimitiveMesh primitive_mesh(const Primitive& primitive, int cylinder_segments, int sphere_subdivisions);

/// Number of parts of a kind: 6, 3 or 1.
COHANDLE_EXPORT int primitive_part_count(PrimitiveKind kind);
/// The part of the primitive's surface nearest to `p` (the exact surface, not its mesh); ties
/// go to the lower part.
COHANDLE_EXPORT int nearest_primitive_part(const Primitive& primitive, const Eigen::Vector3d& p);
/// Outward unit normal of a planar part (box faces, cylinder caps). Throws
/// std::invalid_argument for a part that is not planar or out of range.
COHANDLE_EXPORT Eigen::Vector3d primitive_part_normal(const Primitive& primitive, int part);

}  // namespace cohandle
