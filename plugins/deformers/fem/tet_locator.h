#pragma once
// TetLocator: which tetrahedron of a mesh contains a point, and barycentric coordinates in it.
#include <vector>

#include <Eigen/Core>

#include "tet_mesh.h"

namespace cohandle::fem {

/// Barycentric coordinates (l0, l1, l2, l3) of `p` in tetrahedron `t` of (V, T): p = sum l_i V.row(T(t, i));
/// all >= 0 inside; they extend the tetrahedron's affine map outside it.
Eigen::Vector4d tet_barycentric(const MatrixX3d& V, const TetMatrix& T, int t, const Eigen::Vector3d& p);

/// Distance from `p` to tetrahedron `t` (0 inside).
double point_tet_distance(const MatrixX3d& V, const TetMatrix& T, int t, const Eigen::Vector3d& p);

/// A uniform grid of tetrahedron bounding boxes. The mesh must outlive the locator; queries are
/// const and may run concurrently.
class TetLocator {
 public:
  TetLocator(const MatrixX3d& V, const TetMatrix& T);

  struct Hit {
    int tet = -1;                                  ///< -1 when nothing is within the tolerance
    Eigen::Vector4d weights = Eigen::Vector4d::Zero();
    double distance = 0.0;                         ///< 0 inside a tetrahedron
  };

  /// The tetrahedron containing `p` (the lowest index among those that do, up to rounding), or
  /// else the nearest one within `tolerance` (length units of V), or tet -1. A tetrahedron whose
  /// barycentric coordinates at `p` are not finite (a flat one) is never returned.
  Hit locate(const Eigen::Vector3d& p, double tolerance) const;

  /// Tetrahedra whose bounding box meets the box [lo, hi], sorted and unique. Thread-safe.
  void candidates(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::vector<int>& out) const;

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const;
  const MatrixX3d& V_;
  const TetMatrix& T_;
  Eigen::Vector3d origin_;
  double cell_ = 1.0;
  Eigen::Vector3i dims_;
  std::vector<int> start_;  ///< CSR: tets of cell c are items_[start_[c], start_[c + 1])
  std::vector<int> items_;
};

}  // namespace cohandle::fem
