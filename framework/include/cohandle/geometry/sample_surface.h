#pragma once
// sample_surface: uniform, area-weighted random points on a set of triangles.
#include <cstdint>
#include <vector>

#include "cohandle/model/mesh.h"

namespace cohandle {

struct SurfaceSamples {
  MatrixX3d points;        ///< #S x 3 positions
  MatrixX3d normals;       ///< #S x 3 unit normals of the triangle each point lies on
  std::vector<int> faces;  ///< #S index into the mesh's faces of the triangle each point lies on
};

/// Draws `count` points uniformly by area on the triangles `faces` of (V, F) (each row index
/// into F; may repeat a face, which then counts twice). Triangles with zero area are never
/// picked. The stream is std::mt19937_64 seeded with `seed`, turned into doubles by our own
/// transform, so the same inputs give the same bits with every standard library.
///
/// V: #V x 3, F: #F x 3 counter-clockwise seen from outside (the normals follow it).
/// Throws std::invalid_argument when `count` < 1, a face or vertex index is out of range, or
/// the faces have no area in total.
COHANDLE_EXPORT SurfaceSamples sample_surface(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces,
                                              int count, std::uint64_t seed);

/// Total area of the triangles `faces` of (V, F). Throws std::invalid_argument for an index
/// out of range.
COHANDLE_EXPORT double faces_area(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces);

}  // namespace cohandle
