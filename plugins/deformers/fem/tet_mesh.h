#pragma once
// tet_mesh: a quality tetrahedral mesh of one closed abstraction volume (TetGen 1.5, Si 2015;
// YK14 §5 "Meshing").
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/model/mesh.h"

namespace cohandle::fem {

using TetMatrix = Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>;

struct TetMeshOptions {
  /// TetGen -q: largest radius-edge ratio of a tetrahedron; >= 1.2 (TetGen's default is 2.0).
  double quality_ratio = 2.0;
  /// TetGen -a: largest tetrahedron volume, as a fraction of the volume being meshed; in (0, 1].
  double max_tet_volume = 0.002;
  /// TetGen -Y: keep the volume's triangles unsplit (no Steiner points on the boundary).
  bool keep_boundary = false;
};

struct TetMesh {
  /// #N x 3 vertices; rows [0, #volume.V) are the volume's vertices in their order (TetGen keeps
  /// its input points first), the rest are Steiner points.
  MatrixX3d V;
  TetMatrix T;  ///< #T x 4, every tetrahedron with positive signed volume
  /// Per vertex, the faces of the volume it lies on (empty for interior vertices); a vertex on an
  /// edge or corner of the volume lies on several.
  std::vector<std::vector<int>> boundary_faces;
};

/// Tetrahedralises `volume` (closed, outward oriented; check_closed_volume passes) with TetGen's
/// switches "pzQ" + q<ratio> + a<volume> (+ Y). `where` names the shape and segment for
/// messages. Throws InputError naming `where` when the volume is not a valid closed volume, when
/// two of its triangles intersect (CGAL's test; TetGen would crash on it) or when TetGen refuses it. TetGen 1.5 may free memory twice on
/// its error path, so its input and output objects are deliberately leaked when it fails.
TetMesh tetrahedralize_volume(const Mesh& volume, const TetMeshOptions& options, const std::string& where);

/// Signed volume of the tetrahedron (a, b, c, d): positive when (b - a, c - a, d - a) is
/// right-handed.
double signed_tet_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                         const Eigen::Vector3d& d);

/// Barycentric coordinates of `p` in the triangle (a, b, c) after projecting it onto the
/// triangle's plane (weights sum to 1; negative outside).
Eigen::Vector3d triangle_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                     const Eigen::Vector3d& c);

/// Distance from `p` to the closed triangle (a, b, c).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);

}  // namespace cohandle::fem
