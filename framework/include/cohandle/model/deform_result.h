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
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const DeformResult& r);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, DeformResult& r);

}  // namespace cohandle
