#pragma once
// ClosestTriangleGrid: nearest triangle of a face subset to a query point, through a uniform
// grid of triangle bounding boxes. Internal to the segment module.
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "cohandle/model/mesh.h"

namespace cohandle::segment_internal {

/// Distance from `p` to the triangle (a, b, c), degenerate triangles included.
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);

class ClosestTriangleGrid {
 public:
  /// Indexes `faces` (ids into F) of the mesh (V, F), which must outlive the grid.
  ClosestTriangleGrid(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces);

  struct Hit {
    double distance;  ///< max_distance when nothing closer was found
    int face;         ///< -1 when nothing closer was found
  };
  /// The closest indexed face to `p` within `max_distance` for which `skip` (may be empty) is
  /// false. Ties go to the face found first, which depends only on the input.
  Hit closest(const Eigen::Vector3d& p, double max_distance, const std::function<bool(int)>& skip = {}) const;

 private:
  const MatrixX3d& V_;
  const MatrixX3i& F_;
  Eigen::Vector3d origin_;
  double cell_ = 1.0;
  int dims_[3] = {1, 1, 1};
  std::vector<std::vector<int>> cells_;
};

/// Area-stratified deterministic samples of `faces` of (V, F): `count` points (at least one per
/// call when the faces have area) and the face each lies on.
void sample_surface(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces, int count,
                    std::vector<Eigen::Vector3d>* points, std::vector<int>* point_faces);

}  // namespace cohandle::segment_internal
