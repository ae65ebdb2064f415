#pragma once
// DeformResult: the deformed original mesh and how the deformation went.
#include <string>

#include "cohandle/model/mesh.h"

namespace cohandle {

struct DeformResult {
  std::string shape_id;
  MatrixX3d V;                   ///< #V x 3 deformed vertices of the original mesh
  double handle_residual = 0.0;  ///< max distance between reached and asked handle positions
  double energy = 0.0;
  int iterations = 0;
  bool converged = false;
  double precompute_seconds = 0.0;
  double solve_seconds = 0.0;
  std::string message;
  // Quality and cost figures of volumetric deformers (0 where a deformer has no such notion).
  int tets = 0;                      ///< tetrahedra of all meshed segment volumes
  /// Tetrahedra whose signed volume is <= 0 after the solve (the edit folded the mesh); such a
  /// result is returned, with this count and a note in `message`, never silently.
  int inverted_tets = 0;
  /// Largest relative volume change |vol' - vol| / vol over the meshed segment volumes.
  double volume_change = 0.0;
  /// Vulnerability-weighted mean relative change of edge length over the original-mesh edges of
  /// salient (high-vulnerability) regions: the artefacts of YK14 Fig. 12; dimensionless.
  double salient_distortion = 0.0;
  /// Sparse Cholesky factorisations computed for this edit (0 when every one was reused).
  int factorizations = 0;
  /// Original-mesh vertices outside every meshed volume, moved by ARAP from the embedded ones.
  int outside_vertices = 0;
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const DeformResult& r);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, DeformResult& r);

}  // namespace cohandle
