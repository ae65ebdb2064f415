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

/// Tetrahedra whose shape_quality is below this are flat: their volume is at the level of the
/// rounding of their corners' coordinates (a tetrahedron of a mesh in the unit frame with edges
/// down to 1e-3 has its normalised volume known to about 1e-13), so their shape-function
/// gradients, barycentric coordinates and stiffness are rounding noise amplified by 1 / quality.
constexpr double kFlatTetQuality = 1e-10;

struct TetMesh {
  /// #N x 3 vertices; rows [0, #volume.V) are the volume's vertices in their order (TetGen keeps
  /// its input points first), the rest are Steiner points.
  MatrixX3d V;
  /// #T x 4, every tetrahedron with positive signed volume and shape_quality >= kFlatTetQuality.
  /// A vertex may be a corner of none (a point TetGen found duplicated, or one that only flat
  /// tetrahedra had): it then has no stiffness.
  TetMatrix T;
  /// Per vertex, the faces of the volume it lies on (empty for interior vertices); a vertex on an
  /// edge or corner of the volume lies on several.
  std::vector<std::vector<int>> boundary_faces;
  /// Flat tetrahedra TetGen returned and that were left out of T (see tetrahedralize_volume).
  int dropped_flat_tets = 0;
};

/// Tetrahedralises `volume` (closed, outward oriented; check_closed_volume passes) with TetGen's
/// switches "pzQM" + q<ratio> + a<volume> (+ Y), the volume bound a fraction of the whole
/// volume. A volume made of several connected closed pieces (primitive-fit's split_components: a
/// primitive per piece of a segment, e.g. a car's lower body and cabin, which overlap) is meshed
/// piece by piece and the meshes are put side by side: the rows of the volume's vertices come
/// first, then each piece's Steiner points, and the tetrahedra of two pieces share no vertex.
/// `where` names the shape and segment for messages. Throws InputError naming `where` (and the
/// piece) when the volume or a piece is not a valid closed volume, when two triangles of one
/// piece intersect (CGAL's test; TetGen would crash on it) or when TetGen refuses it. TetGen 1.5
/// may free memory twice on its error path, so its input and output objects are deliberately
/// leaked when it fails.
///
/// Flat tetrahedra (shape_quality < kFlatTetQuality) are left out of the mesh: TetGen returns
/// them where the Steiner points it puts on a planar face of the volume are rounded slightly off
/// that plane (a box whose faces are not axis-aligned: four corners never exactly coplanar in
/// floating point), and the refinement cannot split them. They have no volume, so leaving them out
/// changes neither the domain nor the energy of a smooth displacement; kept, they gave NaN
/// barycentric coordinates and element stiffnesses of 1e10 times the others' (a factorisation
/// CHOLMOD found not positive definite).
TetMesh tetrahedralize_volume(const Mesh& volume, const TetMeshOptions& options, const std::string& where);

/// Scale-free shape measure of the tetrahedron (a, b, c, d): 6√2 · |signed volume| / (longest
/// edge)³; 1 for the regular tetrahedron, 0 for a flat one (and for coincident corners).
double shape_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& d);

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
