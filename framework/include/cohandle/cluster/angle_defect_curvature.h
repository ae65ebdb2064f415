#pragma once
// Gauss-Bonnet (angle-defect) vertex curvature of a patch of a triangle mesh (HS19 Eq. 3.1) and
// its normalisation to [-1, 1] (HS19 Eq. 3.2).
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

struct AngleDefectCurvature {
  std::vector<int> vertices;   ///< the mesh vertices the patch's faces use, increasing
  std::vector<char> boundary;  ///< per entry of `vertices`: on an edge used by one face of the patch (or > 2)
  Eigen::VectorXd defect;      ///< 2π - Σθ (interior) or π - Σθ (boundary), radians; |defect| < 1e-10 is 0
  Eigen::VectorXd area;        ///< the vertex's area share: a third of each incident patch face's area
  Eigen::VectorXd curvature;   ///< defect / area (HS19 Eq. 3.1); 0 where the area is 0
};

/// Angle-defect curvature of every vertex of the patch made of `faces` (indices into F) of the
/// indexed mesh (V #V x 3, F #F x 3). Interior and boundary are judged on the patch alone, so a
/// vertex on the patch's rim is a boundary vertex even when the mesh continues beyond it (its
/// defect then includes the geodesic turn of the rim). Defects below 1e-10 rad in magnitude are
/// rounding of the angle sums and are set to 0, so that a flat patch is exactly flat. Vertices
/// must be shared between faces (not a triangle soup). Throws std::invalid_argument for a face
/// index outside F or a vertex index outside V.
COHANDLE_EXPORT AngleDefectCurvature angle_defect_curvature(const MatrixX3d& V, const MatrixX3i& F,
                                                            const std::vector<int>& faces);

/// HS19 Eq. 3.2: k' = 2 (k - k_min) / (k_max - k_min) - 1, so the values span [-1, 1]. When all
/// values are equal (k_max - k_min <= 1e-12 max(|k_max|, |k_min|)) every value maps to 0, the
/// centre of the range. An empty input gives an empty output.
COHANDLE_EXPORT Eigen::VectorXd normalize_curvature(const Eigen::VectorXd& k);

}  // namespace cohandle
