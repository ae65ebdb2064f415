#pragma once
// Area, area-weighted normal and centroid of a set of triangles of a mesh.
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

struct FaceSetMoments {
  double area = 0.0;
  /// Σ area_f · n_f over the faces (not renormalised: unit for a flat set, near zero for a closed one).
  Eigen::Vector3d area_normal = Eigen::Vector3d::Zero();
  /// Σ area_f · centroid_f (divide by `area` for the centroid).
  Eigen::Vector3d area_centroid = Eigen::Vector3d::Zero();
};

/// The moments of faces `faces` (indices into F, each naming three rows of V). The caller checks
/// the indices.
COHANDLE_EXPORT FaceSetMoments face_set_moments(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces);

}  // namespace cohandle
